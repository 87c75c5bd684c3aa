// matrix_report: the matrix of unseen buses (issue 11; service_harness.hpp, plant_draw.hpp).
//
//   matrix_report [--seeds A-B] [--jobs N] [--ecu-off-while-charging] [--config FILE] [--json] [--check]
//
// For each seed, a plant drawn from the stated distributions and a three-day service run
// through the firmware app at its defaults with the nominal vehicle file. Prints each draw and
// p50 / p90 / max (nearest rank) of each metric. --check: exit 1 unless the bounds hold:
//   day-1 range error from 10 % on   p90 <= 5 %, max <= 8 % of the true total
//   band coverage                    at least 80 % in 90 % of the draws (its p10 >= 0.80)
//   max |SoC error| on day 2         p90 <= 1 pp
//   |SoH - true| on day 2            p90 <= 0.02
//   the block with a route change announced through RouteId (day 2): max |route-end SoC
//     error| from the block's first 10 % on   p90 <= 2 pp
//   the same block, the change unannounced (day 3): the same from 1 km after the change   p90 <= 2 pp
// Seeds 1-20 run in CI (ctest matrix_seeds_1_20, label accuracy); 101-120 by hand:
//   build/host-release/tests/system/accuracy/matrix_report --seeds 101-120 --jobs 2 --check
// Exit codes: 0 ok, 1 a bound failed (--check), 2 usage, 3/4 a setup file malformed/missing.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "firmware/estimator/config.hpp"
#include "tests/system/accuracy/plant_draw.hpp"
#include "tests/system/accuracy/service_harness.hpp"
#include "tools/common/exit_code.hpp"

using namespace busrange::accuracy;

