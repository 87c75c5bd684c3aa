// busrange vbus <scenario>: the virtual bus. Runs a scenario through the plant and its
// sensors, writes the CAN log (candump -L; .gz compressed) and the truth CSV.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "tools/busrange/command.hpp"
#include "tools/busrange/options.hpp"
#include "tools/common/output_path.hpp"
#include "tools/busrange/json_writer.hpp"
#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/plant/plant_toml.hpp"
#include "sim/vbus/scenarios/scenarios.hpp"

namespace busrange::cli {
namespace {

constexpr double kJ_per_kWh = 3.6e6;
constexpr double kM_per_mi = 1609.344;

struct VbusArgs {
  std::string plant;
  std::uint64_t seed = 1;
  std::string log;
  std::string truth;
  bool no_log = false;
  bool no_truth = false;
  int truth_every = 1;
  std::string mode;  // dyno | drive; default per scenario
  double initial_soc = -1;
  bool json = false;
  bool quiet = false;
  // drive / range
  std::string cycle;
  int laps = 1;
  double layover_s = 300;
  // charge
  double charge_s = 1800;
  double charger_kw = 150;
};

[[noreturn]] void fail(const std::string& what, int code) {
  std::fprintf(stderr, "busrange vbus: %s\n", what.c_str());
  throw Exit{code};
}

sim::DriveCycle load_cycle(const std::string& path) {
  sim::DriveCycle c;
  std::string error;
  if (path.empty()) fail("--cycle FILE is required", kExitUsage);
  if (const Status s = sim::load_drive_cycle(path, c, error); s != Status::kOk) fail(error, exit_code_for(s));
  return c;
}

void print(const sim::ScenarioResult& r, const sim::ScenarioConfig& c, double wall_s, bool json) {
  const auto& e = r.energy;
  const double mi = r.distance_m / kM_per_mi;
  const double cons = e.terminal_consumed / kJ_per_kWh, regen = e.terminal_regenerated / kJ_per_kWh;
  if (json) {
    JsonWriter j;
    j.begin()
        .str("scenario", r.scenario)
        .num("seed", static_cast<double>(c.seed))
        .str("mode", c.mode == sim::LogMode::kDyno ? "dyno" : "drive")
        .num("duration_s", r.duration_s)
        .num("distance_km", r.distance_m * 1e-3)
        .num("laps", r.laps)
        .num("initial_soc", r.initial_soc)
        .num("final_soc", r.final_soc)
        .num("consumed_kWh", cons)
        .num("regenerated_kWh", regen)
        .num("consumed_kWh_per_mi", mi > 0 ? cons / mi : 0.0)
        .num("regenerated_kWh_per_mi", mi > 0 ? regen / mi : 0.0)
        .num("charger_kWh", e.charger / kJ_per_kWh)
        .num("min_voltage_V", r.min_voltage_V)
        .num("max_current_A", r.max_current_A)
        .num("min_current_A", r.min_current_A);
    if (r.true_range_km >= 0) j.num("true_range_km", r.true_range_km);
    j.begin("energy_kWh")
        .num("cells", e.cells / kJ_per_kWh)
        .num("road", e.road / kJ_per_kWh)
        .num("friction", e.friction / kJ_per_kWh)
        .num("machine", e.machine / kJ_per_kWh)
        .num("inverter", e.inverter / kJ_per_kWh)
        .num("resistive", e.resistive / kJ_per_kWh)
        .num("polarisation", e.polarisation / kJ_per_kWh)
        .num("aux", e.aux / kJ_per_kWh)
        .end();
    j.num("frames", static_cast<double>(r.frames))
        .num("frames_dropped", static_cast<double>(r.frames_dropped))
        .num("truth_rows", static_cast<double>(r.truth_rows))
        .str("log", c.log_path)
        .str("truth", c.truth_path)
        .num("wall_s", wall_s)
        .end();
    std::printf("%s\n", j.text().c_str());
    return;
  }
  std::printf("vbus %s (seed %llu): %.0f s, %.3f km, SoC %.4f -> %.4f\n", r.scenario.c_str(),
              static_cast<unsigned long long>(c.seed), r.duration_s, r.distance_m * 1e-3, r.initial_soc, r.final_soc);
  if (mi > 0) {
    std::printf("  battery terminals: consumed %.3f kWh (%.3f kWh/mi), regenerated %.3f kWh (%.3f kWh/mi)\n", cons,
                cons / mi, regen, regen / mi);
  }
  if (e.charger > 0) std::printf("  charger: %.3f kWh\n", e.charger / kJ_per_kWh);
  if (r.true_range_km >= 0) std::printf("  true range to reserve SoC: %.3f km in %d laps\n", r.true_range_km, r.laps);
  std::printf("  frames %llu (dropped %llu), truth rows %llu, %.2f s wall\n",
              static_cast<unsigned long long>(r.frames), static_cast<unsigned long long>(r.frames_dropped),
              static_cast<unsigned long long>(r.truth_rows), wall_s);
  if (!c.log_path.empty()) std::printf("  log: %s\n", c.log_path.c_str());
  if (!c.truth_path.empty()) std::printf("  truth: %s\n", c.truth_path.c_str());
}

void run(const std::string& scenario, const VbusArgs& a) {
  sim::ScenarioConfig c;
  std::string error;
  if (!a.plant.empty()) {
    if (const Status s = sim::load_plant_file(a.plant, c.plant, error); s != Status::kOk) fail(error, exit_code_for(s));
  }
  c.seed = a.seed;
  const bool dyno_default = scenario == "dyno";
  c.mode = a.mode.empty() ? (dyno_default ? sim::LogMode::kDyno : sim::LogMode::kDrive)
                          : (a.mode == "dyno" ? sim::LogMode::kDyno : sim::LogMode::kDrive);
  // The range run is hours long: its CAN log (GBs) only on request.
  const bool log_by_default = scenario != "range";
  c.log_path = a.no_log ? "" : !a.log.empty() ? a.log : log_by_default ? scenario + ".log" : "";
  c.truth_path = a.no_truth ? "" : !a.truth.empty() ? a.truth : scenario + "_truth.csv";
  for (const std::string& out : {c.log_path, c.truth_path}) {
    if (std::string why; !output_path_is_safe(out, {a.plant, a.cycle}, why)) fail(why, kExitIo);
  }
  if (!c.log_path.empty() && c.log_path == c.truth_path) fail(c.log_path + ": given as both --log and --truth", kExitUsage);
  c.truth_every = a.truth_every;
  c.progress = !a.quiet;
  if (a.initial_soc >= 0) {
    c.initial_soc = a.initial_soc;
  } else {
    c.initial_soc = scenario == "range" ? 0.95 : scenario == "charge" ? 0.3 : 0.85;
  }
  const auto t0 = std::chrono::steady_clock::now();
  sim::ScenarioResult r;
  try {
    if (scenario == "dyno") {
      r = sim::run_dyno(c);
    } else if (scenario == "drive") {
      r = sim::run_drive(c, load_cycle(a.cycle), a.laps, a.layover_s);
    } else if (scenario == "range") {
      r = sim::run_range(c, load_cycle(a.cycle), a.layover_s);
    } else {
      r = sim::run_charge(c, a.charge_s, a.charger_kw);
    }
  } catch (const sim::ScenarioError& e) {
    fail(e.what(), kExitIo);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print(r, c, wall, a.json);
}

void add_common(CLI::App* sub, VbusArgs& a, const std::string& name) {
  sub->add_option("--seed", a.seed, "Random seed: the same seed gives the same log")
      ->check(whole_in(0, 9007199254740991LL))  // 2^53 - 1: exact in the JSON summary
      ->capture_default_str();
  sub->add_option("--plant", a.plant, "Plant TOML file (data/plant/; default: the built-in mild plant)");
  sub->add_option("--log", a.log, "CAN log to write, candump -L; .gz compresses (default: " +
                                      (name == "range" ? std::string("none") : name + ".log") + ")");
  sub->add_flag("--no-log", a.no_log, "Do not write a CAN log");
  sub->add_option("--truth", a.truth, "Truth CSV to write (default: " + name + "_truth.csv)");
  sub->add_flag("--no-truth", a.no_truth, "Do not write the truth CSV");
  sub->add_option("--truth-every", a.truth_every, "Write a truth row every N steps of 10 ms")
      ->check(whole_in(1, 1000000))
      ->capture_default_str();
  sub->add_option("--mode", a.mode, "Sensor mode: dyno (clean, synchronous) or drive (jitter, drops, gaps)")
      ->check(CLI::IsMember({"dyno", "drive"}));
  sub->add_option("--initial-soc", a.initial_soc, "True SoC at the start, 0..1")->check(finite_in(0.0, 1.0));
  sub->add_flag("--json", a.json, "Print the summary as one JSON object");
  sub->add_flag("--quiet", a.quiet, "No progress lines on stderr");
}

void setup(CLI::App& root) {
  CLI::App* vbus = root.add_subcommand("vbus", "The virtual bus: scenarios that write a CAN log and a truth CSV");
  vbus->require_subcommand(1);
  auto args = std::make_shared<VbusArgs>();
  CLI::App* dyno = vbus->add_subcommand("dyno", "The dyno test day: coast-downs from several speeds, 1100 s");
  add_common(dyno, *args, "dyno");
  dyno->callback([args] { run("dyno", *args); });

  CLI::App* drive = vbus->add_subcommand("drive", "Laps of a drive cycle with stops and layovers");
  add_common(drive, *args, "drive");
  drive->add_option("--cycle", args->cycle, "Drive cycle CSV (data/cycles/)")->required();
  drive->add_option("--laps", args->laps, "Laps of the cycle")->check(whole_in(1, 10000))->capture_default_str();
  drive->add_option("--layover-s", args->layover_s, "Layover at the terminus after each lap, s")
      ->check(finite_in(0.0, 86400.0))
      ->capture_default_str();
  drive->callback([args] { run("drive", *args); });

  CLI::App* range = vbus->add_subcommand("range", "Laps from the start SoC down to the reserve: the true range");
  add_common(range, *args, "range");
  range->add_option("--cycle", args->cycle, "Drive cycle CSV of the route (data/cycles/)")->required();
  range->add_option("--layover-s", args->layover_s, "Layover after each lap, s")
      ->check(finite_in(0.0, 86400.0))
      ->capture_default_str();
  range->callback([args] { run("range", *args); });

  CLI::App* charge = vbus->add_subcommand("charge", "A depot charging session with key-off and key-on");
  add_common(charge, *args, "charge");
  charge->add_option("--charge-s", args->charge_s, "Time on the charger, s")
      ->check(finite_in(1.0, 86400.0))
      ->capture_default_str();
  charge->add_option("--charger-kw", args->charger_kw, "Charger DC power, kW")
      ->check(finite_in(1.0, 1000.0))
      ->capture_default_str();
  charge->callback([args] { run("charge", *args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
