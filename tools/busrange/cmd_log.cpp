// busrange log: candump logs of the bus through its DBC (to-csv, from-csv, stats, synth).
// Formats and exit codes: docs/log-tool.md.
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "tools/busrange/command.hpp"
#include "tools/busrange/options.hpp"
#include "tools/common/output_path.hpp"
#include "hal/log/candump_reader.hpp"
#include "hal/log/candump_writer.hpp"
#include "tools/busrange/log/log_csv.hpp"
#include "tools/busrange/log/log_stats.hpp"
#include "tools/busrange/log/log_synth.hpp"

namespace busrange::cli {
namespace {

constexpr std::uint64_t kMalformedShown = 5;  // malformed lines printed; all are counted

struct LogArgs {
  std::string input;
  std::string output;
  bool wide = false;
  bool json = false;
  bool progress = false;
  std::uint64_t frames = 1'000'000;
};

[[noreturn]] void fail(const char* sub, int code, const std::string& message) {
  std::fprintf(stderr, "busrange log %s: %s\n", sub, message.c_str());
  throw Exit{code};
}

// Opens the log; malformed lines go to stderr as file:line (the first few).
void open_log(const char* sub, hal::CandumpReader& reader, const std::string& path) {
  reader.set_diagnostics([shown = std::uint64_t{0}](const std::string& message) mutable {
    if (shown < kMalformedShown) std::fprintf(stderr, "%s\n", message.c_str());
    if (++shown == kMalformedShown) std::fprintf(stderr, "(further malformed lines are counted, not shown)\n");
  });
  const Status s = reader.open(path);
  if (s != Status::kOk) fail(sub, kExitIo, reader.error());
}

// Progress on stderr for long runs: when stderr is a terminal, or asked for.
std::function<void(std::uint64_t)> progress_reporter(bool asked) {
  if (!asked && !isatty(STDERR_FILENO)) return {};
  return [](std::uint64_t frames) {
    std::fprintf(stderr, "busrange log: %" PRIu64 " M frames\n", frames / 1'000'000);
  };
}

// Refuses an output that would destroy an input (tools/common/output_path.hpp).
void check_output(const char* sub, const LogArgs& a) {
  std::string error;
  if (!output_path_is_safe(a.output, {a.input}, error)) fail(sub, kExitIo, error);
}

void run_to_csv(const LogArgs& a) {
  check_output("to-csv", a);
  hal::CandumpReader reader;
  open_log("to-csv", reader, a.input);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> owned(nullptr, &std::fclose);
  std::FILE* out = stdout;
  if (!a.output.empty() && a.output != "-") {
    owned.reset(std::fopen(a.output.c_str(), "w"));
    if (!owned) fail("to-csv", kExitIo, a.output + ": " + std::strerror(errno));
    out = owned.get();
  }
  std::setvbuf(out, nullptr, _IOFBF, 1u << 20);
  logtool::ToCsvOptions options;
  options.wide = a.wide;
  options.progress = progress_reporter(a.progress);
  logtool::ToCsvResult r;
  std::string error;
  if (logtool::write_csv(reader, out, options, r, error) != Status::kOk) fail("to-csv", kExitIo, error);
  if (owned && std::fclose(owned.release()) != 0) {
    fail("to-csv", kExitIo, a.output + ": " + std::strerror(errno));
  }
  const auto& c = reader.counters();
  if (r.unknown_id || r.wrong_length || r.other || c.malformed) {
    std::fprintf(stderr,
                 "busrange log to-csv: %" PRIu64 " rows; skipped %" PRIu64 " frames of unknown ids, %" PRIu64
                 " of the wrong length, %" PRIu64 " error/remote frames, %" PRIu64 " malformed lines\n",
                 r.rows, r.unknown_id, r.wrong_length, r.other, c.malformed);
  }
  // The CSV is complete for the lines that parsed, but the log was not what it claims.
  if (c.malformed > 0) throw Exit{kExitBadInput};
}

void run_from_csv(const LogArgs& a) {
  check_output("from-csv", a);
  hal::CandumpWriter writer;
  const Status open = writer.open(a.output);
  if (open != Status::kOk) fail("from-csv", kExitIo, writer.error());
  std::uint64_t frames = 0;
  std::string error;
  const Status s = logtool::csv_to_log(a.input, writer, frames, error);
  const Status closed = writer.close();
  if (s == Status::kParseError) fail("from-csv", kExitBadInput, error + " (log written up to that row)");
  if (s != Status::kOk) fail("from-csv", kExitIo, error);
  if (closed != Status::kOk) fail("from-csv", kExitIo, writer.error());
}

void run_stats(const LogArgs& a) {
  hal::CandumpReader reader;
  open_log("stats", reader, a.input);
  logtool::StatsAccumulator stats;
  const auto progress = progress_reporter(a.progress);
  hal::CanFrame frame;
  Status s;
  while ((s = reader.next(frame)) == Status::kOk) {
    stats.add(frame);
    if (progress && reader.counters().frames % logtool::kProgressFrames == 0) progress(reader.counters().frames);
  }
  if (s != Status::kEndOfStream) fail("stats", kExitIo, reader.error());
  const logtool::LogStats result = stats.finish(a.input, reader.counters().lines, reader.counters().malformed);
  if (a.json) {
    std::printf("%s\n", logtool::stats_json(result).c_str());
  } else {
    logtool::print_stats_text(result, stdout);
  }
}

void run_synth(const LogArgs& a) {
  check_output("synth", a);
  logtool::SynthOptions options;
  options.frames = a.frames;
  std::string error;
  if (logtool::write_synth_log(a.output, options, error) != Status::kOk) fail("synth", kExitIo, error);
}

void setup(CLI::App& root) {
  auto args = std::make_shared<LogArgs>();
  CLI::App* log = root.add_subcommand("log", "Candump logs through the bus DBC: CSV both ways, statistics");
  log->require_subcommand(1);

  CLI::App* to_csv = log->add_subcommand(
      "to-csv", "Decode a candump log (plain or .gz) to CSV: one row per frame, one column per signal");
  to_csv->add_option("LOG", args->input, "candump -L log; '-' reads standard input")->required();
  to_csv->add_option("-o,--output", args->output, "CSV to write (default: standard output)");
  to_csv->add_flag("--wide", args->wide, "Forward-fill: every row holds the last value of every signal");
  to_csv->add_flag("--progress", args->progress, "Report progress on stderr every 1 M frames");
  to_csv->callback([args] { run_to_csv(*args); });

  CLI::App* from_csv = log->add_subcommand("from-csv", "Encode a CSV (as to-csv writes it) back to a candump log");
  from_csv->add_option("CSV", args->input, "CSV file; '-' reads standard input")->required();
  from_csv->add_option("-o,--output", args->output, "Log to write ('.gz': compressed; '-': standard output)")
      ->required();
  from_csv->callback([args] { run_from_csv(*args); });

  CLI::App* stats = log->add_subcommand(
      "stats", "Per message: count, rate against the DBC cycle time, intervals, largest gaps; bad frames counted");
  stats->add_option("LOG", args->input, "candump -L log; '-' reads standard input")->required();
  stats->add_flag("--json", args->json, "Print the statistics as one JSON object");
  stats->add_flag("--progress", args->progress, "Report progress on stderr every 1 M frames");
  stats->callback([args] { run_stats(*args); });

  CLI::App* synth = log->add_subcommand(
      "synth", "Write a deterministic log of the bus's inputs at their DBC cycle times (benchmarks, tests)");
  synth->add_option("-o,--output", args->output, "Log to write ('.gz': compressed)")->required();
  synth->add_option("--frames", args->frames, "Number of frames")
      ->check(whole_in(1, 1000000000))  // 1e9 frames: about 40 GB of log, the most that makes sense
      ->capture_default_str();
  synth->callback([args] { run_synth(*args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
