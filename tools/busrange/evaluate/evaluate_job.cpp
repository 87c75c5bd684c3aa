#include "tools/busrange/evaluate/evaluate_job.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "sim/config/estimator_config_toml.hpp"
#include "sim/config/vehicle_toml.hpp"
#include "tools/busrange/command.hpp"
#include "tools/busrange/json_writer.hpp"
#include "tools/common/route_file.hpp"

namespace busrange::cli {
namespace {

namespace fs = std::filesystem;

bool is_log_name(const std::string& name) {
  return (name.size() > 4 && name.compare(name.size() - 4, 4, ".log") == 0) ||
         (name.size() > 7 && name.compare(name.size() - 7, 7, ".log.gz") == 0);
}

// The logs a --log names: a file, or every *.log and *.log.gz of a folder (sorted by name),
// each with the truth beside it (NAME_truth.csv for NAME.log[.gz]) where there is one.
void expand_logs(const EvaluateArgs& a, const std::string& command, EvaluateJob& job) {
  bool any_folder = false;
  for (const std::string& given : a.logs) {
    std::error_code ec;
    if (!fs::is_directory(given, ec)) {
      job.logs.push_back(given);
      job.truths.emplace_back();
      job.routes.emplace_back();
      continue;
    }
    any_folder = true;
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(given, ec)) {
      std::error_code file_ec;  // a broken link is no log, not a listing error
      if (is_log_name(entry.path().filename().string()) && entry.is_regular_file(file_ec)) {
        found.push_back(entry.path().string());
      }
    }
    if (ec) fail_job(command, given + ": cannot list the folder: " + ec.message(), Status::kIoError);
    if (found.empty()) fail_job(command, given + ": a folder without *.log or *.log.gz files", Status::kNotFound);
    std::sort(found.begin(), found.end());
    for (const std::string& log : found) {
      const std::string stem = log.substr(0, log.rfind(".log"));
      std::error_code beside_ec;
      job.logs.push_back(log);
      job.truths.push_back(fs::is_regular_file(stem + "_truth.csv", beside_ec) ? stem + "_truth.csv" : "");
      job.routes.push_back(fs::is_regular_file(stem + "_route.csv", beside_ec) ? stem + "_route.csv" : "");
    }
  }
  if (!a.routes.empty()) {
    if (a.routes.size() == 1) {
      job.routes.assign(job.logs.size(), a.routes.front());  // one route for every log
    } else if (any_folder || a.routes.size() != a.logs.size()) {
      std::fprintf(stderr, "busrange %s: %zu --route files for %zu --log files (one for all, or one per log file in "
                           "the same order; a folder's logs take the NAME_route.csv beside them)\n",
                   command.c_str(), a.routes.size(), a.logs.size());
      throw Exit{kExitUsage};
    } else {
      job.routes = a.routes;
    }
  }
  if (a.truths.empty()) return;
  if (any_folder) {
    std::fprintf(stderr, "busrange %s: --truth goes with --log files, not folders (a folder's logs take the "
                         "NAME_truth.csv beside them)\n", command.c_str());
    throw Exit{kExitUsage};
  }
  if (a.truths.size() != a.logs.size()) {
    std::fprintf(stderr, "busrange %s: %zu --truth files for %zu --log files (one per log, same order)\n",
                 command.c_str(), a.truths.size(), a.logs.size());
    throw Exit{kExitUsage};
  }
  job.truths = a.truths;
}

}  // namespace

void fail_job(const std::string& command, const std::string& what, Status s) {
  std::fprintf(stderr, "busrange %s: %s\n", command.c_str(), what.c_str());
  throw Exit{exit_code_for(s)};
}

