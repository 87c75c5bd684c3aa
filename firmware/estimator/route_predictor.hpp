// RoutePredictor: route completion, the bus model run over a stored route profile ahead of
// the bus.
//
// The profile is speed and grade against distance from the route's start (a fixed-
// capacity table; linear between points), converted to the scalar once when it is set.
// The distance still to go comes from the route command message; the bus is at
// profile_length - distance_to_go. One prediction pass integrates the model from there to
// the end in distance steps of route.step_m: over a step from speed v0 to v1 the bus drives
// at the mean speed (at least kMinSpeed_m_s, so a stop in the profile costs aux energy but
// no infinite time) with acceleration (v1^2 - v0^2) / (2 ds), for dt = ds / v. The charge is
// counted in an integer Coulomb counter from the SoC at the pass's start, the energy in an
// integer Integral (J).
//
// Time slicing: step() is called every 10 ms tick and does route.quota profile steps on one
// tick in route.every_ticks, so a long route never makes a tick overrun and the route's share
// of the ECU is fixed (the prediction changes over minutes). When a pass ends, its result is
// published and the next pass starts from the bus's position then.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/common/status.hpp"
#include "firmware/estimator/config.hpp"
#include "firmware/estimator/integral.hpp"
#include "firmware/model/bus_model.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

inline constexpr std::size_t kRouteCapacity = 128;

// A route as it is loaded (a file, a message): SI, double.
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
        !(p.distance_m >= 0.0 && p.distance_m < 1.0e7) ||
        (size > 0 && !(p.distance_m > points[size - 1].distance_m))) {
      return Status::kInvalidArgument;
    }
    points[size++] = p;
    return Status::kOk;
  }
  double length_m() const { return size > 0 ? points[size - 1].distance_m - points[0].distance_m : 0.0; }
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
  static constexpr T kMinSpeed_m_s = T(0.5f);

  explicit constexpr RoutePredictor(const RouteConfig& c)
      : step_m_(numerics::from_double<T>(c.step_m)), quota_(c.quota), every_ticks_(c.every_ticks) {}

  // Replaces the profile (the old prediction is dropped); positions become relative to its
  // first point. Returns: kOk; kInvalidArgument (fewer than two points).
  Status set_profile(const RouteProfile& p) {
    if (p.size < 2) return Status::kInvalidArgument;
    for (std::size_t i = 0; i < p.size; ++i) {
      points_[i] = {numerics::from_double<T>(p.points[i].distance_m - p.points[0].distance_m),
                    numerics::from_double<T>(p.points[i].speed_m_s), numerics::from_double<T>(p.points[i].grade)};
    }
    size_ = p.size;
    prediction_ = RoutePrediction<T>{};
    running_ = false;
    return Status::kOk;
  }
  bool has_profile() const { return size_ >= 2; }

  // One time slice. distance_to_go_m: from the route message; soc, capacity_As: now.
  void step(const model::BusModel<T, Regen>& bus, T distance_to_go_m, T soc, T capacity_As, T aux_power_W) {
    if (!has_profile()) return;
    if (++tick_ < every_ticks_) return;
    tick_ = 0;
    if (!running_) {
      const T len = points_[size_ - 1].distance_m;
      const T to_go = numerics::clamp(distance_to_go_m, T(0), len);
      position_m_ = len - to_go;
      start_m_ = position_m_;
      counter_ = numerics::CoulombCounter<T>::from_scalar(capacity_As, soc);
      energy_.reset();
      segment_ = 0;
      running_ = true;
    }
    const T end_m = points_[size_ - 1].distance_m;
    for (std::uint32_t k = 0; k < quota_ && position_m_ < end_m; ++k) {
      const T ds = numerics::min(end_m - position_m_, step_m_);
      const Point a = at(position_m_);
      const Point b = at(position_m_ + ds);
      const T v = numerics::max(T(0.5f) * (a.speed_m_s + b.speed_m_s), kMinSpeed_m_s);
      const T dt = ds / v;
      model::ModelInputs<T> in;
      in.speed_m_s = v;
      in.accel_m_s2 = (b.speed_m_s * b.speed_m_s - a.speed_m_s * a.speed_m_s) / (T(2) * ds);
      in.grade = T(0.5f) * (a.grade + b.grade);
      in.aux_power_W = aux_power_W;
      const model::ModelOutputs<T> o = bus.step(in, counter_.soc());
      static_cast<void>(counter_.add(o.battery_current_A, dt));  // clamped at 0: the prediction says so
      static_cast<void>(energy_.add(o.battery_power_W, dt));
      position_m_ += ds;
    }
    if (!(position_m_ < end_m)) {
      const T covered = end_m - start_m_;
      prediction_.valid = true;
      prediction_.end_soc = counter_.soc();
      prediction_.energy_J = energy_.value();
      prediction_.distance_m = covered;
      prediction_.consumption_J_m = covered > T(0) ? energy_.value() / covered : T(0);
      running_ = false;
    }
  }

  const RoutePrediction<T>& prediction() const { return prediction_; }

  // The route's grade where the bus is now (distance_to_go_m from the route message), for the
  // model's step: linear between the points, held beyond the ends; 0 without a profile.
  T grade_at_to_go(T distance_to_go_m) const {
    if (!has_profile()) return T(0);
    const T s = points_[size_ - 1].distance_m - distance_to_go_m;
    if (!(s > points_[0].distance_m)) return points_[0].grade;
    if (!(s < points_[size_ - 1].distance_m)) return points_[size_ - 1].grade;
    std::size_t lo = 0, hi = size_ - 1;  // points_[lo] <= s < points_[hi]
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (points_[mid].distance_m > s ? hi : lo) = mid;
    }
    const T t = (s - points_[lo].distance_m) / (points_[hi].distance_m - points_[lo].distance_m);
    return points_[lo].grade + t * (points_[hi].grade - points_[lo].grade);
  }

 private:
  struct Point {
    T distance_m;
    T speed_m_s;
    T grade;
  };
  // Linear in distance; the search resumes at the last segment (the pass moves forward).
  Point at(T s) {
    const std::size_t last = size_ - 1;
    if (!(s > points_[0].distance_m)) return points_[0];
    if (!(s < points_[last].distance_m)) return points_[last];
    if (segment_ >= last || points_[segment_].distance_m > s) segment_ = 0;
    while (points_[segment_ + 1].distance_m < s) ++segment_;
    const Point& p0 = points_[segment_];
    const Point& p1 = points_[segment_ + 1];
    const T t = (s - p0.distance_m) / (p1.distance_m - p0.distance_m);
    return {s, p0.speed_m_s + t * (p1.speed_m_s - p0.speed_m_s), p0.grade + t * (p1.grade - p0.grade)};
  }

  T step_m_;
  std::uint32_t quota_;
  std::uint32_t every_ticks_;
  std::uint32_t tick_ = 0;  // calls since the last slice
  std::array<Point, kRouteCapacity> points_{};
  std::size_t size_ = 0;
  RoutePrediction<T> prediction_{};
  numerics::CoulombCounter<T> counter_{1.0, 0.0};
  Integral<T> energy_{1.0};  // J (a 20 m step at 0.5 m/s and 200 kW is 8 MJ)
  T position_m_ = T(0);
  T start_m_ = T(0);
  std::size_t segment_ = 0;
  bool running_ = false;
};

}  // namespace busrange::estimator
