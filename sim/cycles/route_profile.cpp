#include "sim/cycles/route_profile.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace busrange::sim {
namespace {

constexpr double kStep_s = 0.1;         // the cycle integrated at 100 ms
constexpr double kMoving_m_s = 0.1;     // slower is a stop: its time is not the step's speed

}  // namespace

Status route_from_cycle(const DriveCycle& cycle, int laps, estimator::RouteProfile& out) {
  out = estimator::RouteProfile{};
  const double lap_m = cycle.distance_m();
  if (laps < 1 || cycle.empty() || !(lap_m > 1.0)) return Status::kInvalidArgument;
  const double length_m = lap_m * laps;
  const double spacing_m =
      std::max(kRouteMinSpacing_m, length_m / static_cast<double>(estimator::kRouteCapacity - 1));
  const std::size_t steps = static_cast<std::size_t>(std::ceil(length_m / spacing_m - 1e-9));
  std::vector<double> moving_m(steps, 0.0), moving_s(steps, 0.0), grade(steps, 0.0);
  std::vector<bool> have_grade(steps, false);
  double d = 0.0;
  for (int lap = 0; lap < laps; ++lap) {
    for (double t = cycle.start_time_s(); t < cycle.end_time_s(); t += kStep_s) {
      const double dt = std::min(kStep_s, cycle.end_time_s() - t);
      const double v = 0.5 * (cycle.speed_at(t) + cycle.speed_at(t + dt));
      const std::size_t k = std::min(steps - 1, static_cast<std::size_t>(d / spacing_m));
      if (!have_grade[k]) {
        grade[k] = cycle.grade_at(t);
        have_grade[k] = true;
      }
      if (v >= kMoving_m_s) {
        moving_m[k] += v * dt;
        moving_s[k] += dt;
      }
      d += v * dt;
    }
  }
  const auto speed = [&](std::size_t k) { return moving_s[k] > 0 ? moving_m[k] / moving_s[k] : 0.0; };
  for (std::size_t k = 0; k < steps; ++k) {
    const Status s = out.add({static_cast<double>(k) * spacing_m, speed(k), grade[k]});
    if (s != Status::kOk) return s;
  }
  return out.add({length_m, speed(steps - 1), grade[steps - 1]});
}

void write_route_csv(std::FILE* out, const estimator::RouteProfile& route, const char* comment) {
  std::fprintf(out, "distance_m,speed_m_s,grade\n");
  if (comment != nullptr && *comment != '\0') std::fprintf(out, "# %s\n", comment);
  for (std::size_t i = 0; i < route.size; ++i) {
    const estimator::RoutePoint& p = route.points[i];
    std::fprintf(out, "%.6g,%.6g,%.6g\n", p.distance_m, p.speed_m_s, p.grade);
  }
}

}  // namespace busrange::sim
