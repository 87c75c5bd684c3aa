// busrange import: measured data as a candump log on the bus DBC (docs/real-data.md), so that
// it replays through the firmware like the virtual bus's logs.
//   busrange import tum-i3 TRIP.csv -o LOG [--truth T.csv] [--route R.csv] [--vehicle F] ...
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "sim/config/vehicle_toml.hpp"
#include "tools/busrange/command.hpp"
#include "tools/busrange/import/tum_i3.hpp"
#include "tools/busrange/json_writer.hpp"
#include "tools/busrange/options.hpp"
#include "tools/common/output_path.hpp"

namespace busrange::cli {
namespace {

struct ImportArgs {
  std::string trip, log, truth, route, vehicle;
  double grade_window_m = 200.0, reserve_soc = -1;  // < 0: the vehicle file's
  bool no_grade = false, json = false;
};

[[noreturn]] void fail(const std::string& what, int code) {
  std::fprintf(stderr, "busrange import: %s\n", what.c_str());
  throw Exit{code};
}

void run(const ImportArgs& a) {
  for (const std::string& out : {a.log, a.truth, a.route}) {
    if (std::string why; !output_path_is_safe(out, {a.trip, a.vehicle}, why)) fail(why, kExitIo);
  }
  // The outputs must differ from each other too, by any name (./x and x are one file).
  const auto same = [](const std::string& x, const std::string& y) {
    if (x.empty() || y.empty()) return false;
    std::error_code ec;
    const std::filesystem::path px = std::filesystem::weakly_canonical(x, ec), py = std::filesystem::weakly_canonical(y, ec);
    return x == y || (!px.empty() && px == py);
  };
  if (same(a.log, a.truth) || same(a.log, a.route) || same(a.truth, a.route)) {
    fail("the log, truth and route outputs must be different files", kExitUsage);
  }
  import::ImportOptions o;
  std::string error;
  if (!a.vehicle.empty()) {
    if (const Status s = sim::load_vehicle_file(a.vehicle, o.vehicle, error); s != Status::kOk) {
      fail(error, exit_code_for(s));
    }
  }
  o.grade = !a.no_grade;
  o.grade_window_m = a.grade_window_m;
  o.reserve_soc = a.reserve_soc >= 0 ? a.reserve_soc : o.vehicle.reserve_soc;
  import::Trip trip;
  if (const Status s = import::read_trip(a.trip, trip, error); s != Status::kOk) fail(error, exit_code_for(s));
  for (const std::string& d : trip.dropped) std::fprintf(stderr, "busrange import: %s\n", d.c_str());
  import::ImportResult r;
  if (const Status s = import::import_trip(trip, o, a.log, a.truth, a.route, r, error); s != Status::kOk) {
    fail(error, exit_code_for(s));
  }
  std::FILE* out = a.log == "-" ? stderr : stdout;  // the log itself on stdout: the summary goes aside
  if (a.json) {
    JsonWriter j;
    j.begin().str("trip", a.trip).str("log", a.log).num("rows", r.rows).num("dropped_rows", trip.dropped.size());
    j.num("frames", r.frames);
    j.num("saturated", r.saturated).num("held_aux_readings", r.held_readings).num("duration_s", r.duration_s).num("distance_km", r.distance_km);
    j.num("soc_start", r.soc_start).num("soc_end", r.soc_end).num("battery_kWh", r.battery_kWh);
    j.num("max_abs_grade", r.max_abs_grade).end();
    std::fprintf(out, "%s\n", j.text().c_str());
  } else {
    std::fprintf(out, "%s: %llu rows, %.0f s, %.2f km, SoC %.1f -> %.1f %%, %.3f kWh at the battery; %llu frames -> %s\n",
                a.trip.c_str(), static_cast<unsigned long long>(r.rows), r.duration_s, r.distance_km,
                100 * r.soc_start, 100 * r.soc_end, r.battery_kWh, static_cast<unsigned long long>(r.frames),
                a.log.c_str());
    if (r.held_readings > 0) {
      std::fprintf(out, "  %llu aux power readings above 10 kW were no readings: the last one held\n",
                  static_cast<unsigned long long>(r.held_readings));
    }
    if (r.saturated > 0) {
      std::fprintf(out, "  %llu values beyond their DBC range were sent clamped\n",
                  static_cast<unsigned long long>(r.saturated));
    }
  }
}

void setup(CLI::App& root) {
  CLI::App* imp = root.add_subcommand("import", "Measured data as a candump log on the bus DBC (docs/real-data.md)");
  imp->require_subcommand(1);
  auto args = std::make_shared<ImportArgs>();
  CLI::App* sub = imp->add_subcommand(
      "tum-i3", "A BMW i3 trip of the TU Munich dataset (10 Hz CSV): log, truth CSV, route profile");
  sub->add_option("trip", args->trip, "the trip CSV (TripA01.csv ...)")->required();
  sub->add_option("-o,--log", args->log, "the candump log to write (.gz compresses)")->required();
  sub->add_option("--truth", args->truth, "the truth CSV to write: the car's SoC, the trip's range truth");
  sub->add_option("--route", args->route, "the route profile CSV to write (distance, speed, grade of the trip)");
  sub->add_option("--vehicle", args->vehicle, "vehicle TOML file: BMS_Limits' currents (default: the built-in bus)");
  sub->add_option("--grade-window-m", args->grade_window_m, "the elevation is smoothed over this distance")
      ->check(finite_in(10, 5000))
      ->capture_default_str();
  sub->add_flag("--no-grade", args->no_grade, "a level route profile");
  sub->add_option("--reserve-soc", args->reserve_soc, "the range truth's reserve SoC (default: the vehicle file's)")
      ->check(finite_in(0, 0.5));
  sub->add_flag("--json", args->json, "print the summary as one JSON object");
  sub->callback([args] { run(*args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
