// busrange demo: the whole pipeline on bundled data, in under a minute (docs/report.md):
//  1. the virtual bus writes dyno days and drive laps (training), and a held-out dyno day and
//     route lap (evaluation);
//  2. the training set (busrange extract);
//  3. the compact regen network, trained (seeded: the same bits every run);
//  4. the firmware replays the held-out logs with PBM and with the new network (PIML), and a
//     range run from SoC 0.35 to the reserve is streamed into it in process (no log on disk);
//  5. the thesis's metrics (busrange evaluate);
//  6. the report (busrange report): index.html, report.md, gnuplot figures.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/cycles/route_profile.hpp"
#include "sim/vbus/scenarios/scenarios.hpp"
#include "tools/busrange/command.hpp"
#include "tools/busrange/evaluate/evaluate_job.hpp"
#include "tools/busrange/evaluate/streamed_range.hpp"
#include "tools/busrange/extract/regen_extract.hpp"
#include "tools/busrange/json_writer.hpp"
#include "tools/busrange/report/report_writer.hpp"
#include "tools/train/export.hpp"
#include "tools/train/trainer.hpp"
#include "tools/train/weights_file.hpp"

namespace busrange::cli {
namespace {

namespace fs = std::filesystem;

struct DemoArgs {
  std::string out = "build/busrange-demo";
  std::string data = BUSRANGE_DATA_DIR;
  bool json = false, quiet = false;
};

constexpr int kStages = 6;
constexpr std::uint64_t kTrainSeed = 1;  // the network's training seed
constexpr double kRangeStartSoc = 0.35;

class Stages {
 public:
  explicit Stages(bool quiet) : quiet_(quiet), t0_(std::chrono::steady_clock::now()) {}
  void begin(int k, const std::string& what) {
    if (!quiet_) std::fprintf(stderr, "busrange demo [%d/%d] %s (%.1f s)\n", k, kStages, what.c_str(), elapsed());
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  bool quiet_;
  std::chrono::steady_clock::time_point t0_;
};

[[noreturn]] void fail(const std::string& what, Status s) { fail_job("demo", what, s); }

sim::DriveCycle cycle(const DemoArgs& a, const char* name) {
  sim::DriveCycle c;
  std::string error;
  const std::string path = a.data + "/cycles/advisor/" + name + ".csv";
  if (const Status s = sim::load_drive_cycle(path, c, error); s != Status::kOk) fail(error, s);
  return c;
}

struct LogSpec {
  std::string name;
  bool dyno;
  const char* cycle;  // drive only
  std::uint64_t seed;
  double initial_soc;
};

// The virtual bus's default plant; the firmware sees only its frames and knows only the
// vehicle file (the built-in bus).
void write_log(const DemoArgs& a, const std::string& dir, const LogSpec& spec) {
  sim::ScenarioConfig c;
  c.seed = spec.seed;
  c.initial_soc = spec.initial_soc;
  c.log_path = dir + "/" + spec.name + ".log.gz";
  c.truth_path = dir + "/" + spec.name + "_truth.csv";
  c.truth_every = 10;
  for (const std::string* path : {&c.log_path, &c.truth_path}) {
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(*path, ec);
    if (fs::exists(st) && !fs::is_regular_file(st)) {
      fail(*path + ": exists and is not a regular file (a link?); refusing to write through it", Status::kIoError);
    }
  }
  try {
    if (spec.dyno) {
      c.mode = sim::LogMode::kDyno;
      static_cast<void>(sim::run_dyno(c));
    } else {
      c.mode = sim::LogMode::kDrive;
      static_cast<void>(sim::run_drive(c, cycle(a, spec.cycle), 1, 60));
    }
  } catch (const sim::ScenarioError& e) {  // the log or truth could not be written (a full disk ...)
    fail(e.what(), Status::kIoError);
  }
}

void print_tables(const std::vector<ReportLog>& logs, const StreamedRange& range, const ModelScore& rp,
                  const ModelScore& ri) {
  std::printf("Terminal SoC error (as the thesis's Table 5), percentage points, true - model\n");
  std::printf("  %-28s %12s %12s\n", "", "PBM", "PIML");
  for (const ReportLog& l : logs) {
    std::printf("  %-28s %12s %12s\n", l.name.c_str(), metric_text(l.scores.pbm.soc.error_pp, "%+.3f").c_str(),
                metric_text(l.scores.piml.soc.error_pp, "%+.3f").c_str());
  }
  std::printf("\nNegative-current error (as Table 6), A: mean / STD / CAE (A s), measured - predicted\n");
  std::printf("  %-28s %26s %26s\n", "", "PBM", "PIML");
  for (const ReportLog& l : logs) {
    const auto cell = [](const sim::metrics::ErrorStats& e) {
      return metric_text(e.mean_A, "%+.2f") + " / " + metric_text(e.std_A, "%.2f") + " / " +
             metric_text(e.cae_As, "%.0f");
    };
    std::printf("  %-28s %26s %26s\n", l.name.c_str(), cell(l.scores.pbm.negative).c_str(),
                cell(l.scores.piml.negative).c_str());
  }
  std::printf("\nRange from SoC %.2f to the reserve (streamed, %.1f h): true %.2f km\n", kRangeStartSoc,
              range.duration_s / 3600.0, range.true_range_km);
  std::printf("  max |true - predicted| from 10 %% of the distance, %% of the true range: PBM %s, PIML %s\n",
              metric_text(rp.range.max_abs_error_pct, "%.2f").c_str(),
              metric_text(ri.range.max_abs_error_pct, "%.2f").c_str());
  std::printf("  the true range inside the stated band: PBM %s %%, PIML %s %% of the time\n",
              metric_text(rp.range.band_coverage_pct, "%.1f").c_str(),
              metric_text(ri.range.band_coverage_pct, "%.1f").c_str());
  for (const ReportLog& l : logs) {
    if (!l.scores.pbm.route.max_abs_error_pp.available) continue;
    std::printf("Route-end SoC over the %s route (%.2f km): max error PBM %s pp, PIML %s pp\n", l.name.c_str(),
                l.scores.pbm.route_distance_km, metric_text(l.scores.pbm.route.max_abs_error_pp, "%.2f").c_str(),
                metric_text(l.scores.piml.route.max_abs_error_pp, "%.2f").c_str());
  }
}

void run(const DemoArgs& a) {
  if (a.out.empty()) {
    std::fprintf(stderr, "busrange demo: --out needs a folder\n");
    throw Exit{kExitUsage};
  }
  Stages stages(a.quiet);
  // The folder is the demo's own: new, empty, or an earlier demo's (its marker file), so that
  // nothing else in it is overwritten.
  const std::string marker = a.out + "/.busrange-demo";
  std::error_code ec;
  if (fs::exists(a.out, ec) && (!fs::is_directory(a.out, ec) || (!fs::is_empty(a.out, ec) && !fs::exists(marker, ec)))) {
    fail(a.out + ": exists and is not an earlier demo's folder (no .busrange-demo in it); give a new or empty "
                 "folder with --out",
         Status::kIoError);
  }
  const std::string logs_dir = a.out + "/logs";
  fs::create_directories(logs_dir, ec);
  if (ec) fail(logs_dir + ": cannot create the folder: " + ec.message(), Status::kIoError);
  // Its own files only, never through a link (the folder's marker and files may be anyone's).
  const auto write_file = [](const std::string& path, const std::function<bool(std::FILE*)>& body) {
    std::error_code link_ec;
    const fs::file_status st = fs::symlink_status(path, link_ec);
    if (fs::exists(st) && !fs::is_regular_file(st)) {
      fail(path + ": exists and is not a regular file (a link?); refusing to write through it", Status::kIoError);
    }
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
    if (!f || !body(f.get()) || std::ferror(f.get()) || std::fclose(f.release()) != 0) {
      fail(path + ": cannot write", Status::kIoError);
    }
  };
  write_file(marker, [](std::FILE* f) { return std::fputs("busrange demo folder: busrange demo may rewrite its files\n", f) >= 0; });

  // 1. Logs. Training: dyno days from five initial SoCs (the BMS charge limit falls with SoC,
  // and the range run goes down to the reserve) and two drive laps; held out: other seeds,
  // another SoC, another cycle.
  stages.begin(1, "the virtual bus: 5 dyno days and 2 drive laps for training, a dyno day and a route lap held out");
  const std::vector<LogSpec> training{
      {"train_dyno_soc95", true, nullptr, 11, 0.95}, {"train_dyno_soc75", true, nullptr, 12, 0.75},
      {"train_dyno_soc55", true, nullptr, 13, 0.55}, {"train_dyno_soc35", true, nullptr, 14, 0.35},
      {"train_dyno_soc20", true, nullptr, 15, 0.20}, {"train_drive_manhattan", false, "CYC_MANHATTAN", 16, 0.7},
      {"train_drive_occ", false, "CYC_OCC", 17, 0.5}};
  const std::vector<LogSpec> held_out{{"dyno_soc65", true, nullptr, 21, 0.65},
                                      {"route_cbd", false, "CYC_CBDBUS", 22, 0.6}};
  for (const auto* set : {&training, &held_out}) {
    for (const LogSpec& s : *set) write_log(a, logs_dir, s);
  }
  estimator::RouteProfile route;
  if (sim::route_from_cycle(cycle(a, "CYC_CBDBUS"), 1, route) != Status::kOk) {
    fail("CYC_CBDBUS: no route", Status::kParseError);
  }
  write_file(a.out + "/route_cbd.csv", [&route](std::FILE* f) {
    sim::write_route_csv(f, route, "1 lap of CYC_CBDBUS (busrange route)");
    return true;
  });

  // 2. The training set: every regen tick (docs/nn.md), theta and SoC.
  stages.begin(2, "the training set (busrange extract --inputs soc)");
  extract::ExtractOptions xo;
  xo.inputs = extract::InputSet::kSoc;
  xo.decel_threshold_m_s2 = -0.01;
  xo.decel_count = 1;
  std::vector<extract::LogResult> extracted;
  std::string error;
  for (const LogSpec& s : training) {
    extract::LogResult r;
    if (const Status st = extract::extract_log(logs_dir + "/" + s.name + ".log.gz",
                                               logs_dir + "/" + s.name + "_truth.csv", xo, r, error);
        st != Status::kOk) {
      fail(error, st);
    }
    extracted.push_back(std::move(r));
  }
  if (const Status st = extract::write_training_csv(a.out + "/train_soc.csv", xo.inputs, extracted, error);
      st != Status::kOk) {
    fail(error, st);
  }
  train::Dataset all(extract::input_count(xo.inputs), 1);
  for (const extract::LogResult& r : extracted) {
    for (const extract::Sample& s : r.samples) all.add(s.theta.data(), &s.p_em_W);
  }

  // 3. Training: the compact 4-16-16-1 network, seeded.
  stages.begin(3, "training the compact network (" + std::to_string(all.size()) + " samples, seed " +
                      std::to_string(kTrainSeed) + ")");
  train::TrainConfig tc = train::compact_regen_config();
  tc.network.inputs = all.inputs;
  tc.seed = kTrainSeed;
  tc.progress = nullptr;
  const train::DatasetSplit split = train::split_dataset(all, 1);
  const train::TrainResult trained = train::train(split.train, split.test, tc);
  train::ExportedNetwork net = train::export_network(trained, split.train);
  const std::string weights = a.out + "/regen_demo.brnn";
  if (const Status st = train::write_weights_file(net, weights, error); st != Status::kOk) fail(error, st);
  const std::unique_ptr<train::HostRegen> regen = train::HostRegen::from(std::move(net), train::RegenKernel::kFloat);

  // 4-5. The firmware on the held-out logs and the streamed range run, PBM and PIML, scored.
  stages.begin(4, "the firmware replays the held-out logs with PBM and PIML");
  EvaluateArgs ea;
  for (const LogSpec& s : held_out) {
    ea.logs.push_back(logs_dir + "/" + s.name + ".log.gz");
    ea.truths.push_back(logs_dir + "/" + s.name + "_truth.csv");
  }
  ea.routes = {a.out + "/route_cbd.csv"};  // the dyno day announces no route: it has no effect there
  ea.weights = weights;
  ea.quiet = true;
  EvaluateJob job;
  prepare_job(ea, "demo", job);
  ReportInput in;
  in.title = "busrange demo: PBM against PIML on held-out virtual-bus logs, and a range run";
  std::vector<LogScores> rows;
  for (std::size_t i = 0; i < job.logs.size(); ++i) {
    ReportLog log;
    log.name = held_out[i].name;
    log.scores = evaluate_job_log(job, i, &log.pbm, &log.piml);
    rows.push_back(log.scores);
    in.logs.push_back(std::move(log));
  }
  stages.begin(5, "a range run from SoC 0.35 to the reserve, streamed into the firmware (PBM and PIML)");
  StreamedRangeSpec rs;
  rs.cycle = cycle(a, "CYC_OCC");
  rs.seed = 23;
  rs.initial_soc = kRangeStartSoc;
  StreamedRange range;
  EvaluationSetup range_setup = job.setup;
  range_setup.route = nullptr;  // the range run drives laps of another cycle
  if (const Status st = stream_range_run(rs, range_setup, job.network, range, error); st != Status::kOk) {
    fail(error, st);
  }
  ReportLog range_log;
  range_log.name = "range_occ";
  range_log.scores.log = "range run streamed in process: CYC_OCC laps from SoC 0.35 (seed 23)";
  range_log.scores.truth = "the plant's";
  range_log.scores.pbm = score(range.pbm);
  range_log.scores.piml = score(range.piml);
  range_log.pbm = std::move(range.pbm);
  range_log.piml = std::move(range.piml);
  rows.push_back(range_log.scores);
  in.logs.push_back(std::move(range_log));

  // 6. The report.
  stages.begin(6, "the report (gnuplot)");
  in.setup_lines = {"virtual bus: the default plant; the firmware knows only the built-in vehicle file",
                    "training: " + std::to_string(training.size()) + " logs (5 dyno days, SoC 0.95-0.20; laps of "
                    "CYC_MANHATTAN and CYC_OCC), " + std::to_string(all.size()) + " regen samples",
                    "PIML network: " + job.network_sizes + ", trained here (seed 1): " + weights,
                    "held out: a dyno day from SoC 0.65 (seed 21), a CYC_CBDBUS lap on its route (seed 22), "
                    "a range run of CYC_OCC laps from SoC 0.35 (seed 23)"};
  in.evaluate_json = job_json(job, rows);
  if (const Status st = network_fit(job.logs, job.truths, job.setup.vehicle, job.network, job.network_inputs, in.fit,
                                    error);
      st != Status::kOk) {
    fail(error, st);
  }
  const std::string report_dir = a.out + "/report";
  if (const Status st = write_report(in, report_dir, error); st != Status::kOk) {
    fail(error, st == Status::kInvalidArgument ? Status::kIoError : st);
  }
  const double wall_s = stages.elapsed();

  const ReportLog& r = in.logs.back();
  if (a.json) {
    JsonWriter j;
    j.begin().str("report", report_dir + "/index.html").num("wall_s", wall_s).num("training_samples", all.size());
    j.num("test_rmse_kW", trained.test_rmse * 1e-3).num("true_range_km", range.true_range_km);
    j.raw("evaluation", in.evaluate_json).end();
    std::printf("%s\n", j.text().c_str());
  } else {
    std::printf("busrange demo: the network, trained on %zu regen samples: test RMSE %.2f kW\n\n", all.size(),
                trained.test_rmse * 1e-3);
    print_tables(in.logs, range, r.scores.pbm, r.scores.piml);
    std::printf("\nThe report: %s/index.html (%.1f s in all)\n", report_dir.c_str(), wall_s);
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* sub = root.add_subcommand(
      "demo", "The whole pipeline on bundled data: virtual-bus logs, training set, training, PBM/PIML replay, "
              "range run, evaluation, report");
  sub->add_option("-o,--out", args->out, "the demo's folder: logs, training set, network, report/")
      ->capture_default_str();
  sub->add_option("--data", args->data, "the project's data folder (drive cycles)")->capture_default_str();
  sub->add_flag("--json", args->json, "print the summary as one JSON object");
  sub->add_flag("--quiet", args->quiet, "no progress lines on stderr");
  sub->callback([args] { run(*args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
