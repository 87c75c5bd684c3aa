// The estimator's settings, in one group per concern (the groups of the configuration
// file, data/config/estimator_default.toml, and of docs/config.md, which gives each
// default's datasheet or physics reason). Everything is double and SI, as VehicleParams:
// each part of the estimator converts its group once, at construction, into its scalar.
//
// No default here is taken from the virtual bus's plant (sim/vbus/plant): the plant is the
// world and the estimator only sees the bus. Where the estimator needs a BMS or thermal
// behaviour, the default is a datasheet value, and the accuracy tests run plants that
// differ from it (tests/fixtures/plant/).
//
// visit_estimator_config() lists every field once: the configuration file's loader
// (sim/config/estimator_config_toml), the generated ECU table (tools/configgen) and the
// hash (config_hash, sent in Est_Version with the vehicle's) all follow it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/estimator/signals.hpp"
#include "firmware/vehicle/param_hash.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {

// [soc] The SoC tracker's power-up and its stated uncertainty.
struct SocConfig {
  double initial_soc = 0.5;             // only until the first voltage, if nothing is stored
  double power_up_current_A = 100.0;    // at key-on after a rest, the aux and HVAC may already draw
  // A SoC set at power-up from the (coarse) link voltage is set again from the first
  // pack-meter voltage within this time, while |I| stays below init_refine_current_A.
  double init_refine_s = 5.0;
  double init_refine_current_A = 100.0;
  // SoC uncertainty: at an OCV point, plus the current sensor's datasheet drift since.
  double uncertainty_ocv = 0.005;
  double current_sensor_offset_A = 0.3;
  double current_sensor_gain = 0.005;
  // The voltage errors of an OCV point (1 sigma): over the OCV slope there, its SoC error
  // (the weight of a capacity measurement, the blend at a power-up snap).
  double ocv_sigma_V = 0.5;        // pack meter: 0.05 % of 575 V + its digits + relaxation left
  double link_ocv_sigma_V = 3.0;   // the DC-DC's link divider (0.2 % + 0.5 V offset class)
  double off_current_A = 0.5;      // not counted while off: self-discharge and the BMS's own draw
  double ocv_temp_sigma_V_per_K = 0.028;  // the OCV's temperature coefficient, unknown: 0.2 mV/K per cell
};

// [rest] The rest correction: the SoC pulled towards the OCV after a rest.
struct RestConfig {
  double current_A = 5.0;
  double time_s = 600.0;
  double ocv_blend_tau_s = 30.0;
  double min_temp_C = -20.0;  // the OCV table is one (25 degC) curve: its error grows with the
  double max_temp_C = 55.0;   // distance (soc.ocv_temp_sigma_V_per_K); not used beyond these
};

// [layover] OCV points from layovers under the aux load (layover_ocv.hpp): partial windows.
struct LayoverConfig {
  double current_A = 60.0;   // quasi-rest: |I| below this (aux, HVAC, compressor at a terminus)
  double time_s = 180.0;     // a quasi-rest this long gives a point (three blocks)
  double block_s = 60.0;     // the relaxation's block means (Aitken over the last three)
  double max_ratio = 0.9;    // a block-to-block ratio above this is no exponential: not extrapolated
};

// [resistance] R0 from current steps at the pack meter (resistance_learner.hpp).
struct ResistanceConfig {
  double step_A = 100.0;         // a current step between two pack-meter samples
  double sign_current_A = 30.0;  // a sample's sign from the BMS current: both above this
  double min_factor = 0.3;       // a step's R outside these x the datasheet's R0 is refused
  double max_factor = 10.0;
  double memory_steps = 200.0;   // the fit forgets with this many steps
  double min_steps = 20.0;       // the datasheet's R0 until this many
};

