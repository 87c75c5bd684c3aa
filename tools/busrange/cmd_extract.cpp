// busrange extract: the regen network's training set from dyno logs (thesis eq. 19-20).
// The logic is tools/busrange/extract/ (busrange_cli_extract); docs/nn.md "Training set".
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sim/config/vehicle_toml.hpp"
#include "tools/busrange/command.hpp"
#include "tools/busrange/extract/regen_extract.hpp"
#include "tools/busrange/options.hpp"
#include "tools/common/output_path.hpp"

namespace busrange::cli {
namespace {

constexpr std::uint64_t kMalformedShown = 5;  // malformed log lines printed per log; all are counted

struct ExtractArgs {
  std::vector<std::string> logs;
  std::vector<std::string> truths;
  std::string vehicle;
  std::string inputs = "extended";
  std::string accel_filter = "slope7";
  double decel_threshold = -0.2;
  std::size_t decel_count = 4;
  std::string output;
  bool json = false;
  bool quiet = false;
};

[[noreturn]] void fail(int code, const std::string& message) {
  std::fprintf(stderr, "busrange extract: %s\n", message.c_str());
  throw Exit{code};
}

void run(const ExtractArgs& a) {
  if (!a.truths.empty() && a.truths.size() != a.logs.size()) {
    fail(kExitUsage, std::to_string(a.truths.size()) + " --truth for " + std::to_string(a.logs.size()) +
                         " --log: give one truth CSV per log, in the same order, or none");
  }
  if (a.output == "-") fail(kExitUsage, "-o needs a file: the summary goes to standard output");
  // The same log twice (by any name) would count its samples twice in the training set.
  for (std::size_t i = 0; i < a.logs.size(); ++i) {
    for (std::size_t j = i + 1; j < a.logs.size(); ++j) {
      std::error_code ec;
      if (a.logs[i] == a.logs[j] || std::filesystem::equivalent(a.logs[i], a.logs[j], ec)) {
        fail(kExitUsage, a.logs[j] + ": given twice as --log (also as " + a.logs[i] +
                             "); its samples would count twice");
      }
    }
  }
  std::string why;
  for (const auto* inputs : {&a.logs, &a.truths}) {
    for (const std::string& in : *inputs) {
      if (!output_path_is_safe(a.output, {in}, why)) fail(kExitIo, why);
    }
  }
  if (!output_path_is_safe(a.output, {a.vehicle}, why)) fail(kExitIo, why);

  extract::ExtractOptions o;
  if (!a.vehicle.empty()) {
    std::string error;
    if (const Status s = sim::load_vehicle_file(a.vehicle, o.vehicle, error); s != Status::kOk) {
      fail(exit_code_for(s), error);
    }
  }
  o.inputs = a.inputs == "thesis" ? extract::InputSet::kThesis
             : a.inputs == "soc"  ? extract::InputSet::kSoc
                                  : extract::InputSet::kExtended;
  o.accel_filter = a.accel_filter == "central3" ? extract::AccelFilter::kCentral3
                   : a.accel_filter == "slope5" ? extract::AccelFilter::kSlope5
                                                : extract::AccelFilter::kSlope7;
  o.decel_threshold_m_s2 = a.decel_threshold;
  o.decel_count = a.decel_count;

  std::vector<extract::LogResult> results;
  std::uint64_t malformed = 0;
  for (std::size_t i = 0; i < a.logs.size(); ++i) {
    const std::string& log = a.logs[i];
    const std::string truth = a.truths.empty() ? std::string() : a.truths[i];
    std::uint64_t shown = 0;
    const auto diagnostics = [&shown](const std::string& message) {
      if (shown < kMalformedShown) std::fprintf(stderr, "%s\n", message.c_str());
      if (++shown == kMalformedShown) std::fprintf(stderr, "(further malformed lines are counted, not shown)\n");
    };
    extract::LogResult r;
    std::string error;
    if (const Status s = extract::extract_log(log, truth, o, r, error, diagnostics); s != Status::kOk) {
      fail(exit_code_for(s), error);
    }
    malformed += r.malformed_lines;
    if (!a.quiet) {
      std::fprintf(stderr, "busrange extract: %s: %" PRIu64 " speed samples, %" PRIu64 " kept (SoC %s, initial %.4f)\n",
                   log.c_str(), r.counts.speed_samples, r.counts.kept,
                   r.soc_source == extract::SocSource::kTruth ? "from the truth" : "by Coulomb count", r.initial_soc);
    }
    results.push_back(std::move(r));
  }

  std::string error;
  if (const Status s = extract::write_training_csv(a.output, o.inputs, results, error); s != Status::kOk) {
    fail(kExitIo, error);
  }
  if (a.json) {
    std::printf("%s\n", extract::summary_json(results, o, a.vehicle.empty() ? "built-in" : a.vehicle, a.output).c_str());
  } else {
    extract::print_summary(results, o, a.output, stdout);
  }
  // The training set is complete for the lines that parsed, but a log was not what it claims.
  if (malformed > 0) {
    std::fprintf(stderr, "busrange extract: %" PRIu64 " malformed log lines skipped\n", malformed);
    throw Exit{kExitBadInput};
  }
  std::uint64_t kept = 0;
  for (const auto& r : results) kept += r.counts.kept;
  if (kept == 0) fail(kExitFailed, "no sample kept: " + a.output + " has only its header");
}

void setup(CLI::App& root) {
  auto a = std::make_shared<ExtractArgs>();
  CLI::App* sub = root.add_subcommand(
      "extract", "The regen network's training set from dyno logs: theta and P_EM in sustained decelerations");
  sub->add_option("--log", a->logs, "candump -L log (plain or .gz) of a dyno run; repeat for more")->required();
  sub->add_option("--truth", a->truths,
                  "The run's truth CSV (busrange vbus): SoC from it; one per --log, same order (default: a Coulomb "
                  "count from the OCV)");
  sub->add_option("--vehicle", a->vehicle,
                  "Vehicle TOML file (default: the built-in bus, data/vehicles/xcelsior_charge_ng40.toml)");
  sub->add_option("--inputs", a->inputs, "Network inputs: thesis (T, omega, eta_EM), soc (+ SoC) or extended (+ SoC, battery temperature)")
      ->check(CLI::IsMember({"thesis", "soc", "extended"}))
      ->capture_default_str();
  sub->add_option("--decel-threshold", a->decel_threshold, "Eq. 20: a deceleration is a <= this, m/s^2")
      ->check(finite_in(-10.0, 0.0))
      ->capture_default_str();
  sub->add_option("--decel-count", a->decel_count, "Eq. 20: for at least this many consecutive speed samples")
      ->check(whole_in(1, 1000))
      ->capture_default_str();
  sub->add_option("--accel-filter", a->accel_filter,
                  "Acceleration from the 100 ms speed: slope7 or slope5 (least-squares slope of 7 or 5 samples) or "
                  "central3 (docs/nn.md)")
      ->check(CLI::IsMember({"slope7", "slope5", "central3"}))
      ->capture_default_str();
  sub->add_option("-o,--output", a->output, "Training CSV to write (busrange-train --data)")->required();
  sub->add_flag("--json", a->json, "Print the summary as one JSON object (counts, means for normalisation)");
  sub->add_flag("--quiet", a->quiet, "No progress lines on stderr");
  sub->callback([a] { run(*a); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
