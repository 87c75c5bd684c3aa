// Route completion: the bus model run over a stored route profile ahead of the bus.
//
// The profile is speed and grade against distance from the route's start (a fixed-
// capacity table; linear between points). The distance still to go comes from the route
// command message; the bus is at profile_length - distance_to_go. One prediction pass
// integrates the model from there to the end in distance steps of step_m: over a step
// from speed v0 to v1 the bus drives at the mean speed (at least kMinSpeed_m_s, so a
// stop in the profile costs aux energy but no infinite time) with acceleration
// (v1^2 - v0^2) / (2 ds), for dt = ds / v. The charge is counted in an integer Coulomb
// counter from the SoC at the pass's start.
//
// Time slicing: step() does at most `quota` profile steps per call (one call per 10 ms
// tick), so a long route never makes a tick overrun. When a pass ends, its result is
// published and the next pass starts from the bus's position then.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/common/status.hpp"
#include "firmware/model/bus_model.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

inline constexpr std::size_t kRouteCapacity = 128;

struct RoutePoint {
  double distance_m;  // from the route's start, strictly increasing
  double speed_m_s;   // >= 0
  double grade;       // rise/run
};

struct RouteProfile {
  std::array<RoutePoint, kRouteCapacity> points{};
  std::size_t size = 0;

  // Appends a point. Returns: kOk; kFull; kInvalidArgument (distance not increasing,
  // negative or non-finite speed, non-finite grade).
  Status add(const RoutePoint& p) {
    if (size == kRouteCapacity) return Status::kFull;
    if (!(p.speed_m_s >= 0.0 && p.speed_m_s < 100.0) || !(p.grade > -1.0 && p.grade < 1.0) ||
        !(p.distance_m >= 0.0) || (size > 0 && !(p.distance_m > points[size - 1].distance_m))) {
      return Status::kInvalidArgument;
    }
    points[size++] = p;
    return Status::kOk;
  }
  double length_m() const { return size > 0 ? points[size - 1].distance_m : 0.0; }
};

template <typename T>
struct RoutePrediction {
  bool valid = false;        // a pass has completed for the current route
  T end_soc = T(0);          // predicted SoC at the route's end
  T energy_J = T(0);         // battery energy over the remaining route (net of regen)
  T distance_m = T(0);       // the remaining route the pass covered
  T consumption_J_m = T(0);  // energy_J / distance_m (0 if no distance)
};

template <typename T, typename Regen>
class RoutePredictor {
 public:
  static constexpr double kMinSpeed_m_s = 0.5;

  RoutePredictor(double step_m, std::uint32_t quota) : step_m_(step_m), quota_(quota) {}

  // Replaces the profile (the old prediction is dropped). Returns: kOk; kInvalidArgument
  // (fewer than two points).
  Status set_profile(const RouteProfile& p) {
    if (p.size < 2) return Status::kInvalidArgument;
    profile_ = p;
    prediction_ = RoutePrediction<T>{};
    running_ = false;
    return Status::kOk;
  }
  bool has_profile() const { return profile_.size >= 2; }

  // One time slice. distance_to_go_m: from the route message; soc, capacity_As: now.
  void step(const model::BusModel<T, Regen>& bus, double distance_to_go_m, double soc,
            double capacity_As, T aux_power_W) {
    if (!has_profile()) return;
    if (!running_) {
      const double len = profile_.length_m();
      const double to_go = distance_to_go_m < 0 ? 0 : (distance_to_go_m > len ? len : distance_to_go_m);
      position_m_ = profile_.points[0].distance_m + len - to_go;
      end_m_ = profile_.points[0].distance_m + len;
      start_m_ = position_m_;
      counter_ = numerics::CoulombCounter<T>(capacity_As, soc);
      energy_J_ = 0.0;
      segment_ = 0;
      running_ = true;
    }
    for (std::uint32_t k = 0; k < quota_ && position_m_ < end_m_; ++k) {
      const double ds = end_m_ - position_m_ < step_m_ ? end_m_ - position_m_ : step_m_;
      const Sample a = at(position_m_);
      const Sample b = at(position_m_ + ds);
      double v = 0.5 * (a.speed + b.speed);
      if (v < kMinSpeed_m_s) v = kMinSpeed_m_s;
      const double dt = ds / v;
      model::ModelInputs<T> in;
      in.speed_m_s = static_cast<T>(v);
      in.accel_m_s2 = static_cast<T>((b.speed * b.speed - a.speed * a.speed) / (2.0 * ds));
      in.grade = static_cast<T>(0.5 * (a.grade + b.grade));
      in.aux_power_W = aux_power_W;
      const model::ModelOutputs<T> o = bus.step(in, counter_.soc());
      counter_.add(o.battery_current_A, static_cast<T>(dt));
      energy_J_ += static_cast<double>(o.battery_power_W) * dt;
      position_m_ += ds;
    }
    if (position_m_ >= end_m_) {
      const double covered = end_m_ - start_m_;
      prediction_.valid = true;
      prediction_.end_soc = counter_.soc();
      prediction_.energy_J = static_cast<T>(energy_J_);
      prediction_.distance_m = static_cast<T>(covered);
      prediction_.consumption_J_m = covered > 0 ? static_cast<T>(energy_J_ / covered) : T(0);
      running_ = false;
    }
  }

  const RoutePrediction<T>& prediction() const { return prediction_; }

 private:
  struct Sample {
    double speed;
    double grade;
  };
  // Linear in distance; the search resumes at the last segment (the pass moves forward).
  Sample at(double s) {
    const std::size_t last = profile_.size - 1;
    if (s <= profile_.points[0].distance_m) return {profile_.points[0].speed_m_s, profile_.points[0].grade};
    if (s >= profile_.points[last].distance_m) return {profile_.points[last].speed_m_s, profile_.points[last].grade};
    if (segment_ >= last || profile_.points[segment_].distance_m > s) segment_ = 0;
    while (profile_.points[segment_ + 1].distance_m < s) ++segment_;
    const RoutePoint& p0 = profile_.points[segment_];
    const RoutePoint& p1 = profile_.points[segment_ + 1];
    const double t = (s - p0.distance_m) / (p1.distance_m - p0.distance_m);
    return {p0.speed_m_s + t * (p1.speed_m_s - p0.speed_m_s), p0.grade + t * (p1.grade - p0.grade)};
  }

  double step_m_;
  std::uint32_t quota_;
  RouteProfile profile_{};
  RoutePrediction<T> prediction_{};
  numerics::CoulombCounter<T> counter_{1.0, 0.0};
  double position_m_ = 0.0;
  double start_m_ = 0.0;
  double end_m_ = 0.0;
  double energy_J_ = 0.0;
  std::size_t segment_ = 0;
  bool running_ = false;
};

}  // namespace busrange::estimator