// [capacity] The capacity learner: charge over OCV SoC between OCV points, weighted.
struct CapacityConfig {
  double min = 0.70;  // x nominal
  double max = 1.05;
  double prior_sigma = 0.10;    // an unknown pack: 1 sigma of capacity / nominal
  double ageing_sigma = 0.002;  // added per measurement: the pack keeps ageing
  double min_delta_soc = 0.2;
};

// [speed] The speed signal: acceleration filter and the distance over its gaps.
struct SpeedConfig {
  double accel_window = 7;    // samples of the least-squares slope (odd, 3..15)
  double accel_gap_s = 0.15;  // a longer interval between speed samples restarts the window
  // A gap of the speed signal up to this long is bridged at the last speed (distance and
  // energy per metre go on); a longer one is flagged and its distance is not counted.
  double bridge_max_s = 10.0;
};

// [window] The energy window and the measured rates.
struct WindowConfig {
  double length_m = 20000.0;            // the last 20 km (stops and layovers in it)
  double measured_ramp_m = 5000.0;      // the measured rates take over from the model over this
  double measured_weight_max = 1.0;     // share of the measured rate after measured_ramp_m
  double trip_weight = 0.0;             // measured = trip_weight x trip + (1 - it) x window
  double default_consumption_J_m = 4320.0;  // 1.2 kWh/km until anything is known
  double min_consumption_J_m = 1080.0;  // 0.3 kWh/km: floor, so range stays finite
  double max_consumption_J_m = 18000.0; // 5 kWh/km
  // The range is predicted again every this (not in the file: the app sets Est_Range's cycle
  // time; no one sees a range between two of its frames), and at once when the SoC jumps.
  double range_period_s = 1.0;
};

// [regen_clip] Regen the BMS charge limit clips now, expected back as the SoC falls.
struct RegenClipConfig {
  double charge_limit_timeout_s = 0.5;  // an older BMS_Limits is not used (100 ms message)
  double free_soc = 0.80;               // the charge limit no longer binds below this SoC
  double ratio_min = 0.3;               // k = measured / model regen at the limit: bounds
  double ratio_max = 1.2;
  double min_regen_J_m = 36.0;          // below 0.01 kWh/km of model regen at the limit, k = 1
};

// [thermal] The thermal-load observer: the BMS's battery heater (datasheet values).
struct ThermalConfig {
  double heater_W = 10000.0;            // 0: no heater
  double heater_on_C = 3.0;             // the BMS rule: on below, off above heater_off_C
  double heater_off_C = 8.0;
  double heater_temp_tol_C = 1.0;       // the temperature sensor's accuracy
  double heater_min_rise_C_h = 0.5;     // a slower rise is no heater
  double heater_min_fall_C_h = 0.2;     // a slower fall is no cooling
  double temp_sample_s = 120.0;         // the temperature ring: 16 samples, 30 min
  double pack_heat_capacity_J_K = 1.6e6;  // 0: unknown
};

// [band] The range band's stated spread.
struct BandConfig {
  double min_rate = 0.03;       // the consumption spread is at least +-3 %
  double no_trip_rate = 0.30;   // before 100 m of trip
  double clip_share = 0.5;      // of the regen-clip correction
  double heater_share = 0.3;    // of the heater's predicted energy
};

// [faults.<signal>] Plausibility of each input (the DBC's cycle time is set by the app).
struct FaultConfig {
  std::array<SignalLimits, kSignalCount> signals{{
      {0.1, 0.0, 40.0, 2.0},            // vehicle speed: 2 m/s in 100 ms = 20 m/s^2
      {0.01, -1000.0, 1000.0, 400.0},   // battery current
      {0.01, 300.0, 800.0, 60.0},       // battery voltage
      {1.0, -40.0, 85.0, 5.0},          // battery temperature
      {0.01, -1000.0, 1000.0, 400.0},   // motor inverter current
      {0.01, -100.0, 200.0, 100.0},     // aux inverter current
      {1.0, 0.0, 200000.0, 0.0},        // route distance to go (jumps when the route changes)
      {1.0, 300.0, 800.0, 60.0, true},  // pack voltage (pack meter): optional
  }};
};

