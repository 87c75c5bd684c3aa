// The job `busrange evaluate` and `busrange report` share: their options, the logs they
// name (files, or folders with each log's NAME_truth.csv), the vehicle, configuration,
// route and network they load, and the JSON of the scores (evaluate --json; the report's
// evaluate.json). Errors print "busrange COMMAND: ..." on stderr and throw Exit.
//
// Host only.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

#include "tools/busrange/evaluate/log_evaluation.hpp"
#include "tools/busrange/evaluate/log_scores.hpp"
#include "tools/train/host_regen.hpp"

namespace busrange::cli {

struct EvaluateArgs {
  std::vector<std::string> logs, truths, routes;  // routes: one for every log, or one per log
  std::string vehicle, config, weights, kernel = "float";
  bool quiet = false;
};

// Adds --log, --truth, --vehicle, --config, --route, --weights, --kernel, --quiet.
void add_evaluate_options(CLI::App* sub, EvaluateArgs& a);

struct EvaluateJob {
  std::string command;  // "evaluate", "report": for messages
  std::vector<std::string> logs, truths, routes;  // truths[i], routes[i]: "" without one
  EvaluationSetup setup;
  std::vector<estimator::RouteProfile> route_profiles;  // per log (empty: none)
  std::unique_ptr<train::HostRegen> loaded;  // a --weights file; none: the bundled network
  model::RegenNetworkRef<app::Scalar> network{};
  std::size_t network_inputs = 4;
  std::string vehicle_name, weights_name, network_sizes, kernel;
};

// Loads what the arguments name. The job's setup points into itself: do not copy it.
void prepare_job(const EvaluateArgs& a, const std::string& command, EvaluateJob& job);

// Replays log i with PBM and PIML and scores it (the runs where given), or fails.
LogScores evaluate_job_log(const EvaluateJob& job, std::size_t i, LogEvaluation* pbm_run = nullptr,
                           LogEvaluation* piml_run = nullptr);

// The JSON of evaluate --json: the setup, one row per log, and the spread with many logs.
std::string job_json(const EvaluateJob& job, const std::vector<LogScores>& rows);

[[noreturn]] void fail_job(const std::string& command, const std::string& what, Status s);

}  // namespace busrange::cli
