// busrange report: the evaluation of logs as a self-contained folder (index.html,
// report.md, gnuplot figures with their data and scripts; docs/report.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "tools/busrange/command.hpp"
#include "tools/busrange/evaluate/evaluate_job.hpp"
#include "tools/busrange/report/report_writer.hpp"

namespace busrange::cli {
namespace {

struct Args : EvaluateArgs {
  std::string out, title = "busrange evaluation";
};

// A log's figure-name stem: its file name without .log[.gz], other characters as '_', made
// unique with _2, _3, ...
std::string stem_for(const std::string& log, std::set<std::string>& taken) {
  std::string name = std::filesystem::path(log).filename().string();
  name = name.substr(0, name.rfind(".log"));
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  if (name.empty()) name = "log";
  std::string unique = name;
  for (int k = 2; !taken.insert(unique).second; ++k) unique = name + "_" + std::to_string(k);
  return unique;
}

void run(const Args& a) {
  if (a.out.empty()) {
    std::fprintf(stderr, "busrange report: -o needs a folder\n");
    throw Exit{kExitUsage};
  }
  std::string error;
  // The folder is checked before the work: a refusal costs nothing and writes nothing.
  if (const Status st = check_report_folder(a.out, error); st != Status::kOk) {
    fail_job("report", error, st == Status::kInvalidArgument ? Status::kIoError : st);
  }
  EvaluateJob job;
  prepare_job(a, "report", job);
  const auto say = [&a](const std::string& s) {
    if (!a.quiet) std::fprintf(stderr, "busrange %s\n", s.c_str());
  };
  ReportInput in;
  in.title = a.title;
  in.setup_lines = {"vehicle: " + job.vehicle_name, "estimator configuration: " + (a.config.empty() ? std::string("built-in") : a.config),
                    "PIML network: " + job.weights_name + " (" + job.network_sizes + ", " + job.kernel + " kernel)",
                    "routes: " + (a.routes.empty() ? std::string("none given") : std::to_string(a.routes.size()) + " given") +
                        " (a folder's logs take the NAME_route.csv beside them)"};
  std::set<std::string> taken;
  std::vector<LogScores> rows;
  for (std::size_t i = 0; i < job.logs.size(); ++i) {
    say("report: " + job.logs[i] + " (" + std::to_string(i + 1) + " of " + std::to_string(job.logs.size()) +
        "): PBM and PIML");
    ReportLog log;
    log.name = stem_for(job.logs[i], taken);
    log.scores = evaluate_job_log(job, i, &log.pbm, &log.piml);
    rows.push_back(log.scores);
    in.logs.push_back(std::move(log));
  }
  in.evaluate_json = job_json(job, rows);
  say("report: the network against the data (the regen samples of the logs)");
  if (network_fit(job.logs, job.truths, job.setup.vehicle, job.network, job.network_inputs, in.fit, error) !=
      Status::kOk) {
    say("report: no network figures: " + error);  // a log extract cannot read is still evaluated
    in.fit = NetworkFit{};
  }
  const Status s = write_report(in, a.out, error, say);
  if (s == Status::kInvalidArgument) fail_job("report", error, Status::kIoError);  // refused: nothing overwritten
  if (s != Status::kOk) fail_job("report", error, s);
  std::printf("%s/index.html\n", a.out.c_str());
}

void setup(CLI::App& root) {
  auto args = std::make_shared<Args>();
  CLI::App* sub = root.add_subcommand(
      "report", "busrange evaluate as a folder: index.html, report.md, gnuplot figures with their data and scripts");
  add_evaluate_options(sub, *args);
  sub->add_option("-o,--out", args->out, "the report folder (new, empty, or an earlier report's)")->required();
  sub->add_option("--title", args->title, "the report's title")->capture_default_str();
  sub->callback([args] { run(*args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
