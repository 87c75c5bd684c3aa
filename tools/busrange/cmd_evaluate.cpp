// busrange evaluate: logs replayed through the firmware with the PBM regen table and with
// the PIML network, scored by the thesis's metrics (docs/metrics.md) against the measured
// signals and the truth where one is given.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "tools/busrange/command.hpp"
#include "tools/busrange/evaluate/evaluate_job.hpp"

namespace busrange::cli {
namespace {

struct Args : EvaluateArgs {
  bool json = false;
};

void run(const Args& a) {
  EvaluateJob job;
  prepare_job(a, "evaluate", job);
  std::vector<LogScores> rows;
  for (std::size_t i = 0; i < job.logs.size(); ++i) {
    if (!a.quiet) {
      std::fprintf(stderr, "busrange evaluate: %s (%zu of %zu)\n", job.logs[i].c_str(), i + 1, job.logs.size());
    }
    rows.push_back(evaluate_job_log(job, i));
    if (!a.json) {
      if (i > 0) std::printf("\n");
      print_log_text(stdout, rows.back());
      std::fflush(stdout);  // a row as soon as it is scored
    }
  }
  if (a.json) {
    std::printf("%s\n", job_json(job, rows).c_str());
  } else if (rows.size() > 1) {
    std::printf("\n");
    print_spread_text(stdout, spread(rows));
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<Args>();
  CLI::App* sub = root.add_subcommand(
      "evaluate", "Replay logs through the firmware with the PBM table and the PIML network; the thesis's metrics");
  add_evaluate_options(sub, *args);
  sub->add_flag("--json", args->json,
                "print one JSON object: per log, the measured energy and each model's metrics; with many logs, "
                "their spread (over_logs)");
  sub->callback([args] { run(*args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
