// busrange route: a drive cycle as a route profile CSV (busrange-ecu --route, busrange
// evaluate --route): the block a route planner would load, `--laps` laps of the cycle.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "sim/cycles/drive_cycle.hpp"
#include "sim/cycles/route_profile.hpp"
#include "tools/busrange/command.hpp"
#include "tools/busrange/options.hpp"
#include "tools/common/output_path.hpp"

namespace busrange::cli {
namespace {

struct RouteArgs {
  std::string cycle, output;
  int laps = 1;
};

[[noreturn]] void fail(const std::string& what, int code) {
  std::fprintf(stderr, "busrange route: %s\n", what.c_str());
  throw Exit{code};
}

void run(const RouteArgs& a) {
  sim::DriveCycle cycle;
  std::string error;
  if (const Status s = sim::load_drive_cycle(a.cycle, cycle, error); s != Status::kOk) fail(error, exit_code_for(s));
  estimator::RouteProfile route;
  if (!(cycle.distance_m() * a.laps < 1e7)) {
    fail(a.cycle + ": " + std::to_string(a.laps) + " laps are " + std::to_string(cycle.distance_m() * a.laps * 1e-3) +
             " km: a route profile is at most 10,000 km",
         kExitBadInput);
  }
  if (sim::route_from_cycle(cycle, a.laps, route) != Status::kOk) {
    fail(a.cycle + ": the cycle goes nowhere (no distance): no route", kExitBadInput);
  }
  if (std::string why; !output_path_is_safe(a.output, {a.cycle}, why)) fail(why, kExitIo);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> owned(nullptr, &std::fclose);
  std::FILE* out = stdout;
  if (a.output != "-") {
    owned.reset(std::fopen(a.output.c_str(), "w"));
    if (!owned) fail(a.output + ": cannot write: " + std::strerror(errno), kExitIo);
    out = owned.get();
  }
  const std::string comment = std::to_string(a.laps) + " lap(s) of " + cycle.name() + ", " +
                              std::to_string(route.size) + " points (busrange route)";
  sim::write_route_csv(out, route, comment.c_str());
  if (owned && (std::ferror(owned.get()) || std::fclose(owned.release()) != 0)) {
    fail(a.output + ": write failed", kExitIo);
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<RouteArgs>();
  CLI::App* sub = root.add_subcommand("route", "A drive cycle as a route profile CSV (busrange-ecu --route)");
  sub->add_option("--cycle", args->cycle, "drive cycle CSV (data/cycles/)")->required();
  sub->add_option("--laps", args->laps, "laps of the cycle in the route (as busrange vbus drive --laps)")
      ->check(whole_in(1, 1000))
      ->capture_default_str();
  sub->add_option("-o,--output", args->output, "the route CSV to write ('-': standard output)")->required();
  sub->callback([args] { run(*args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