// [service] What is learnt over service days (service_memory.hpp): consumption per SoC band.
struct ServiceConfig {
  double min_band_m = 2000.0;  // a band driven less than this today teaches nothing
  double learn_rate = 0.5;     // a day moves a band half of the way (two days of memory)
  double min_J_m = 1080.0;     // 0.3 kWh/km .. 5 kWh/km, as [window]
  double max_J_m = 18000.0;
  double ramp_m = 10000.0;     // today's ratio to the learnt days weighs d / (d + ramp_m) after d metres
};

// [route] The route predictor's time slicing.
struct RouteConfig {
  double step_m = 20.0;
  std::uint32_t quota = 1;        // profile steps per slice (each runs the model once)
  std::uint32_t every_ticks = 2;  // a slice every this many ticks (1: every tick)
  double back_m = 2000.0;         // the road behind the bus the look-ahead is checked against
  double ratio_min = 0.5;         // measured / modelled traction behind, bounds
  double ratio_max = 3.0;
  double lookback_ratio = 0.3;    // |ratio / the route's first ratio - 1| beyond this: the look-ahead is wrong
};

struct EstimatorConfig {
  SocConfig soc;
  RestConfig rest;
  LayoverConfig layover;
  ResistanceConfig resistance;
  CapacityConfig capacity;
  SpeedConfig speed;
  WindowConfig window;
  RegenClipConfig regen_clip;
  ThermalConfig thermal;
  BandConfig band;
  FaultConfig faults;
  ServiceConfig service;
  RouteConfig route;
};

// Calls v(group, key, field&) for every field, in declaration order: double, std::uint32_t
// and bool fields. Signals are the groups "faults.<signal>" (to_string(Signal)) with keys
// min, max, max_jump, optional; their cycle_s is not a setting (the DBC's), it is visited
// as v(group, "cycle_s", field, kNotInFile) so the hash covers it and files cannot set it.
struct NotInFile {};
inline constexpr NotInFile kNotInFile{};

