// The thesis's metrics of a log replayed with PBM and with PIML (docs/metrics.md), as
// `busrange evaluate` prints them and `busrange report` tabulates them: one definition, so
// that the report's numbers are evaluate's.
//
// Host only.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "sim/metrics/metrics.hpp"
#include "tools/busrange/evaluate/log_evaluation.hpp"

namespace busrange::cli {

// One model (PBM or PIML) on one log.
struct ModelScore {
  sim::metrics::SocError soc;  // the model's own count (Table 5)
  // The estimator's SoC (Est_Soc: count + OCV) against the truth, 100 (true - estimated), over
  // the ticks it was valid: the largest |error| and the error at the end.
  sim::metrics::Metric estimator_soc_max_abs_error_pp, estimator_soc_final_error_pp;
  sim::metrics::ErrorStats negative, positive, both_negative;
  sim::metrics::EnergyReport energy;
  sim::metrics::RangeError range;       // a range run's truth only (true remaining range)
  double true_total_range_km = 0;       // 0: not a range run
  sim::metrics::RouteEndSocError route;  // a route given and a log that reaches its end
  double route_distance_km = 0;
  std::uint32_t envelope_clamps = 0, non_finite = 0;
};

ModelScore score(const LogEvaluation& e);

// The range prediction against the truth: from the truth's true remaining range (the
// samples of a range run); the distance driven is the truth's (total - remaining).
std::vector<sim::metrics::RangeSample> range_samples(const LogEvaluation& e, double& true_total_km);
// The route-end SoC prediction over the route: from the first tick with a distance to go
// (the route's length) to the first at 50 m or less (its end, where the truth's SoC is the true
// route-end SoC; NaN if the log ends before).
std::vector<sim::metrics::RouteSample> route_samples(const LogEvaluation& e, double& route_km, double& true_end_soc);

struct LogScores {
  std::string log, truth, route;  // truth, route: "" without one
  ModelScore pbm, piml;
};

// Reads the truth (if `truth_path` is not empty), replays the log with the vehicle's table
// (PBM; setup.network is ignored) and with `network` (PIML), and scores both. The runs go to
// *pbm_run and *piml_run where given (the report's traces). Returns evaluate_log()'s codes,
// and read_truth_csv()'s.
Status evaluate_log_pbm_piml(const std::string& log_path, const std::string& truth_path, const EvaluationSetup& setup,
                             const model::RegenNetworkRef<app::Scalar>& network, LogScores& out, std::string& error,
                             LogEvaluation* pbm_run = nullptr, LogEvaluation* piml_run = nullptr);

// The JSON object of one log (busrange evaluate --json's "logs" rows): values, and the
// absent ones' reasons under "n_a"; never null or NaN.
std::string log_json(const LogScores& s);
// The table of a log, PBM beside PIML, as the text output and the report print it: each row
// with the key of the value in the JSON's model object ("negative_current_error.mean_A").
struct TableRow {
  const char* label;
  const char* json_key;
  sim::metrics::Metric pbm, piml;
  const char* format;  // printf
};
std::vector<TableRow> table_rows(const LogScores& s);
// The same as text: the table; absent values "n/a", with the reasons of the main ones.
void print_log_text(std::FILE* out, const LogScores& s);

// Many logs: per metric, over the logs where it is available.
struct MetricSpread {
  std::string name;  // the JSON key: "<model>.<metric>"
  std::size_t logs = 0;
  double mean = 0, min = 0, median = 0, p90_abs = 0, max = 0;
};
std::vector<MetricSpread> spread(const std::vector<LogScores>& logs);
std::string spread_json(const std::vector<MetricSpread>& s);
void print_spread_text(std::FILE* out, const std::vector<MetricSpread>& s);

// "12.3" (printf format) or "n/a"
std::string metric_text(const sim::metrics::Metric& m, const char* format);

}  // namespace busrange::cli
