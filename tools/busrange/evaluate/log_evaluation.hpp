// A log replayed through the firmware app, tick by tick, as the metrics see it
// (sim/metrics, docs/metrics.md): the measured signals the app decoded, the current its
// model predicted with the regen block given (the table: PBM, or a network: PIML), and
// the model's SoC from the reference's initial SoC.
//
// The model's SoC is its predicted current counted from the reference's initial SoC
// against the vehicle's nominal capacity (docs/metrics.md: every model SoC starts from the
// reference's), not the estimator's blended SoC. The reference is the truth where one is
// given, else the estimator's first SoC from OCV.
//
// Host only: used by the PBM-against-PIML tests and `busrange evaluate`.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "firmware/app/ecu_app.hpp"
#include "firmware/common/status.hpp"
#include "firmware/estimator/config.hpp"
#include "firmware/model/battery.hpp"
#include "firmware/model/regen_block.hpp"
#include "firmware/vehicle/vehicle_params.hpp"
#include "sim/metrics/metrics.hpp"
#include "tools/busrange/extract/regen_extract.hpp"

namespace busrange::cli {

struct EvaluationSetup {
  VehicleParams vehicle = kXcelsiorCharge40;
  estimator::EstimatorConfig config{};
  model::RegenNetworkRef<app::Scalar> network{};  // none: the vehicle's table (PBM)
  const estimator::RouteProfile* route = nullptr;  // the route profile (busrange-ecu --route); none: no route
  double settle_s = 1.0;  // ticks before this are not scored: the first voltage sets the SoC
};

// What the estimator said at a tick, beside the truth where there is one (NaN: none). Every
// tick, also those the current metrics skip (the app on its model current).
struct EstimateSample {
  double time_s = 0;
  double distance_km = 0;        // the estimator's (integrated VehicleSpeed)
  double accel_m_s2 = 0;         // the estimator's (from VehicleSpeed): >= 0 with speed, the model is in traction
  double soc = 0;                // the estimator's measured SoC (Coulomb + OCV)
  bool soc_valid = false;
  double range_km = 0, range_low_km = 0, range_high_km = 0;
  bool range_valid = false;
  bool route_valid = false;
  double route_end_soc = 0;
  double route_to_go_km = 0;     // the route message's distance to go (NaN: none)
  double model_voltage_V = 0;    // the model's terminal voltage: OCV(model SoC) - R0 I_model
  double true_soc = 0;           // NaN without a truth
  double true_remaining_km = 0;  // NaN: not a range run
  double true_distance_km = 0;   // the truth's distance driven (NaN: none)
};

struct LogEvaluation {
  std::vector<sim::metrics::RunSample> samples;  // one per 10 ms tick from settle_s on
  std::vector<EstimateSample> estimates;         // every tick from settle_s on
  bool from_truth = false;
  double initial_reference_soc = 0;  // where the model's SoC starts
  double capacity_As = 0;            // what it counts against (the vehicle's nominal)
  std::uint32_t regen_envelope_clamps = 0, regen_non_finite = 0, regen_saturations = 0;
  std::uint64_t ticks_without_measured_current = 0;  // the app fell back to its model: not scored
};

// Records an app's ticks as LogEvaluation's samples: evaluate_log()'s, and a run streamed
// in process (busrange demo's range run). The model's SoC starts at the first recorded tick's
// true SoC, else at the estimator's.
class TickRecorder {
 public:
  TickRecorder(const EvaluationSetup& setup, bool from_truth, LogEvaluation& out);
  // After app.tick(): t_s since the run's start, dt since the last tick, the truth (NaN: none).
  void record(const app::EcuApp& ecu, double t_s, double dt, double true_soc, double true_remaining_km,
              double true_distance_km = std::numeric_limits<double>::quiet_NaN());
  void finish(const app::EcuApp& ecu);  // the regen block's counters

 private:
  const EvaluationSetup& setup_;
  model::Battery<double> battery_;  // the model's terminal voltage, for the traces
  LogEvaluation& out_;
  bool started_ = false;
  double model_soc_ = 0;
};

// Replays `log_path` (candump -L, .gz ok) in virtual time. `truth` may be null.
// Returns: kOk; kNotFound, kIoError (the log cannot be read, a corrupt or truncated gzip);
// kParseError (malformed lines, no frame at all, or a truth that is not this log's; `error`
// names the file).
Status evaluate_log(const std::string& log_path, const extract::Truth* truth, const EvaluationSetup& setup,
                    LogEvaluation& out, std::string& error);

}  // namespace busrange::cli