void add_evaluate_options(CLI::App* sub, EvaluateArgs& a) {
  sub->add_option("--log", a.logs,
                  "candump -L log (plain or .gz), or a folder of them (each with its NAME_truth.csv where there is "
                  "one); repeat for more")
      ->required();
  sub->add_option("--truth", a.truths, "the log's truth CSV (busrange vbus); one per --log file, same order");
  sub->add_option("--vehicle", a.vehicle, "vehicle TOML file (default: the built-in bus)");
  sub->add_option("--config", a.config, "estimator configuration TOML (default: the built-in settings)");
  sub->add_option("--route", a.routes,
                  "route profile CSV (distance_m,speed_m_s,grade), as busrange-ecu --route: one for every log, or "
                  "one per --log file (a folder's logs take the NAME_route.csv beside them)");
  sub->add_option("--weights", a.weights,
                  "network weights file (.brnn) for PIML (default: the bundled network, built in)");
  sub->add_option("--kernel", a.kernel, "network kernel: float (the ECU's), double, int16, int8")
      ->check(CLI::IsMember({"double", "float", "int16", "int8"}))
      ->capture_default_str();
  sub->add_flag("--quiet", a.quiet, "no progress on stderr");
}

void prepare_job(const EvaluateArgs& a, const std::string& command, EvaluateJob& job) {
  job.command = command;
  expand_logs(a, command, job);
  std::string error;
  if (!a.vehicle.empty()) {
    if (const Status s = sim::load_vehicle_file(a.vehicle, job.setup.vehicle, error); s != Status::kOk) {
      fail_job(command, error, s);
    }
  }
  if (!a.config.empty()) {
    if (const Status s = sim::load_estimator_config_file(a.config, job.setup.config, error); s != Status::kOk) {
      fail_job(command, error, s);
    }
  }
  job.route_profiles.resize(job.logs.size());
  for (std::size_t i = 0; i < job.logs.size(); ++i) {
    const std::string& path = job.routes[i];
    if (path.empty()) continue;
    if (const Status s = read_route_file(path, job.route_profiles[i], error); s != Status::kOk) {
      fail_job(command, error, s);
    }
    if (job.route_profiles[i].size < 2) fail_job(command, path + ": a route needs at least two points", Status::kParseError);
  }
  train::RegenKernel kernel = train::RegenKernel::kFloat;
  static_cast<void>(train::parse_kernel(a.kernel, kernel));  // CLI11 checked it
  if (!a.weights.empty()) {
    if (const Status s = train::HostRegen::load(a.weights, kernel, job.loaded, error); s != Status::kOk) {
      fail_job(command, error, s);
    }
  }
  job.network = job.loaded ? job.loaded->ref<app::Scalar>() : train::bundled_regen_ref<app::Scalar>(kernel);
  job.network_inputs = job.loaded ? job.loaded->inputs() : 4;
  job.vehicle_name = a.vehicle.empty() ? "built-in" : a.vehicle;
  job.weights_name = a.weights.empty() ? train::bundled_regen_name() : a.weights;
  job.network_sizes = job.loaded ? job.loaded->sizes() : "4-16-16-1";
  job.kernel = a.kernel;
}

LogScores evaluate_job_log(const EvaluateJob& job, std::size_t i, LogEvaluation* pbm_run, LogEvaluation* piml_run) {
  LogScores row;
  std::string error;
  EvaluationSetup setup = job.setup;
  setup.route = job.routes[i].empty() ? nullptr : &job.route_profiles[i];
  if (const Status s = evaluate_log_pbm_piml(job.logs[i], job.truths[i], setup, job.network, row, error, pbm_run,
                                             piml_run);
      s != Status::kOk) {
    fail_job(job.command, error, s);
  }
  row.route = job.routes[i];
  return row;
}

std::string job_json(const EvaluateJob& job, const std::vector<LogScores>& rows) {
  JsonWriter j;
  j.begin().str("vehicle", job.vehicle_name);
  j.str("weights", job.weights_name).str("network", job.network_sizes).str("kernel", job.kernel);
  j.begin_array("logs");
  for (const LogScores& row : rows) j.raw(nullptr, log_json(row));
  j.end_array();
  if (rows.size() > 1) j.raw("over_logs", spread_json(spread(rows)));
  j.end();
  return j.text();
}

}  // namespace busrange::cli
