// The accuracy harness of issue 5: the virtual bus's runs streamed into the firmware app
// (app::EcuApp, the float estimator behind the 10 ms task) and scored against the plant's
// truth. A range run (~16 h simulated) is never written to disk: each CAN frame the
// sensors emit goes into a StreamBus, the app ticks every 10 ms of the same virtual time,
// and a sample (truth and estimator outputs) is kept every second.
//
// Scores:
//  - SoC: |measured - true| against 0.5 pp + the drift the configured current-sensor
//    errors explain since the last rest correction, accumulated per tick for the current
//    source the estimator used: (|offset| dt + |gain error| |I_true| dt) / capacity.
//  - range (range runs): from 10 % of the run's true total distance on, |range_km -
//    true remaining| against 5 % of the true total; band coverage (low <= true <= high).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware/app/ecu_app.hpp"
#include "hal/can_bus.hpp"
#include "hal/replay/queue_can_bus.hpp"
#include "sim/vbus/plant/plant_params.hpp"
#include "sim/vbus/sensors/sensor_params.hpp"

namespace busrange::accuracy {

// The frames of a streamed run, delivered at the app's ticks (hal/replay/queue_can_bus.hpp).
using StreamBus = hal::QueueCanBus;

struct Sample {
  double t_s = 0;
  double distance_km = 0;         // true
  double true_soc = 0;
  double true_remaining_km = -1;  // range runs only
  double soc = 0;                 // estimator (measured SoC)
  double allowance = 0;           // SoC bound at this point: 0.005 + drift
  double drift = 0;               // the sensor-explained part
  double range_km = 0, range_low_km = 0, range_high_km = 0;
  double window_kWh_km = 0, trip_kWh_km = 0, model_kWh_km = 0, expected_kWh_km = 0;
  int source = 0;
  int heater_on = 0;                // the estimator's battery-heater state
  double heater_remaining_kWh = 0;
};

struct RunScore {
  std::string name;
  double true_total_km = 0;
  double duration_s = 0;
  double max_soc_error_pp = 0;       // max |soc - true|
  double soc_margin_pp = 1e9;        // min (allowance - |error|) over the run (< 0: bound broken)
  double allowance_at_worst_pp = 0;  // the allowance where the margin is smallest
  double worst_soc_t_s = 0;
  double final_allowance_pp = 0;
  double max_range_error_pct = 0;    // max |range - true remaining| / total, from 10 % on
  double worst_range_t_s = 0;
  double mean_range_error_pct = 0;   // signed mean, from 10 % on
  double band_coverage = 0;          // fraction of points from 10 % on inside the band
  double mean_band_width_pct = 0;    // mean (high - low) / total
  std::uint64_t range_points = 0;
  std::uint64_t fallback_ticks = 0;  // ticks not on the battery current
  double heater_W = 0;               // the estimator's heater power at the end (learnt, else the prior)
  unsigned heater_steps = 0;         // the heater steps it learnt from
  double plant_heater_W = 0;         // the plant's (to score it; the estimator never sees it)
  double wall_s = 0;
  std::vector<Sample> samples;
};

// The SoC allowance: 0.5 pp plus the drift per tick of the source the estimator counted.
class DriftAllowance {
 public:
  DriftAllowance(const sim::SensorParams& s, double capacity_As) : s_(s), capacity_As_(capacity_As) {}
  // One tick: the true battery current (and the true inverter currents for eq. 17).
  void add(estimator::CurrentSource src, double i_batt, double i_motor, double i_aux, double dt);
  void reset() { drift_As_ = 0; }
  double drift() const { return drift_As_ / capacity_As_; }
  double allowance() const { return 0.005 + drift(); }

 private:
  sim::SensorParams s_;
  double capacity_As_;
  double drift_As_ = 0;
};

// What the estimator is built from: the vehicle file and the configuration file a user
// would give busrange-ecu (never the plant's parameters). A name without a '/' is a file
// of data/vehicles/ or data/config/.
struct EstimatorSetup {
  std::string vehicle_file = "xcelsior_charge_ng40.toml";
  std::string config_file = "estimator_default.toml";
};

struct RangeRunSpec {
  std::string name;
  std::string plant_file;  // empty: the built-in plant; without a '/': in data/plant/
  std::string cycle = "CYC_OCC";
  std::string then_cycle;   // non-empty: after then_after_laps laps of `cycle`, this route
  int then_after_laps = 0;
  double layover_s = 300;
  std::uint64_t seed = 1;
  double initial_soc = 0.95;
  EstimatorSetup estimator{};
};

// A file of a run's setup could not be loaded: the loader's message and Status.
struct SetupError : std::runtime_error {
  SetupError(const std::string& what, Status s) : std::runtime_error(what), status(s) {}
  Status status;
};

// The plant of a run (throws SetupError, with the file's message).
sim::PlantParams load_plant(const std::string& plant_file);
// The vehicle and configuration of an estimator setup (throws SetupError).
struct LoadedSetup {
  VehicleParams vehicle;
  estimator::EstimatorConfig config;
};
LoadedSetup load_setup(const EstimatorSetup& setup);

// Streams a range run into the app. Throws on setup errors. `tap`: every call into the app's
// estimator is also made on it (app::EcuApp::set_tap; nullptr: none).
RunScore run_range_streamed(const RangeRunSpec& spec, app::EstimatorTap* tap = nullptr);

// A stored NV record at power-up: never the true SoC, but one off by a known amount, as a
// real record is after a drift (issue 9: no warm start from the truth).
struct WarmStart {
  double soc_offset = 0.02;  // stored SoC = true SoC at the log's start + this
  double off_s = 60.0;       // key-off before the log: < rest.time_s no OCV snap, >= a snap
};

// Replays a bundled candump log through the app and scores the SoC against its truth CSV.
// Cold start (warm == nullptr): no NV record, the SoC comes from the first voltage. Warm
// start: the record of *warm.
RunScore replay_log(const std::string& name, const std::string& log_path, const std::string& truth_path,
                    const std::string& plant_file, const WarmStart* warm, const EstimatorSetup& setup = {});

// Writes the samples (every `every`-th) as CSV, for the figures.
void write_samples_csv(const RunScore& s, const std::string& path, int every = 10);

}  // namespace busrange::accuracy
