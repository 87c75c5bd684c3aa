#include "tests/system/accuracy/plant_draw.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/vbus/sensors/random.hpp"

namespace busrange::accuracy {
namespace {

// A factor between 1/k and k, uniform in its logarithm (0.5x is as likely as 2x).
double log_uniform(sim::Pcg32& rng, double k) { return std::pow(k, rng.uniform(-1.0, 1.0)); }

void draw_sensor(sim::Pcg32& rng, sim::SensorChannelParams& c) {
  c.offset = rng.uniform(-0.2, 0.2);
  c.gain_error = rng.uniform(-0.005, 0.005);
}

}  // namespace

PlantDraw draw_plant(std::uint64_t seed, const sim::PlantParams& base) {
  sim::Pcg32 rng(seed, 0x6d61747269780bULL);  // a stream of its own: not the mission's or the sensors'
  PlantDraw d;
  d.seed = seed;
  sim::PlantParams p = base;
  VehicleParams& v = p.vehicle;

  d.capacity_factor = rng.uniform(0.80, 1.00);
  v.capacity_Ah *= d.capacity_factor;
  d.r0_factor = rng.uniform(1.0, 2.0);
  v.r_discharge_ohm *= d.r0_factor;
  v.r_charge_ohm *= d.r0_factor;
  p.pack.polarisation_ohm *= d.r0_factor;  // the cells' whole impedance ages together

  d.load_fraction = rng.uniform();
  v.payload_kg = d.load_fraction * v.max_payload_kg;
  p.mean_boarding_per_stop = 8.0 * d.load_fraction;  // full_load.toml's crowded route at f = 1

  d.hvac_factor = log_uniform(rng, 2.0);
  p.aux.cabin_ua_W_K *= d.hvac_factor;
  p.aux.door_ua_W_K *= d.hvac_factor;
  p.aux.hvac_fan_W *= d.hvac_factor;
  p.aux.solar_gain_W *= d.hvac_factor;
  d.compressor_factor = log_uniform(rng, 2.0);
  p.aux.compressor_W *= d.compressor_factor;
  p.aux.air_per_door_cycle_l *= d.compressor_factor;

  d.ambient_C = rng.uniform(-15.0, 40.0);
  p.ambient_C = d.ambient_C;
  p.pack.initial_temp_C = d.ambient_C;  // soaked at the depot
  if (d.ambient_C < 15.0) p.aux.solar_gain_W = 0.0;  // winter.toml's rule: no cooling load from the sun in the cold

  d.heater_W = rng.uniform(4000.0, 12000.0);
  d.heater_on_C = rng.uniform(0.0, 8.0);
  p.pack.heater_W = d.heater_W;
  p.pack.heater_on_C = d.heater_on_C;
  p.pack.heater_off_C = d.heater_on_C + rng.uniform(3.0, 7.0);
  d.chiller_electric_W = rng.uniform(1500.0, 4000.0);
  p.pack.chiller_electric_W = d.chiller_electric_W;
  p.pack.chiller_heat_W = 2.4 * d.chiller_electric_W;  // COP ~2.4
  d.chiller_on_C = rng.uniform(30.0, 38.0);
  p.pack.chiller_on_C = d.chiller_on_C;
  p.pack.chiller_off_C = d.chiller_on_C - rng.uniform(3.0, 6.0);

  d.bms_knee_soc = rng.uniform(0.50, 0.85);
  const double k = d.bms_knee_soc;
  const double i_max = base.bms.charge_current_vs_soc.y.front();
  p.bms.charge_current_vs_soc = {{0.0, k, k + 0.5 * (0.97 - k), 0.97, 1.0}, {i_max, i_max, 0.35 * i_max, 30.0, 0.0}};

  draw_sensor(rng, p.sensors.battery_current);
  draw_sensor(rng, p.sensors.motor_current);
  draw_sensor(rng, p.sensors.aux_current);
  d.battery_offset_A = p.sensors.battery_current.offset;
  d.battery_gain = p.sensors.battery_current.gain_error;
  d.plant = p;
  return d;
}

std::string PlantDraw::describe() const {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "seed %llu: capacity %.1f %%, R0 x%.2f, load %.0f %%, HVAC x%.2f, compressor x%.2f, ambient %+.1f degC, "
                "heater %.1f kW on %.1f degC, chiller %.1f kW on %.1f degC, BMS knee %.2f, I offset %+.2f A gain %+.2f %%",
                static_cast<unsigned long long>(seed), 100 * capacity_factor, r0_factor, 100 * load_fraction,
                hvac_factor, compressor_factor, ambient_C, heater_W * 1e-3, heater_on_C, chiller_electric_W * 1e-3,
                chiller_on_C, bms_knee_soc, battery_offset_A, 100 * battery_gain);
  return buf;
}

}  // namespace busrange::accuracy
