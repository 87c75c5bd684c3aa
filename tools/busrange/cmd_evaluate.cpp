// busrange evaluate: logs replayed through the firmware with the PBM regen table and with
// the PIML network, scored by the thesis's metrics (docs/metrics.md) against the measured
// signals and the truth where one is given.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sim/config/estimator_config_toml.hpp"
#include "sim/config/vehicle_toml.hpp"
#include "sim/metrics/metrics.hpp"
#include "tools/busrange/command.hpp"
#include "tools/busrange/evaluate/log_evaluation.hpp"
#include "tools/busrange/evaluate/log_scores.hpp"
#include "tools/busrange/json_writer.hpp"
#include "tools/common/route_csv.hpp"
#include "tools/train/host_regen.hpp"

namespace busrange::cli {
namespace {

namespace metrics = sim::metrics;

struct EvaluateArgs {
  std::vector<std::string> logs, truths;
  std::string vehicle, config, route, weights, kernel = "float";
  bool json = false, quiet = false;
};

[[noreturn]] void fail(const std::string& what, Status s) {
  std::fprintf(stderr, "busrange evaluate: %s\n", what.c_str());
  throw Exit{exit_code_for(s)};
}

// The logs a --log names: a file, or every *.log and *.log.gz of a folder (sorted by name),
// each with the truth beside it (NAME_truth.csv for NAME.log[.gz]) where there is one.
void expand_logs(const EvaluateArgs& a, std::vector<std::string>& logs, std::vector<std::string>& truths) {
  namespace fs = std::filesystem;
  bool any_folder = false;
  for (const std::string& given : a.logs) {
    std::error_code ec;
    if (!fs::is_directory(given, ec)) {
      logs.push_back(given);
      truths.emplace_back();
      continue;
    }
    any_folder = true;
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(given, ec)) {
      const std::string name = entry.path().filename().string();
      const bool is_log = (name.size() > 4 && name.compare(name.size() - 4, 4, ".log") == 0) ||
                          (name.size() > 7 && name.compare(name.size() - 7, 7, ".log.gz") == 0);
      std::error_code file_ec;  // a broken link is no log, not a listing error
      if (is_log && entry.is_regular_file(file_ec)) found.push_back(entry.path().string());
    }
    if (ec) fail(given + ": cannot list the folder: " + ec.message(), Status::kIoError);
    if (found.empty()) fail(given + ": a folder without *.log or *.log.gz files", Status::kNotFound);
    std::sort(found.begin(), found.end());
    for (const std::string& log : found) {
      const std::string stem = log.substr(0, log.rfind(".log"));
      logs.push_back(log);
      std::error_code truth_ec;
      truths.push_back(fs::is_regular_file(stem + "_truth.csv", truth_ec) ? stem + "_truth.csv" : "");
    }
  }
  if (!a.truths.empty()) {
    if (any_folder) {
      std::fprintf(stderr, "busrange evaluate: --truth goes with --log files, not folders (a folder's logs take "
                           "the NAME_truth.csv beside them)\n");
      throw Exit{kExitUsage};
    }
    if (a.truths.size() != a.logs.size()) {
      std::fprintf(stderr, "busrange evaluate: %zu --truth files for %zu --log files (one per log, same order)\n",
                   a.truths.size(), a.logs.size());
      throw Exit{kExitUsage};
    }
    truths = a.truths;
  }
}

void run(const EvaluateArgs& a) {
  std::vector<std::string> logs, truths;
  expand_logs(a, logs, truths);
  EvaluationSetup setup;
  std::string error;
  if (!a.vehicle.empty()) {
    if (const Status s = sim::load_vehicle_file(a.vehicle, setup.vehicle, error); s != Status::kOk) fail(error, s);
  }
  if (!a.config.empty()) {
    if (const Status s = sim::load_estimator_config_file(a.config, setup.config, error); s != Status::kOk) fail(error, s);
  }
  estimator::RouteProfile route;
  if (!a.route.empty()) {
    if (const Status s = read_route_csv(a.route, route, error); s != Status::kOk) fail(error, s);
    if (route.size < 2) fail(a.route + ": a route needs at least two points", Status::kParseError);
    setup.route = &route;
  }
  std::unique_ptr<train::HostRegen> loaded;
  train::RegenKernel kernel = train::RegenKernel::kFloat;
  static_cast<void>(train::parse_kernel(a.kernel, kernel));  // CLI11 checked it
  if (!a.weights.empty()) {
    if (const Status s = train::HostRegen::load(a.weights, kernel, loaded, error); s != Status::kOk) fail(error, s);
  }
  const model::RegenNetworkRef<app::Scalar> network =
      loaded ? loaded->ref<app::Scalar>() : train::bundled_regen_ref<app::Scalar>(kernel);

  JsonWriter j;
  j.begin().str("vehicle", a.vehicle.empty() ? "built-in" : a.vehicle);
  j.str("weights", a.weights.empty() ? train::bundled_regen_name() : a.weights)
      .str("network", loaded ? loaded->sizes() : "4-16-16-1")
      .str("kernel", a.kernel);
  if (!a.route.empty()) j.str("route", a.route);
  j.begin_array("logs");
  std::vector<LogScores> all;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    if (!a.quiet) std::fprintf(stderr, "busrange evaluate: %s (%zu of %zu)\n", logs[i].c_str(), i + 1, logs.size());
    LogScores row;
    row.log = logs[i];
    row.truth = truths[i];
    if (const Status s = evaluate_log_pbm_piml(row.log, row.truth, setup, network, row, error); s != Status::kOk) {
      fail(error, s);
    }
    if (a.json) {
      j.raw(nullptr, log_json(row));
    } else {
      print_log_text(stdout, row);
      if (i + 1 < logs.size()) std::printf("\n");
    }
    all.push_back(std::move(row));
  }
  j.end_array();
  if (all.size() > 1) {
    const std::vector<MetricSpread> s = spread(all);
    if (a.json) {
      j.raw("over_logs", spread_json(s));
    } else {
      std::printf("\n");
      print_spread_text(stdout, s);
    }
  }
  if (a.json) {
    j.end();
    std::printf("%s\n", j.text().c_str());
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* sub = root.add_subcommand(
      "evaluate", "Replay logs through the firmware with the PBM table and the PIML network; the thesis's metrics");
  sub->add_option("--log", args->logs,
                  "candump -L log (plain or .gz), or a folder of them (each with its NAME_truth.csv where there is "
                  "one); repeat for more")
      ->required();
  sub->add_option("--truth", args->truths, "the log's truth CSV (busrange vbus); one per --log file, same order");
  sub->add_option("--vehicle", args->vehicle, "vehicle TOML file (default: the built-in bus)");
  sub->add_option("--config", args->config, "estimator configuration TOML (default: the built-in settings)");
  sub->add_option("--route", args->route, "route profile CSV (distance_m,speed_m_s,grade), as busrange-ecu --route");
  sub->add_option("--weights", args->weights, "network weights file (.brnn) for PIML (default: the bundled network, built in)");
  sub->add_option("--kernel", args->kernel, "network kernel: float (the ECU's), double, int16, int8")
      ->check(CLI::IsMember({"double", "float", "int16", "int8"}))
      ->capture_default_str();
  sub->add_flag("--json", args->json, "print one JSON object: per log, the measured energy and each model's metrics; with many logs, their spread");
  sub->add_flag("--quiet", args->quiet, "no progress on stderr");
  sub->callback([args] { run(*args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