template <typename Config, typename Visitor>
constexpr void visit_estimator_config(Config& c, Visitor&& v) {
  v("soc", "initial_soc", c.soc.initial_soc);
  v("soc", "power_up_current_A", c.soc.power_up_current_A);
  v("soc", "init_refine_s", c.soc.init_refine_s);
  v("soc", "init_refine_current_A", c.soc.init_refine_current_A);
  v("soc", "uncertainty_ocv", c.soc.uncertainty_ocv);
  v("soc", "current_sensor_offset_A", c.soc.current_sensor_offset_A);
  v("soc", "current_sensor_gain", c.soc.current_sensor_gain);
  v("soc", "ocv_sigma_V", c.soc.ocv_sigma_V);
  v("soc", "link_ocv_sigma_V", c.soc.link_ocv_sigma_V);
  v("soc", "off_current_A", c.soc.off_current_A);
  v("soc", "ocv_temp_sigma_V_per_K", c.soc.ocv_temp_sigma_V_per_K);
  v("rest", "current_A", c.rest.current_A);
  v("rest", "time_s", c.rest.time_s);
  v("rest", "ocv_blend_tau_s", c.rest.ocv_blend_tau_s);
  v("rest", "min_temp_C", c.rest.min_temp_C);
  v("rest", "max_temp_C", c.rest.max_temp_C);
  v("layover", "current_A", c.layover.current_A);
  v("layover", "time_s", c.layover.time_s);
  v("layover", "block_s", c.layover.block_s);
  v("layover", "max_ratio", c.layover.max_ratio);
  v("resistance", "step_A", c.resistance.step_A);
  v("resistance", "sign_current_A", c.resistance.sign_current_A);
  v("resistance", "min_factor", c.resistance.min_factor);
  v("resistance", "max_factor", c.resistance.max_factor);
  v("resistance", "memory_steps", c.resistance.memory_steps);
  v("resistance", "min_steps", c.resistance.min_steps);
  v("capacity", "min", c.capacity.min);
  v("capacity", "max", c.capacity.max);
  v("capacity", "prior_sigma", c.capacity.prior_sigma);
  v("capacity", "ageing_sigma", c.capacity.ageing_sigma);
  v("capacity", "min_delta_soc", c.capacity.min_delta_soc);
  v("speed", "accel_window", c.speed.accel_window);
  v("speed", "accel_gap_s", c.speed.accel_gap_s);
  v("speed", "bridge_max_s", c.speed.bridge_max_s);
  v("window", "length_m", c.window.length_m);
  v("window", "measured_ramp_m", c.window.measured_ramp_m);
  v("window", "measured_weight_max", c.window.measured_weight_max);
  v("window", "trip_weight", c.window.trip_weight);
  v("window", "default_consumption_J_m", c.window.default_consumption_J_m);
  v("window", "min_consumption_J_m", c.window.min_consumption_J_m);
  v("window", "max_consumption_J_m", c.window.max_consumption_J_m);
  v("window", "range_period_s", c.window.range_period_s, kNotInFile);
  v("regen_clip", "charge_limit_timeout_s", c.regen_clip.charge_limit_timeout_s);
  v("regen_clip", "free_soc", c.regen_clip.free_soc);
  v("regen_clip", "ratio_min", c.regen_clip.ratio_min);
  v("regen_clip", "ratio_max", c.regen_clip.ratio_max);
  v("regen_clip", "min_regen_J_m", c.regen_clip.min_regen_J_m);
  v("thermal", "heater_W", c.thermal.heater_W);
  v("thermal", "heater_on_C", c.thermal.heater_on_C);
  v("thermal", "heater_off_C", c.thermal.heater_off_C);
  v("thermal", "heater_temp_tol_C", c.thermal.heater_temp_tol_C);
  v("thermal", "heater_min_rise_C_h", c.thermal.heater_min_rise_C_h);
  v("thermal", "heater_min_fall_C_h", c.thermal.heater_min_fall_C_h);
  v("thermal", "temp_sample_s", c.thermal.temp_sample_s);
  v("thermal", "pack_heat_capacity_J_K", c.thermal.pack_heat_capacity_J_K);
  v("band", "min_rate", c.band.min_rate);
  v("band", "no_trip_rate", c.band.no_trip_rate);
  v("band", "clip_share", c.band.clip_share);
  v("band", "heater_share", c.band.heater_share);
  // The groups of the signals, "faults.<name>", in Signal order.
  constexpr const char* kGroups[kSignalCount] = {
      "faults.vehicle_speed",         "faults.battery_current",        "faults.battery_voltage",
      "faults.battery_temperature",   "faults.motor_inverter_current", "faults.aux_inverter_current",
      "faults.route_distance_to_go",  "faults.pack_voltage"};
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    v(kGroups[i], "cycle_s", c.faults.signals[i].cycle_s, kNotInFile);
    v(kGroups[i], "min", c.faults.signals[i].min);
    v(kGroups[i], "max", c.faults.signals[i].max);
    v(kGroups[i], "max_jump", c.faults.signals[i].max_jump);
    v(kGroups[i], "optional", c.faults.signals[i].optional);
  }
  v("service", "min_band_m", c.service.min_band_m);
  v("service", "learn_rate", c.service.learn_rate);
  v("service", "min_J_m", c.service.min_J_m);
  v("service", "max_J_m", c.service.max_J_m);
  v("service", "ramp_m", c.service.ramp_m);
  v("route", "step_m", c.route.step_m);
  v("route", "quota", c.route.quota);
  v("route", "every_ticks", c.route.every_ticks);
  v("route", "back_m", c.route.back_m);
  v("route", "ratio_min", c.route.ratio_min);
  v("route", "ratio_max", c.route.ratio_max);
  v("route", "lookback_ratio", c.route.lookback_ratio);
}

