// busrange route: a drive cycle as a route profile CSV (busrange-ecu --route, busrange
// evaluate --route): the block a route planner would load, `--laps` laps of the cycle. With
// --image, the route image the ECU loads instead (firmware/estimator/route_image.hpp), from the
// cycle or from a route file (--from).
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "sim/cycles/drive_cycle.hpp"
#include "sim/cycles/route_profile.hpp"
#include "tools/busrange/command.hpp"
#include "tools/busrange/options.hpp"
#include "tools/common/output_path.hpp"
#include "tools/common/route_file.hpp"

namespace busrange::cli {
namespace {

struct RouteArgs {
  std::string cycle, from, output;
  int laps = 1;
  bool image = false;
};

[[noreturn]] void fail(const std::string& what, int code) {
  std::fprintf(stderr, "busrange route: %s\n", what.c_str());
  throw Exit{code};
}

// The route of --cycle (its laps) or --from.
estimator::RouteProfile route_of(const RouteArgs& a, std::string& name) {
  estimator::RouteProfile route;
  std::string error;
  if (!a.from.empty()) {
    if (const Status s = read_route_file(a.from, route, error); s != Status::kOk) fail(error, exit_code_for(s));
    if (route.size < 2) fail(a.from + ": fewer than two points: no route", kExitBadInput);
    name = a.from;
    return route;
  }
  sim::DriveCycle cycle;
  if (const Status s = sim::load_drive_cycle(a.cycle, cycle, error); s != Status::kOk) fail(error, exit_code_for(s));
  if (!(cycle.distance_m() * a.laps < 1e7)) {
    fail(a.cycle + ": " + std::to_string(a.laps) + " laps are " + std::to_string(cycle.distance_m() * a.laps * 1e-3) +
             " km: a route profile is at most 10,000 km",
         kExitBadInput);
  }
  if (sim::route_from_cycle(cycle, a.laps, route) != Status::kOk) {
    fail(a.cycle + ": the cycle goes nowhere (no distance): no route", kExitBadInput);
  }
  name = std::to_string(a.laps) + " lap(s) of " + cycle.name();
  return route;
}

void run(const RouteArgs& a) {
  std::string name;
  const estimator::RouteProfile route = route_of(a, name);
  std::vector<std::uint8_t> image;
  if (a.image) {
    if (a.output == "-") fail("a route image is binary: give a file with -o", kExitUsage);
    std::string error;
    if (route_image_of(route, image, error) != Status::kOk) fail(name + ": " + error, kExitBadInput);
  }
  if (std::string why; !output_path_is_safe(a.output, {a.cycle, a.from}, why)) fail(why, kExitIo);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> owned(nullptr, &std::fclose);
  std::FILE* out = stdout;
  if (a.output != "-") {
    owned.reset(std::fopen(a.output.c_str(), a.image ? "wb" : "w"));
    if (!owned) fail(a.output + ": cannot write: " + std::strerror(errno), kExitIo);
    out = owned.get();
  }
  if (a.image) {
    std::fwrite(image.data(), 1, image.size(), out);
  } else {
    const std::string comment = name + ", " + std::to_string(route.size) + " points (busrange route)";
    sim::write_route_csv(out, route, comment.c_str());
  }
  if (owned && (std::ferror(owned.get()) || std::fclose(owned.release()) != 0)) {
    fail(a.output + ": write failed", kExitIo);
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<RouteArgs>();
  CLI::App* sub = root.add_subcommand("route", "A drive cycle as a route profile CSV (busrange-ecu --route)");
  auto* cycle = sub->add_option("--cycle", args->cycle, "drive cycle CSV (data/cycles/)");
  auto* from = sub->add_option("--from", args->from, "a route file (CSV or image) instead of a cycle");
  cycle->excludes(from);
  from->excludes(cycle);
  sub->add_flag("--image", args->image,
                "write the route image the ECU loads (binary; docs/firmware.md) instead of the CSV");
  sub->add_option("--laps", args->laps, "laps of the cycle in the route (as busrange vbus drive --laps)")
      ->check(whole_in(1, 1000))
      ->capture_default_str();
  sub->add_option("-o,--output", args->output, "the route CSV or image to write ('-': standard output, CSV only)")->required();
  sub->callback([args] {
    if (args->cycle.empty() && args->from.empty()) {
      std::fprintf(stderr, "busrange route: give --cycle or --from\n");
      throw Exit{kExitUsage};
    }
    run(*args);
  });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
