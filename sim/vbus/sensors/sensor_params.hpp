// What the virtual bus's sensors get wrong, per channel, and how the DRIVE data's
// logging misbehaves. Defaults are near real automotive parts (docs/vbus.md).
//   reading = truth x (1 + gain_error) + offset + noise_std x N(0, 1)
// then quantised by the DBC scaling when the frame is encoded.
#pragma once

#include <array>
#include <string_view>
#include <utility>

namespace busrange::sim {

struct SensorChannelParams {
  double offset = 0;      // in the signal's SI unit
  double gain_error = 0;  // fraction: 0.003 = +0.3 %
  double noise_std = 0;   // white noise, SI unit
};

// The DRIVE dataset's logging: timestamp jitter, rates that wander, dropped frames,
// gaps of seconds (connectivity) and sources that lag each other (desynchronised).
struct DriveImpairments {
  double jitter_std_ms = 1.5;
  double drop_probability = 0.02;   // each frame
  double gaps_per_hour = 20.0;      // outages of one source
  double gap_min_s = 1.0;
  double gap_max_s = 8.0;
  double rate_spread = 0.4;         // a source's period wanders within (1 +- spread/2) x nominal
  double max_latency_ms = 400.0;    // each source samples its value up to this late
};

struct SensorParams {
  // Hall-effect pack current sensor (LEM DHAB class): ~0.2 A offset, 0.3 % gain.
  SensorChannelParams battery_current{0.2, 0.003, 0.4};
  SensorChannelParams motor_current{-0.3, 0.005, 0.6};   // inverter's own phase-sum estimate
  SensorChannelParams aux_current{0.1, 0.008, 0.15};
  SensorChannelParams dcdc_voltage{0.5, -0.002, 0.3};    // HV link, DC-DC's own divider
  // The Fluke on the pack: a precise meter (0.05 % + digits).
  SensorChannelParams pack_voltage{0.02, 0.0005, 0.02};
  SensorChannelParams pack_abs_current{0.05, 0.002, 0.1};
  // Wheel-speed based speed: tyre wear makes it read ~1 % high.
  SensorChannelParams speed{0.0, 0.01, 0.01};
  SensorChannelParams pack_temp{0.3, 0.0, 0.05};
  SensorChannelParams ambient_temp{-0.5, 0.0, 0.1};
  DriveImpairments drive;

  // The channels by name, for the plant file ([plant.<name>]) and the tests.
  std::array<std::pair<std::string_view, SensorChannelParams*>, 9> channels() {
    return {{{"battery_current", &battery_current}, {"motor_current", &motor_current},
             {"aux_current", &aux_current}, {"dcdc_voltage", &dcdc_voltage},
             {"pack_voltage", &pack_voltage}, {"pack_abs_current", &pack_abs_current},
             {"speed", &speed}, {"pack_temp", &pack_temp}, {"ambient_temp", &ambient_temp}}};
  }
};

}  // namespace busrange::sim
