// The matrix of unseen buses (issue 11): plants drawn from stated distributions around the
// virtual bus's defaults. The estimator is never told any of these values: it runs on the
// nominal vehicle file and the default configuration, and must learn the bus in service.
//
//   pack capacity        80 .. 100 % of nominal             uniform
//   R0 (both ways)       1 .. 2 x                            uniform
//   load                 empty .. full (payload, boarding)   uniform fraction f
//   HVAC loads           0.5 .. 2 x (UA, fan, solar)         log-uniform
//   compressor           0.5 .. 2 x (power, air use)         log-uniform
//   ambient              -15 .. +40 degC (pack soaked to it) uniform
//   battery heater       4 .. 12 kW, on at 0 .. 8 degC, off 3 .. 7 K above
//   chiller              1.5 .. 4 kW electric, on at 30 .. 38 degC, off 3 .. 6 K below
//   BMS charge curve     flat to a knee at 50 .. 85 % SoC, then tapering to 0 at 100 %
//   current sensors      offset +-0.2 A, gain +-0.5 % (battery, motor and aux inverters)
// A draw is a pure function of (seed, index): seeds 1-20 are asserted in CI, 101-120 by
// the documented command (docs/figures.md).
#pragma once

#include <cstdint>
#include <string>

#include "sim/vbus/plant/plant_params.hpp"

namespace busrange::accuracy {

struct PlantDraw {
  std::uint64_t seed = 0;
  double capacity_factor = 1, r0_factor = 1, load_fraction = 0, hvac_factor = 1, compressor_factor = 1;
  double ambient_C = 25, heater_W = 6000, heater_on_C = 5, chiller_electric_W = 2500, chiller_on_C = 35;
  double bms_knee_soc = 0.6;
  double battery_offset_A = 0, battery_gain = 0;
  sim::PlantParams plant;
  // One line for reports: the drawn values.
  std::string describe() const;
};

// The draw of `seed` from the defaults `base` (the built-in plant).
PlantDraw draw_plant(std::uint64_t seed, const sim::PlantParams& base = {});

}  // namespace busrange::accuracy
