// accuracy_report [--csv DIR] [RUN...]: runs the accuracy runs (all, or those named) and
// prints their scores; with --csv, writes each run's sampled curves (every 10 s) for
// the figures (docs/figures.md).
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tests/system/accuracy/runs.hpp"

using namespace busrange::accuracy;

namespace {

void print(const RunScore& r) {
  std::printf("%-22s total %7.2f km  %5.1f h  | SoC max err %.3f pp, min margin %+.3f pp (allowance there %.3f, "
              "final %.3f)",
              r.name.c_str(), r.true_total_km, r.duration_s / 3600, r.max_soc_error_pp, r.soc_margin_pp,
              r.allowance_at_worst_pp, r.final_allowance_pp);
  if (r.range_points > 0) {
    std::printf(" | range max |err| %.2f %% of total (t %.0f s), mean %+.2f %%, band coverage %.1f %%, width %.1f %%",
                r.max_range_error_pct, r.worst_range_t_s, r.mean_range_error_pct, 100 * r.band_coverage,
                r.mean_band_width_pct);
  }
  std::printf(" | fallback ticks %llu | wall %.1f s\n", static_cast<unsigned long long>(r.fallback_ticks), r.wall_s);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv;
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--csv") == 0 && i + 1 < argc) {
      csv = argv[++i];
    } else {
      only.emplace_back(argv[i]);
    }
  }
  const auto wanted = [&only](const std::string& n) {
    if (only.empty()) return true;
    for (const auto& o : only) {
      if (o == n) return true;
    }
    return false;
  };
  for (const LogSpec& l : bundled_logs()) {
    if (!wanted(l.name)) continue;
    for (const bool warm : {false, true}) {
      RunScore r = replay_log(l.name, l.log, l.truth, l.plant_file, warm);
      r.name += warm ? "_warm" : "_cold";
      print(r);
      if (!csv.empty()) write_samples_csv(r, csv + "/" + r.name + ".csv", 1);
    }
  }
  for (const RangeRun& run : range_runs()) {
    if (!wanted(run.spec.name)) continue;
    const RunScore r = run_range_streamed(run.spec);
    print(r);
    if (!csv.empty()) write_samples_csv(r, csv + "/" + r.name + ".csv", 10);
  }
  return 0;
}