// A field added to a group changes its size: add it to visit_estimator_config() above (and
// to data/config/estimator_default.toml and docs/config.md), then update these numbers.
static_assert(sizeof(SocConfig) == 11 * sizeof(double) && sizeof(RestConfig) == 5 * sizeof(double) &&
                  sizeof(LayoverConfig) == 4 * sizeof(double) && sizeof(ResistanceConfig) == 6 * sizeof(double) &&
                  sizeof(CapacityConfig) == 5 * sizeof(double) && sizeof(SpeedConfig) == 3 * sizeof(double) &&
                  sizeof(WindowConfig) == 8 * sizeof(double) && sizeof(RegenClipConfig) == 5 * sizeof(double) &&
                  sizeof(ThermalConfig) == 8 * sizeof(double) && sizeof(BandConfig) == 4 * sizeof(double) &&
                  sizeof(SignalLimits) == 5 * sizeof(double) && sizeof(ServiceConfig) == 5 * sizeof(double) &&
                  sizeof(RouteConfig) == 6 * sizeof(double),
              "EstimatorConfig changed: update visit_estimator_config()");

// Checks what a configuration file could get wrong. Returns "group.key" of the first bad
// field, or nullptr if all are plausible.
constexpr const char* first_invalid_config_field(const EstimatorConfig& c) {
  if (!(c.soc.initial_soc >= 0.0 && c.soc.initial_soc <= 1.0)) return "soc.initial_soc";
  if (!(c.soc.power_up_current_A >= 0.0)) return "soc.power_up_current_A";
  if (!(c.soc.init_refine_s >= 0.0)) return "soc.init_refine_s";
  if (!(c.soc.init_refine_current_A >= 0.0)) return "soc.init_refine_current_A";
  if (!(c.soc.uncertainty_ocv >= 0.0 && c.soc.uncertainty_ocv < 1.0)) return "soc.uncertainty_ocv";
  if (!(c.soc.current_sensor_offset_A >= 0.0)) return "soc.current_sensor_offset_A";
  if (!(c.soc.current_sensor_gain >= 0.0 && c.soc.current_sensor_gain < 1.0)) return "soc.current_sensor_gain";
  if (!(c.soc.ocv_sigma_V > 0.0 && c.soc.ocv_sigma_V < 100.0)) return "soc.ocv_sigma_V";
  if (!(c.soc.link_ocv_sigma_V > 0.0 && c.soc.link_ocv_sigma_V < 100.0)) return "soc.link_ocv_sigma_V";
  if (!(c.soc.off_current_A >= 0.0 && c.soc.off_current_A < 100.0)) return "soc.off_current_A";
  if (!(c.soc.ocv_temp_sigma_V_per_K >= 0.0 && c.soc.ocv_temp_sigma_V_per_K < 10.0)) return "soc.ocv_temp_sigma_V_per_K";
  if (!(c.rest.current_A > 0.0)) return "rest.current_A";
  if (!(c.rest.time_s > 0.0)) return "rest.time_s";
  if (!(c.rest.ocv_blend_tau_s >= 0.0)) return "rest.ocv_blend_tau_s";
  if (!(c.rest.max_temp_C > c.rest.min_temp_C)) return "rest.max_temp_C";
  if (!(c.layover.current_A >= 0.0 && c.layover.current_A <= 1000.0)) return "layover.current_A";
  if (!(c.layover.block_s > 0.0 && c.layover.block_s <= 3600.0)) return "layover.block_s";
  if (!(c.layover.time_s >= 3.0 * c.layover.block_s && c.layover.time_s <= 86400.0)) return "layover.time_s";
  if (!(c.layover.max_ratio >= 0.0 && c.layover.max_ratio < 1.0)) return "layover.max_ratio";
  if (!(c.resistance.step_A > 0.0 && c.resistance.step_A <= 2000.0)) return "resistance.step_A";
  if (!(c.resistance.sign_current_A >= 0.0 && c.resistance.sign_current_A <= 1000.0)) return "resistance.sign_current_A";
  if (!(c.resistance.min_factor > 0.0 && c.resistance.min_factor <= 1.0)) return "resistance.min_factor";
  if (!(c.resistance.max_factor >= 1.0 && c.resistance.max_factor <= 100.0)) return "resistance.max_factor";
  if (!(c.resistance.memory_steps >= 2.0 && c.resistance.memory_steps <= 1.0e6)) return "resistance.memory_steps";
  if (!(c.resistance.min_steps >= 1.0 && c.resistance.min_steps <= c.resistance.memory_steps)) return "resistance.min_steps";
  if (!(c.capacity.min > 0.0 && c.capacity.min <= 1.0)) return "capacity.min";
  if (!(c.capacity.max >= 1.0 && c.capacity.max < 2.0)) return "capacity.max";
  if (!(c.capacity.prior_sigma > 0.0 && c.capacity.prior_sigma <= 0.5)) return "capacity.prior_sigma";
  if (!(c.capacity.ageing_sigma >= 0.0 && c.capacity.ageing_sigma <= 0.1)) return "capacity.ageing_sigma";
  if (!(c.capacity.min_delta_soc > 0.0 && c.capacity.min_delta_soc <= 1.0)) return "capacity.min_delta_soc";
  if (!(c.speed.accel_window >= 3.0 && c.speed.accel_window <= 15.0) ||
      static_cast<int>(c.speed.accel_window) != c.speed.accel_window || static_cast<int>(c.speed.accel_window) % 2 == 0) {
    return "speed.accel_window";
  }
  if (!(c.speed.accel_gap_s > 0.0 && c.speed.accel_gap_s <= 10.0)) return "speed.accel_gap_s";
  if (!(c.speed.bridge_max_s >= 0.0 && c.speed.bridge_max_s <= 3600.0)) return "speed.bridge_max_s";
  if (!(c.window.length_m >= 1000.0 && c.window.length_m <= 1.0e6)) return "window.length_m";
  if (!(c.window.measured_ramp_m >= 0.0)) return "window.measured_ramp_m";
  if (!(c.window.measured_weight_max >= 0.0 && c.window.measured_weight_max <= 1.0)) return "window.measured_weight_max";
  if (!(c.window.trip_weight >= 0.0 && c.window.trip_weight <= 1.0)) return "window.trip_weight";
  if (!(c.window.min_consumption_J_m > 0.0)) return "window.min_consumption_J_m";
  if (!(c.window.range_period_s >= 0.0 && c.window.range_period_s <= 60.0)) return "window.range_period_s";
  if (!(c.window.max_consumption_J_m > c.window.min_consumption_J_m)) return "window.max_consumption_J_m";
  if (!(c.window.default_consumption_J_m >= c.window.min_consumption_J_m &&
        c.window.default_consumption_J_m <= c.window.max_consumption_J_m)) {
    return "window.default_consumption_J_m";
  }
  if (!(c.regen_clip.charge_limit_timeout_s >= 0.0)) return "regen_clip.charge_limit_timeout_s";
  if (!(c.regen_clip.free_soc >= 0.0 && c.regen_clip.free_soc <= 1.0)) return "regen_clip.free_soc";
  if (!(c.regen_clip.ratio_min > 0.0)) return "regen_clip.ratio_min";
  if (!(c.regen_clip.ratio_max >= c.regen_clip.ratio_min)) return "regen_clip.ratio_max";
  if (!(c.regen_clip.min_regen_J_m >= 0.0)) return "regen_clip.min_regen_J_m";
  if (!(c.thermal.heater_W >= 0.0)) return "thermal.heater_W";
  if (!(c.thermal.heater_off_C > c.thermal.heater_on_C)) return "thermal.heater_off_C";
  if (!(c.thermal.heater_temp_tol_C >= 0.0)) return "thermal.heater_temp_tol_C";
  if (!(c.thermal.heater_min_rise_C_h > 0.0)) return "thermal.heater_min_rise_C_h";
  if (!(c.thermal.heater_min_fall_C_h > 0.0)) return "thermal.heater_min_fall_C_h";
  if (!(c.thermal.temp_sample_s > 0.0)) return "thermal.temp_sample_s";
  if (!(c.thermal.pack_heat_capacity_J_K >= 0.0)) return "thermal.pack_heat_capacity_J_K";
  if (!(c.band.min_rate >= 0.0 && c.band.min_rate < 1.0)) return "band.min_rate";
  if (!(c.band.no_trip_rate >= 0.0 && c.band.no_trip_rate < 1.0)) return "band.no_trip_rate";
  if (!(c.band.clip_share >= 0.0)) return "band.clip_share";
  if (!(c.band.heater_share >= 0.0)) return "band.heater_share";
  for (const SignalLimits& s : c.faults.signals) {
    if (!(s.cycle_s > 0.0)) return "faults.cycle_s";
    if (!(s.max > s.min)) return "faults.max";
    if (!(s.max_jump >= 0.0)) return "faults.max_jump";
  }
  if (!(c.service.min_band_m >= 0.0 && c.service.min_band_m <= 1.0e6)) return "service.min_band_m";
  if (!(c.service.learn_rate > 0.0 && c.service.learn_rate <= 1.0)) return "service.learn_rate";
  if (!(c.service.min_J_m > 0.0)) return "service.min_J_m";
  if (!(c.service.max_J_m > c.service.min_J_m && c.service.max_J_m <= 65535.0)) return "service.max_J_m";
  if (!(c.service.ramp_m >= 0.0)) return "service.ramp_m";
  if (!(c.route.step_m > 0.0)) return "route.step_m";
  if (!(c.route.quota >= 1 && c.route.quota <= 10000)) return "route.quota";
  if (!(c.route.every_ticks >= 1 && c.route.every_ticks <= 1000)) return "route.every_ticks";
  if (!(c.route.back_m >= 0.0 && c.route.back_m <= 1.0e5)) return "route.back_m";
  if (!(c.route.ratio_min > 0.0 && c.route.ratio_min <= 1.0)) return "route.ratio_min";
  if (!(c.route.ratio_max >= 1.0 && c.route.ratio_max <= 10.0)) return "route.ratio_max";
  if (!(c.route.lookback_ratio > 0.0)) return "route.lookback_ratio";
  return nullptr;
}

namespace detail {
// The FNV-1a of param_hash.hpp, over the configuration's fields in visit order: double as
// its binary64 bits, uint32 as 4 bytes, bool as 1 byte (all little-endian).
struct ConfigFnv : ::busrange::detail::Fnv1a32 {
  using Fnv1a32::operator();
  constexpr void operator()(const char*, const char*, const std::uint32_t& n) { u32(n); }
  constexpr void operator()(const char*, const char*, const bool& b) { byte(b ? 1u : 0u); }
  constexpr void operator()(const char* g, const char* k, const double& d, NotInFile) { (*this)(g, k, d); }
};
}  // namespace detail

// The hash of a configuration alone.
constexpr std::uint32_t config_hash(const EstimatorConfig& c) {
  detail::ConfigFnv h;
  visit_estimator_config(c, h);
  return h.value;
}

// The hash of what the estimator runs with (Est_Version ParamHash): the vehicle's fields
// (param_hash.hpp), then the configuration's, in one FNV-1a.
constexpr std::uint32_t loaded_hash(const VehicleParams& p, const EstimatorConfig& c) {
  detail::ConfigFnv h;
  visit_vehicle_params(p, h);
  visit_estimator_config(c, h);
  return h.value;
}

}  // namespace busrange::estimator
