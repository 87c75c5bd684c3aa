// accuracy_report: the accuracy runs and their scores (docs/firmware.md, Accuracy).
//
//   accuracy_report [--csv DIR] [--json] [RUN...]
//       the fixed runs (all, or those named: runs.hpp) and the bundled logs; the name
//       "variants" runs issue 9's plant variants (variant_runs()), also by their names
//   accuracy_report --plant FILE [--seed N] [--vehicle FILE] [--config FILE] [--cycle NAME]
//                   [--then-cycle NAME --then-after-laps N] [--layover-s S] [--name NAME]
//                   [--csv DIR] [--json]
//       one range run of any plant (a plant file; "" or "default": the built-in plant), the
//       estimator built from the vehicle file and configuration file a user would give
//       busrange-ecu (defaults: data/vehicles/xcelsior_charge_ng40.toml,
//       data/config/estimator_default.toml), never from the plant.
// --json: one object per run and line: max |range error| from 10 % of the distance on in %
// of the true total range, band coverage, max |SoC error| (pp), and the rest of the score.
// Exit codes (tools/common/exit_code.hpp): 0 ok, 2 usage, 3 malformed file, 4 I/O.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "tests/system/accuracy/runs.hpp"
#include "tools/common/exit_code.hpp"

using namespace busrange::accuracy;
using namespace busrange::cli;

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

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void print_json(const RunScore& r, const std::string& plant, std::uint64_t seed, const EstimatorSetup& setup) {
  std::printf("{\"name\": %s, \"plant\": %s, \"seed\": %llu, \"vehicle\": %s, \"config\": %s, "
              "\"true_total_km\": %.3f, \"max_range_error_pct\": %.3f, \"band_coverage\": %.4f, "
              "\"max_soc_error_pp\": %.4f, \"mean_range_error_pct\": %.3f, \"worst_range_t_s\": %.0f, "
              "\"mean_band_width_pct\": %.3f, \"soc_margin_pp\": %.4f, \"range_points\": %llu, \"wall_s\": %.2f}\n",
              json_string(r.name).c_str(), json_string(plant).c_str(), static_cast<unsigned long long>(seed),
              json_string(setup.vehicle_file).c_str(), json_string(setup.config_file).c_str(), r.true_total_km,
              r.max_range_error_pct, r.band_coverage, r.max_soc_error_pp, r.mean_range_error_pct, r.worst_range_t_s,
              r.mean_band_width_pct, r.soc_margin_pp, static_cast<unsigned long long>(r.range_points), r.wall_s);
  std::fflush(stdout);
}

int usage(const char* why) {
  std::fprintf(stderr, "accuracy_report: %s (see the comment at the top of accuracy_report.cpp)\n", why);
  return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv;
  bool json = false;
  bool single = false;
  RangeRunSpec spec;
  spec.name.clear();
  spec.seed = 1;
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--csv") {
      if (!value(csv)) return usage("--csv needs a folder");
    } else if (a == "--json") {
      json = true;
    } else if (a == "--plant") {
      if (!value(spec.plant_file)) return usage("--plant needs a file");
      if (spec.plant_file == "default") spec.plant_file.clear();
      single = true;
    } else if (a == "--seed" || a == "--then-after-laps" || a == "--layover-s") {
      if (!value(v)) return usage((a + " needs a number").c_str());
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(x >= 0)) return usage((a + ": not a number >= 0: " + v).c_str());
      if (a == "--seed") spec.seed = static_cast<std::uint64_t>(x);
      if (a == "--then-after-laps") spec.then_after_laps = static_cast<int>(x);
      if (a == "--layover-s") spec.layover_s = x;
      single = true;
    } else if (a == "--vehicle") {
      if (!value(spec.estimator.vehicle_file)) return usage("--vehicle needs a file");
      single = true;
    } else if (a == "--config") {
      if (!value(spec.estimator.config_file)) return usage("--config needs a file");
      single = true;
    } else if (a == "--cycle") {
      if (!value(spec.cycle)) return usage("--cycle needs a name (data/cycles/advisor/NAME.csv)");
      single = true;
    } else if (a == "--then-cycle") {
      if (!value(spec.then_cycle)) return usage("--then-cycle needs a name");
      single = true;
    } else if (a == "--name") {
      if (!value(spec.name)) return usage("--name needs a name");
    } else if (a.rfind("--", 0) == 0) {
      return usage(("unknown option " + a).c_str());
    } else {
      only.push_back(a);
    }
  }
  if (single && !only.empty()) return usage("give either run names or --plant and its options, not both");
  if (!spec.then_cycle.empty() && spec.then_after_laps <= 0) return usage("--then-cycle needs --then-after-laps N > 0");
  try {
    if (single) {
      if (spec.name.empty()) spec.name = "range_seed" + std::to_string(spec.seed);
      const RunScore r = run_range_streamed(spec);
      if (json) {
        print_json(r, spec.plant_file, spec.seed, spec.estimator);
      } else {
        print(r);
      }
      if (!csv.empty()) write_samples_csv(r, csv + "/" + r.name + ".csv", 10);
      return kExitOk;
    }
    const auto wanted = [&only](const std::string& n) {
      if (only.empty()) return true;
      if (only.size() == 1 && only[0] == "variants") return false;
      for (const auto& o : only) {
        if (o == n) return true;
      }
      return false;
    };
    for (const LogSpec& l : bundled_logs()) {
      if (!wanted(l.name)) continue;
      const WarmStart carried{0.02, 60.0}, rested{0.02, 7200.0};
      const std::pair<const char*, const WarmStart*> starts[] = {
          {"_cold", nullptr}, {"_warm_off2pp", &carried}, {"_warm_off2pp_rested", &rested}};
      for (const auto& [suffix, warm] : starts) {
        RunScore r = replay_log(l.name, l.log, l.truth, l.plant_file, warm);
        r.name += suffix;
        if (json) {
          print_json(r, l.plant_file, 1, EstimatorSetup{});
        } else {
          print(r);
        }
        if (!csv.empty()) write_samples_csv(r, csv + "/" + r.name + ".csv", 1);
      }
    }
    std::vector<RangeRun> runs = range_runs();
    for (const RangeRun& v : variant_runs()) {
      bool named = false;
      for (const auto& o : only) named = named || o == v.spec.name || o == "variants";
      if (named) runs.push_back(v);
    }
    for (const RangeRun& run : runs) {
      if (!wanted(run.spec.name) && run.spec.name.rfind("variant_", 0) != 0) continue;
      const RunScore r = run_range_streamed(run.spec);
      if (json) {
        print_json(r, run.spec.plant_file, run.spec.seed, run.spec.estimator);
      } else {
        print(r);
      }
      if (!csv.empty()) write_samples_csv(r, csv + "/" + r.name + ".csv", 10);
    }
  } catch (const SetupError& e) {
    std::fprintf(stderr, "accuracy_report: %s\n", e.what());
    return exit_code_for(e.status);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "accuracy_report: %s\n", e.what());
    return kExitBadInput;
  }
  return kExitOk;
}