namespace {

struct Args {
  std::uint64_t first = 1, last = 20;
  int jobs = 2;
  bool awake_while_charging = true;
  bool json = false;
  bool check = false;
  std::string csv_dir;  // --csv DIR: each draw's samples
  std::string config_file;  // --config FILE: empty, the default configuration
};

int usage(const char* msg) {
  std::fprintf(stderr, "matrix_report: %s\nusage: matrix_report [--seeds A-B] [--jobs N] [--ecu-off-while-charging] "
               "[--config FILE] [--json] [--check] [--csv DIR]\n", msg);
  return 2;
}

// Nearest rank: the smallest value with at least p of the draws at or below it.
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size(), std::max<std::size_t>(rank, 1)) - 1];
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      std::printf("matrix_report [--seeds A-B] [--jobs N] [--ecu-off-while-charging] [--json] [--check]\n"
                  "The matrix of unseen buses: a drawn plant and a three-day service run per seed (see the\n"
                  "comment at the top of tests/system/accuracy/matrix_report.cpp). Exit 0 ok, 1 bound failed\n"
                  "(--check), 2 usage, 3/4 setup file malformed/missing.\n");
      return 0;
    }
    if (s == "--seeds" && i + 1 < argc) {
      unsigned long long x = 0, y = 0;
      if (std::sscanf(argv[++i], "%llu-%llu", &x, &y) != 2 || x == 0 || y < x || y - x > 1000) {
        return usage("--seeds takes A-B with 1 <= A <= B");
      }
      a.first = x;
      a.last = y;
    } else if (s == "--jobs" && i + 1 < argc) {
      a.jobs = std::atoi(argv[++i]);
      if (a.jobs < 1 || a.jobs > 64) return usage("--jobs takes 1..64");
    } else if (s == "--ecu-off-while-charging") {
      a.awake_while_charging = false;
    } else if (s == "--json") {
      a.json = true;
    } else if (s == "--check") {
      a.check = true;
    } else if (s == "--config" && i + 1 < argc) {
      a.config_file = argv[++i];
    } else if (s == "--csv" && i + 1 < argc) {
      a.csv_dir = argv[++i];
    } else {
      return usage(("unknown option " + s).c_str());
    }
  }

  const std::size_t n = static_cast<std::size_t>(a.last - a.first + 1);
  std::vector<PlantDraw> draws;
  for (std::uint64_t seed = a.first; seed <= a.last; ++seed) draws.push_back(draw_plant(seed));
  std::vector<ServiceScore> scores(n);
  std::atomic<std::size_t> next{0};
  std::mutex io;
  std::string failure;
  int failure_code = 0;
  const auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      ServiceRunSpec spec;
      spec.name = "draw_" + std::to_string(draws[i].seed);
      spec.plant = draws[i].plant;
      spec.true_soh = draws[i].capacity_factor;
      spec.seed = draws[i].seed;
      spec.ecu_awake_while_charging = a.awake_while_charging;
      spec.block_cycle = "CYC_CBDBUS";
      spec.block_laps = 3;
      spec.block_routes = "routes/block_occ_cbd.toml";
      spec.plan_routes = "routes/plan_occ.toml";
      if (!a.config_file.empty()) spec.estimator.config_file = a.config_file;
      try {
        scores[i] = run_service_streamed(spec);
      } catch (const SetupError& e) {
        const std::lock_guard<std::mutex> lock(io);
        failure = e.what();
        failure_code = busrange::cli::exit_code_for(e.status);
        return;
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(io);
        failure = e.what();
        failure_code = 4;
        return;
      }
      const ServiceScore& r = scores[i];
      if (!a.csv_dir.empty()) {
        const std::string path = a.csv_dir + "/" + spec.name + ".csv";
        if (std::FILE* f = std::fopen(path.c_str(), "w")) {
          std::fputs("day,t_s,distance_km,true_soc,soc,soh,range_km,range_low_km,range_high_km,basis,route_id,"
                     "route_valid,route_end_soc,route_lookback\n", f);
          for (const ServiceSample& x : r.samples) {
            std::fprintf(f, "%d,%.0f,%.3f,%.5f,%.5f,%.4f,%.2f,%.2f,%.2f,%d,%d,%d,%.5f,%d\n", x.day, x.t_s,
                         x.distance_m * 1e-3, x.true_soc, x.soc, x.soh, x.range_km, x.range_low_km, x.range_high_km,
                         x.basis, x.route_id, x.route_valid ? 1 : 0, x.route_end_soc, x.route_lookback ? 1 : 0);
          }
          std::fclose(f);
        }
      }
      const std::lock_guard<std::mutex> lock(io);
      if (a.json) {
        std::printf("{\"seed\": %llu, \"range_total_km\": %.3f, \"max_range_error_pct\": %.3f, \"mean_range_error_pct\": "
                    "%.3f, \"band_coverage\": %.4f, \"max_soc_error_after_pp\": %.4f, \"true_soh\": %.4f, \"soh_end\": "
                    "%.4f, \"max_soh_error_after\": %.4f, \"block_announced_pp\": %.3f, \"block_unannounced_pp\": %.3f, "
                    "\"wall_s\": %.1f}\n",
                    static_cast<unsigned long long>(draws[i].seed), r.range_total_km, r.max_range_error_pct,
                    r.mean_range_error_pct, r.band_coverage, r.max_soc_error_after_pp, r.true_soh, r.soh_end,
                    r.max_soh_error_after, r.block_announced_pp, r.block_unannounced_pp, r.wall_s);
      } else {
        const ServiceDayScore& d0 = r.days.at(0);
        std::printf("%s\n  range %.1f km: max |err| %.2f %% (mean %+.2f %%), band %.1f %% | day 2: SoC max err %.2f pp, "
                    "SoH %.3f (true %.3f, max err %.3f) | block %.1f km: route-end SoC err %.2f pp announced, %.2f pp "
                    "unannounced (change at %.1f km) | day 0: R0 %.3f mOhm%s (true %.3f, %+.1f %%), heater %.2f kW (%u steps; "
                    "true %.2f kW), BMS knee %.3f, day 1 %.3f (true %.3f) | %.1f s wall\n",
                    draws[i].describe().c_str(), r.range_total_km, r.max_range_error_pct, r.mean_range_error_pct,
                    100 * r.band_coverage, r.max_soc_error_after_pp, r.soh_end, r.true_soh, r.max_soh_error_after,
                    r.block_km, r.block_announced_pp, r.block_unannounced_pp, r.block_change_km,
                    1e3 * d0.r0_learnt_ohm, d0.r0_learnt ? "" : " (not learnt)", 1e3 * d0.r0_true_ohm,
                    100 * (d0.r0_learnt_ohm / d0.r0_true_ohm - 1), 1e-3 * d0.heater_W, d0.heater_steps,
                    1e-3 * draws[i].heater_W, d0.knee_learnt, r.days.at(1).knee_first, d0.knee_true, r.wall_s);
      }
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < a.jobs; ++j) threads.emplace_back(worker);
  for (std::thread& t : threads) t.join();
  if (failure_code != 0) {
    std::fprintf(stderr, "matrix_report: %s\n", failure.c_str());
    return failure_code;
  }

  std::vector<double> range, coverage, soc, soh, announced, unannounced, r0, heater, knee, knee_prior;
  // The default file's prior (with --config, still the default's: the yardstick).
  const double prior_knee = busrange::estimator::EstimatorConfig{}.regen_clip.free_soc;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const ServiceScore& r = scores[i];
    if (r.days.at(0).heater_steps > 0) heater.push_back(100 * std::fabs(r.days.at(0).heater_W / draws[i].heater_W - 1));
    announced.push_back(r.block_announced_pp);
    unannounced.push_back(r.block_unannounced_pp);
    r0.push_back(100 * std::fabs(r.days.at(0).r0_learnt_ohm / r.days.at(0).r0_true_ohm - 1));
    knee.push_back(100 * std::fabs(r.days.at(1).knee_first - r.days.at(1).knee_true));
    knee_prior.push_back(100 * std::fabs(prior_knee - r.days.at(1).knee_true));
    range.push_back(r.max_range_error_pct);
    coverage.push_back(r.band_coverage);
    soc.push_back(r.max_soc_error_after_pp);
    soh.push_back(r.max_soh_error_after);
  }
  const double range_p90 = percentile(range, 0.9), range_max = percentile(range, 1.0);
  const double cov_p10 = -percentile([&] { std::vector<double> m; for (double c : coverage) m.push_back(-c); return m; }(), 0.9);
  const double soc_p90 = percentile(soc, 0.9), soh_p90 = percentile(soh, 0.9);
  std::printf("%s seeds %llu-%llu (%zu draws): range error p50 %.2f p90 %.2f max %.2f %% | band coverage p50 %.1f, "
              "p10 %.1f, min %.1f %% | day-2 SoC error p50 %.2f p90 %.2f max %.2f pp | SoH error p50 %.3f p90 %.3f "
              "max %.3f\n",
              a.json ? "#" : "summary:", static_cast<unsigned long long>(a.first),
              static_cast<unsigned long long>(a.last), n, percentile(range, 0.5), range_p90, range_max,
              100 * percentile(coverage, 0.5), 100 * cov_p10, 100 * *std::min_element(coverage.begin(), coverage.end()),
              percentile(soc, 0.5), soc_p90, percentile(soc, 1.0), percentile(soh, 0.5), soh_p90, percentile(soh, 1.0));
  const double ann_p90 = percentile(announced, 0.9), unann_p90 = percentile(unannounced, 0.9);
  std::printf("%s block route-end SoC error: announced (from 10 %%) p50 %.2f p90 %.2f max %.2f pp | unannounced (from "
              "1 km after the change) p50 %.2f p90 %.2f max %.2f pp\n",
              a.json ? "#" : "summary:", percentile(announced, 0.5), ann_p90, percentile(announced, 1.0),
              percentile(unannounced, 0.5), unann_p90, percentile(unannounced, 1.0));
  std::printf("%s day-0 R0 error p50 %.1f p90 %.1f max %.1f %%\n", a.json ? "#" : "summary:", percentile(r0, 0.5),
              percentile(r0, 0.9), percentile(r0, 1.0));
  if (heater.empty()) {
    std::printf("%s day-0 heater power: learnt in no draw\n", a.json ? "#" : "summary:");
  } else {
    std::printf("%s day-0 heater power error (the %zu draws with a step learnt) p50 %.1f p90 %.1f max %.1f %%\n",
                a.json ? "#" : "summary:", heater.size(), percentile(heater, 0.5), percentile(heater, 0.9),
                percentile(heater, 1.0));
  }
  // The BMS charge limit's knee (ChargeLimitLearner) on day 1's morning, after day 0 and its
  // night's charge: what the range run starts from. SoC bins are 5 pp.
  const double knee_p50 = percentile(knee, 0.5), knee_p90 = percentile(knee, 0.9);
  const double prior_p90 = percentile(knee_prior, 0.9);
  std::printf("%s day-1 morning BMS knee error p50 %.1f p90 %.1f max %.1f pp (the prior %.2f: p50 %.1f p90 %.1f max "
              "%.1f pp)\n",
              a.json ? "#" : "summary:", knee_p50, knee_p90, percentile(knee, 1.0), prior_knee,
              percentile(knee_prior, 0.5), prior_p90, percentile(knee_prior, 1.0));
  if (!a.check) return 0;
  bool ok = true;
  const auto bound = [&](bool holds, const char* what) {
    if (!holds) {
      std::fprintf(stderr, "matrix_report: bound failed: %s\n", what);
      ok = false;
    }
  };
  bound(range_p90 <= 5.0, "range error p90 <= 5 %");
  bound(range_max <= 8.0, "range error max <= 8 %");
  bound(cov_p10 >= 0.80, "band coverage >= 80 % in 90 % of the draws");
  bound(soc_p90 <= 1.0, "day-2 SoC error p90 <= 1 pp");
  bound(soh_p90 <= 0.02, "SoH error p90 <= 0.02");
  bound(ann_p90 <= 2.0, "block route-end SoC error, announced, p90 <= 2 pp");
  bound(unann_p90 <= 2.0, "block route-end SoC error, unannounced, p90 <= 2 pp");
  // The issue sets no bound on the knee; these guard the learning: better than the prior it
  // replaces at p50 and p90 whichever way the ECU spends the night, and awake (the night's
  // charge sweeps the taper) within 5 pp in half of the draws (seeds 1-20: 0.3, 101-120: 3.0).
  bound(knee_p50 < percentile(knee_prior, 0.5), "day-1 morning BMS charge knee error p50 below the prior's");
  bound(knee_p90 < prior_p90, "day-1 morning BMS charge knee error p90 below the prior's");
  if (a.awake_while_charging) bound(knee_p50 <= 5.0, "day-1 morning BMS charge knee error p50 <= 5 pp");
  return ok ? 0 : 1;
}
