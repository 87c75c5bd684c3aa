// busrange vbus <scenario>: the virtual bus. Runs a scenario through the plant and its
// sensors, writes the CAN log (candump -L; .gz compressed) and the truth CSV.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "tools/busrange/command.hpp"
#include "tools/busrange/options.hpp"
#include "tools/common/output_path.hpp"
#include "tools/busrange/json_writer.hpp"
#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/plant/plant_toml.hpp"
#include "sim/vbus/scenarios/scenarios.hpp"
#include "sim/vbus/scenarios/service.hpp"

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
  // charge, service
  double charge_s = 1800;
  double charger_kw = 150;
  // service
  int days = 3;
  std::vector<std::string> routes;  // CYCLE[:LAPS[:ROUTE_ID]]
  double charge_to_soc = 0.95;
  double depot_rest_s = 1800;
  double day_length_s = 86400;
  double rest_step_s = 1.0;
  bool ecu_off_while_charging = false;
  bool last_day_to_reserve = false;
  bool unannounced_route_changes = false;
  CLI::Option* truth_every_option = nullptr;  // given or not (service writes a row a second by default)
};

// --route CYCLE[:LAPS[:ROUTE_ID]]: the trailing whole numbers are the laps and the route id
// (a cycle path may itself hold ':'). Default: 1 lap, route id 42 + the leg's index.
struct RouteSpec {
  std::string cycle;
  long long laps = 1;
  long long route_id = -1;  // < 0: the default
};

bool whole_number(const std::string& t, long long& v) {
  if (t.empty() || t.size() > 12 || t.find_first_not_of("0123456789") != std::string::npos) return false;
  v = std::strtoll(t.c_str(), nullptr, 10);
  return true;
}

std::string parse_route(const std::string& text, RouteSpec& out) {
  RouteSpec r;
  std::vector<long long> numbers;
  std::string rest = text;
  for (int k = 0; k < 2; ++k) {
    const std::size_t colon = rest.rfind(':');
    long long v = 0;
    if (colon == std::string::npos || !whole_number(rest.substr(colon + 1), v)) break;
    numbers.insert(numbers.begin(), v);
    rest.resize(colon);
  }
  r.cycle = rest;
  if (r.cycle.empty()) return "no cycle file in '" + text + "' (CYCLE[:LAPS[:ROUTE_ID]])";
  if (!numbers.empty()) r.laps = numbers[0];
  if (numbers.size() > 1) r.route_id = numbers[1];
  if (r.laps < 1 || r.laps > 10000) return "laps " + std::to_string(r.laps) + " in '" + text + "' is outside [1, 10000]";
  if (r.route_id > 64255) return "route id " + std::to_string(r.route_id) + " in '" + text + "' is outside [0, 64255]";
  out = r;
  return {};
}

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
    if (!r.days.empty()) {
      j.begin_array("days");
      for (const sim::ServiceDay& d : r.days) {
        j.begin()
            .num("day", d.day)
            .num("key_on_s", d.key_on_s)
            .num("key_off_s", d.key_off_s)
            .num("distance_km", d.distance_m * 1e-3)
            .num("laps", d.laps)
            .num("soc_at_key_on", d.soc_at_key_on)
            .num("soc_at_key_off", d.soc_at_key_off)
            .boolean("reached_reserve", d.reached_reserve)
            .boolean("charged", d.soc_after_charge >= 0);
        if (d.soc_after_charge >= 0) {
          j.num("charge_start_s", d.charge_start_s)
              .num("charge_end_s", d.charge_end_s)
              .num("charger_kWh", d.charger_kWh)
              .num("charge_Ah", d.charge_Ah)
              .num("soc_after_charge", d.soc_after_charge)
              .str("charge_end", d.charge_end);
        }
        j.end();
      }
      j.end_array();
    }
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
  for (const sim::ServiceDay& d : r.days) {
    std::printf("  day %d: key-on %.0f s, %.3f km in %d laps, SoC %.4f -> %.4f at key-off%s", d.day, d.key_on_s,
                d.distance_m * 1e-3, d.laps, d.soc_at_key_on, d.soc_at_key_off, d.reached_reserve ? " (reserve)" : "");
    if (d.soc_after_charge >= 0) {
      std::printf("; charger %.0f-%.0f s, %.3f kWh (%.1f Ah) to SoC %.4f (stopped by: %s)", d.charge_start_s,
                  d.charge_end_s, d.charger_kWh, d.charge_Ah, d.soc_after_charge, d.charge_end.c_str());
    }
    std::printf("\n");
  }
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
  // The range and service runs are hours or days long: their CAN log (GBs) only on request.
  const bool log_by_default = scenario != "range" && scenario != "service";
  c.log_path = a.no_log ? "" : !a.log.empty() ? a.log : log_by_default ? scenario + ".log" : "";
  c.truth_path = a.no_truth ? "" : !a.truth.empty() ? a.truth : scenario + "_truth.csv";
  std::vector<RouteSpec> routes;
  std::vector<std::string> inputs = {a.plant, a.cycle};
  for (const std::string& text : a.routes) {
    RouteSpec r;
    if (const std::string why = parse_route(text, r); !why.empty()) fail("--route: " + why, kExitUsage);
    routes.push_back(r);
    inputs.push_back(r.cycle);
  }
  for (const std::string& out : {c.log_path, c.truth_path}) {
    for (const std::string& in : inputs) {
      if (std::string why; !output_path_is_safe(out, {in}, why)) fail(why, kExitIo);
    }
  }
  if (!c.log_path.empty() && c.log_path == c.truth_path) fail(c.log_path + ": given as both --log and --truth", kExitUsage);
  c.truth_every = a.truth_every;
  // A service run's truth at 10 ms would be GBs: a row a second unless --truth-every is given.
  if (scenario == "service" && (a.truth_every_option == nullptr || a.truth_every_option->count() == 0)) c.truth_every = 100;
  c.progress = !a.quiet;
  if (a.initial_soc >= 0) {
    c.initial_soc = a.initial_soc;
  } else {
    c.initial_soc = scenario == "range" || scenario == "service" ? 0.95 : scenario == "charge" ? 0.3 : 0.85;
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
    } else if (scenario == "service") {
      std::deque<sim::DriveCycle> cycles;  // stable addresses for the legs
      sim::ServiceOptions o;
      o.days = a.days;
      o.day_legs.emplace_back();
      for (std::size_t i = 0; i < routes.size(); ++i) {
        cycles.push_back(load_cycle(routes[i].cycle));
        const long long id = routes[i].route_id >= 0 ? routes[i].route_id : 42 + static_cast<long long>(i);
        o.day_legs.back().push_back({&cycles.back(), static_cast<int>(routes[i].laps), static_cast<std::uint16_t>(id)});
      }
      o.layover_s = a.layover_s;
      o.announce_route_changes = !a.unannounced_route_changes;
      o.last_day_to_reserve = a.last_day_to_reserve;
      o.depot_rest_before_charge_s = a.depot_rest_s;
      o.charger_kW = a.charger_kw;
      o.charge_to_soc = a.charge_to_soc;
      o.day_length_s = a.day_length_s;
      o.ecu_awake_while_charging = !a.ecu_off_while_charging;
      o.rest_step_s = a.rest_step_s;
      r = sim::run_service(c, o);
    } else {
      r = sim::run_charge(c, a.charge_s, a.charger_kw);
    }
  } catch (const sim::ScenarioUsageError& e) {
    fail(e.what(), kExitUsage);  // options the scenario cannot run (a duty longer than the day, ...)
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
                                      (name == "range" || name == "service" ? std::string("none") : name + ".log") + ")");
  sub->add_flag("--no-log", a.no_log, "Do not write a CAN log");
  sub->add_option("--truth", a.truth, "Truth CSV to write (default: " + name + "_truth.csv)");
  sub->add_flag("--no-truth", a.no_truth, "Do not write the truth CSV");
  CLI::Option* every = sub->add_option("--truth-every", a.truth_every,
                                       name == "service" ? "Write a truth row every N steps of 10 ms (default: 100)"
                                                         : "Write a truth row every N steps of 10 ms");
  every->check(whole_in(1, 1000000));
  if (name == "service") {
    a.truth_every_option = every;
  } else {
    every->capture_default_str();
  }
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

  CLI::App* service = vbus->add_subcommand(
      "service", "Service days: duty on routes with layovers, key-off, a depot charge, the night, key-on (issue 11)");
  add_common(service, *args, "service");
  service->add_option("--days", args->days, "Duty days (a depot charge and a night between two)")
      ->check(whole_in(1, 366))
      ->capture_default_str();
  service
      ->add_option("--route", args->routes,
                   "A leg of each day: CYCLE[:LAPS[:ROUTE_ID]], drive cycle CSV, laps (default 1), Route_Command "
                   "RouteId (default 42, 43, ... by leg); repeat for more legs, driven in order every day")
      ->required()
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::Validator(
          [](std::string& text) {
            RouteSpec r;
            return parse_route(text, r);
          },
          "CYCLE[:LAPS[:ROUTE_ID]]"));
  service->add_option("--layover-s", args->layover_s, "Layover at the terminus after each lap, s")
      ->check(finite_in(0.0, 86400.0))
      ->capture_default_str();
  service->add_option("--depot-rest-s", args->depot_rest_s, "Key-off at the depot before the charger connects, s")
      ->check(finite_in(0.0, 86400.0))
      ->capture_default_str();
  service->add_option("--charger-kw", args->charger_kw, "Depot charger DC power offered, kW (the BMS limit tapers it)")
      ->check(finite_in(1.0, 1000.0))
      ->capture_default_str();
  service->add_option("--charge-to-soc", args->charge_to_soc, "The charger stops at this true SoC")
      ->check(finite_in(0.01, 1.0))
      ->capture_default_str();
  service->add_option("--day-length-s", args->day_length_s, "Key-on of day d is at d x this, s (the night fills it)")
      ->check(finite_in(60.0, 864000.0))
      ->capture_default_str();
  service->add_option("--rest-step-s", args->rest_step_s,
                      "Plant step with the contactors open and no charger, s (a multiple of 0.01; frames keep their "
                      "cycle times; 0.01: no coarse steps)")
      ->check(finite_in(0.01, 60.0))
      ->capture_default_str();
  service->add_flag("--ecu-off-while-charging", args->ecu_off_while_charging,
                    "Body_Status.KeyState Off on the charger (default: 4 Charging, the ECU awake)");
  service->add_flag("--last-day-to-reserve", args->last_day_to_reserve,
                    "The last day drives laps of its last leg until the true SoC reaches the reserve");
  service->add_flag("--unannounced-route-changes", args->unannounced_route_changes,
                    "Route_Command keeps the first leg's RouteId all day");
  service->callback([args] { run("service", *args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
