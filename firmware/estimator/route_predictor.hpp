// RoutePredictor: route and block completion, the bus model run over the road ahead of the
// bus: the rest of the active route and the block's later routes.
//
// The active profile is speed and grade against distance from the route's start (a fixed-
// capacity table; linear between points), converted to the scalar once when it is set (the
// estimator holds only this one). The block's later routes are views of profiles the app
// holds (its route table: RouteView, already in the scalar); the estimator keeps a pointer.
// The distance still to go comes from the route command message and runs to the END OF THE
// BLOCK: the active route's part of it is to_go minus the later routes' lengths; where that is
// more than the active route, the route is driven again (a loop route, laps of it) from where
// the rest fits; where it is less (the message is further along than the RouteId says), the
// pass starts inside the later routes. Without later routes (one route, as the ECU's file) the
// bus is at profile_length - distance_to_go, as before the block.
// One prediction pass integrates the model from there to the end in distance steps of
// route.step_m: over a step from speed v0 to v1 the bus drives at the mean speed (at least
// kMinSpeed_m_s, so a stop in the profile costs aux energy but no infinite time) with
// acceleration (v1^2 - v0^2) / (2 ds), for dt = ds / v. Per pass: the model's battery energy
// (integer Integral, J), its traction part (the energy less the aux power's), its driving time,
// its own SoC (integer Coulomb counter from the SoC at the pass's start).
// The road behind: the pass starts route.back_m (rounded to whole window segments) behind the
// bus when the active route has that much behind it, and the model's traction over that
// stretch is compared with the measured traction over the same last metres (the energy
// window's newest segments): ratio = measured / modelled, the look-ahead's correction (it holds
// the profile's smoothing, the bus's mass and drive line as they are today, and a road that is
// not the profile's: a route change nobody announced). Kept from pass to pass; measured again
// for a new route (until then the range predictor leans on the look-back).
//
// Time slicing: step() is called every 10 ms tick and does route.quota profile steps on one
// tick in route.every_ticks, so a long route never makes a tick overrun and the route's share
// of the ECU is fixed (the prediction changes over minutes). When a pass ends, its result is
// published and the next pass starts from the bus's position then. A new route or block drops
// the prediction: nothing is published for it until its own first pass has ended.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/common/status.hpp"
#include "firmware/estimator/config.hpp"
#include "firmware/estimator/energy_window.hpp"
#include "firmware/estimator/integral.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/model/bus_model.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/float_bits.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

inline constexpr std::size_t kRouteCapacity = 128;
// The most routes a block may have (the app's table; busrange-ecu --routes).
inline constexpr std::size_t kBlockCapacity = 32;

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

// A route's profile in the scalar, from its first point (distance_m of the first is 0): what the
// estimator keeps of the active route and what an app's route table holds for every route.
// In T's units: the distance in the trip's (km for Fixed), speed m/s, grade a fraction.
template <typename T>
struct RouteSample {
  T distance_m;
  T speed_m_s;
  T grade;
};

// A profile held elsewhere (an app's route table); the estimator reads it while predicting.
template <typename T>
struct RouteView {
  const RouteSample<T>* points = nullptr;
  std::size_t size = 0;
  constexpr T length_m() const { return size >= 2 ? points[size - 1].distance_m : T(0); }
};

// A sample of a route image (binary32, route_image.hpp: what the ECU stores) in T: a float as
// it is; Fixed from its bits, rounded once, with no float arithmetic, so the M3's loader and a
// host's give the same raw values (a distance beyond Fixed's 8,388 km saturates, counted).
template <typename T>
RouteSample<T> route_sample_in(const RouteSample<float>& s) {
  if constexpr (std::is_floating_point_v<T>) {
    return {static_cast<T>(s.distance_m), static_cast<T>(s.speed_m_s), static_cast<T>(s.grade)};
  } else {
    constexpr double kPerMetre = static_cast<double>(T::kOne) / EstimatorUnits<T>::kDistance_m;
    static_assert(kPerMetre == static_cast<double>(static_cast<std::uint64_t>(kPerMetre)), "whole raw steps a metre");
    const auto in = [](float v, std::uint64_t per_unit) {
      return T::from_raw(numerics::fixed_detail::saturate(numerics::fixed_of_float(v, per_unit)));
    };
    constexpr auto kOne = static_cast<std::uint64_t>(T::kOne);
    return {in(s.distance_m, static_cast<std::uint64_t>(kPerMetre)), in(s.speed_m_s, kOne), in(s.grade, kOne)};
  }
}

// `p` in the scalar, from its first point, into out[0 .. p.size). Returns kOk; kInvalidArgument
// (fewer than two points). Converts doubles: at load time only, never in a tick.
template <typename T>
Status to_samples(const RouteProfile& p, RouteSample<T>* out) {
  if (p.size < 2) return Status::kInvalidArgument;
  for (std::size_t i = 0; i < p.size; ++i) {
    out[i] = {in_units<T>(p.points[i].distance_m - p.points[0].distance_m, EstimatorUnits<T>::kDistance_m),
              numerics::from_double<T>(p.points[i].speed_m_s), numerics::from_double<T>(p.points[i].grade)};
  }
  return Status::kOk;
}

// In the trip's units (units.hpp).
template <typename T>
struct RoutePrediction {
  bool valid = false;        // a pass has completed for the current route and block
  T end_soc = T(0);          // the model's own SoC at the block's end (uncorrected)
  T start_soc = T(0);        // the SoC the pass started from
  T energy_J = T(0);         // the model's battery energy to the block's end (net of regen)
  T traction_J = T(0);       // of which traction: energy_J less the aux power's
  T time_s = T(0);           // the pass's driving time (profile speeds, at least kMinSpeed_m_s)
  T distance_m = T(0);       // the distance the pass covered (to the block's end)
  T consumption_J_m = T(0);  // energy_J / distance_m (0 if no distance)
  T ratio = T(1);            // measured / modelled traction over the road behind (1: not measured yet)
  bool ratio_measured = false;
  // The road behind disagrees with the profile: the ratio moved by more than route.lookback_ratio
  // from the first one measured on this route (a route change nobody announced). The look-ahead
  // is then taken as wrong: the road ahead at the measured rate behind (back_rate_J_m).
  bool lookahead_wrong = false;
  T back_rate_J_m = T(0);        // measured traction per metre over the road behind (0: none)
  std::uint32_t generation = 0;  // +1 each published pass
};

template <typename T, typename Regen>
class RoutePredictor {
  using U = EstimatorUnits<T>;

 public:
  static constexpr T kMinSpeed_m_s = T(0.5f);
  static constexpr std::uint32_t kMaxLoops = 1000;  // laps of a loop route in one pass

  explicit constexpr RoutePredictor(const RouteConfig& c)
      : step_m_(numerics::from_double<T>(c.step_m)),
        step_(in_units<T>(c.step_m, U::kDistance_m)),
        back_um_(static_cast<std::int64_t>(c.back_m * 1e6)),
        ratio_min_(numerics::from_double<T>(c.ratio_min)),
        ratio_max_(numerics::from_double<T>(c.ratio_max)),
        lookback_ratio_(numerics::from_double<T>(c.lookback_ratio)),
        quota_(c.quota),
        every_ticks_(c.every_ticks) {}

  // Replaces the profile (the old prediction is dropped, no later routes); positions become
  // relative to its first point. Returns: kOk; kInvalidArgument (fewer than two points).
  Status set_profile(const RouteProfile& p) {
    if (to_samples(p, points_.data()) != Status::kOk) return Status::kInvalidArgument;
    size_ = p.size;
    set_later(nullptr, 0);
    return Status::kOk;
  }
  // The active route from a table (copied) and the block's later routes (`later`, n views the
  // caller keeps alive and unchanged). Returns kOk; kInvalidArgument (fewer than two or more
  // than kRouteCapacity points, or later routes with either, or more than kBlockCapacity).
  Status set_block(const RouteView<T>& active, const RouteView<T>* later, std::size_t n) {
    if (active.size < 2 || active.size > kRouteCapacity || n > kBlockCapacity || (n > 0 && later == nullptr)) {
      return Status::kInvalidArgument;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (later[i].size < 2 || later[i].points == nullptr) return Status::kInvalidArgument;
    }
    for (std::size_t i = 0; i < active.size; ++i) points_[i] = active.points[i];
    size_ = active.size;
    set_later(later, n);
    return Status::kOk;
  }
  // The active route built sample by sample, for a loader with no RouteProfile of its own (the
  // ECU's start-up reads its route file into the estimator: no 3 KB of doubles on its stack):
  // begin_profile(), then each sample from the route's first point, in T, distances increasing
  // (the loader's check, as RouteProfile::add's). Returns kOk; kFull (kRouteCapacity samples);
  // kInvalidArgument (a distance not above the one before: in fixed point, one beyond its
  // 8,388 km, which saturated in the conversion and would repeat the last).
  void begin_profile() { clear(); }
  Status add_sample(const RouteSample<T>& s) {
    if (size_ == kRouteCapacity) return Status::kFull;
    if (size_ > 0 && !(points_[size_ - 1].distance_m < s.distance_m)) return Status::kInvalidArgument;
    if constexpr (!std::is_floating_point_v<T>) {
      if (s.distance_m == T::from_raw(2147483647)) return Status::kInvalidArgument;
    }
    points_[size_++] = s;
    if (size_ >= 2) set_later(nullptr, 0);  // a new profile: nothing predicted for it yet
    return Status::kOk;
  }
  // No route: nothing is predicted (has_profile() false).
  void clear() {
    size_ = 0;
    set_later(nullptr, 0);
  }
  bool has_profile() const { return size_ >= 2; }
  std::size_t later_routes() const { return later_count_; }

  // One time slice. distance_to_go_m: from the route message (to the block's end); soc,
  // capacity_As: now; window: the measured energy behind the bus (read when a pass starts).
  void step(const model::BusModel<T, Regen>& bus, T distance_to_go_m, T soc, T capacity_As, T aux_power_W,
            const EnergyWindow& window) {
    if (!has_profile()) return;
    if (++tick_ < every_ticks_) return;
    tick_ = 0;
    if (!running_) start(distance_to_go_m, soc, capacity_As, window);
    for (std::uint32_t k = 0; k < quota_ && leg_ < legs(); ++k) {
      const T len = leg_length(leg_);
      T ds = numerics::min(len - position_m_, step_);
      if (back_left_m_ > T(0)) ds = numerics::min(ds, back_left_m_);  // the road behind ends at the bus
      // The step in metres and seconds for the model and the sums (the same as ds for a float).
      const T ds_m = ds == step_ ? step_m_ : ds * kMetresPerUnit;
      const RouteView<T> v = view(leg_);
      const Sample a = at(v, position_m_);
      const Sample b = at(v, position_m_ + ds);
      const T speed = numerics::max(T(0.5f) * (a.speed_m_s + b.speed_m_s), kMinSpeed_m_s);
      const T dt = ds_m / speed;
      model::ModelInputs<T> in;
      in.speed_m_s = speed;
      in.accel_m_s2 = (b.speed_m_s * b.speed_m_s - a.speed_m_s * a.speed_m_s) / (T(2) * ds_m);
      in.grade = T(0.5f) * (a.grade + b.grade);
      in.aux_power_W = aux_power_W;
      const model::ModelOutputs<T> o = bus.step(in, counter_.soc());
      const T traction_W = o.battery_power_W - aux_power_W;
      if (back_left_m_ > T(0)) {
        // Behind the bus: only the model's traction, to compare with what was measured there.
        static_cast<void>(back_.add(traction_W, dt));
        back_left_m_ = ds < back_left_m_ ? back_left_m_ - ds : T(0);
      } else {
        static_cast<void>(counter_.add(o.battery_current_A, dt));  // clamped at 0: the prediction says so
        static_cast<void>(energy_.add(o.battery_power_W, dt));
        static_cast<void>(traction_.add(traction_W, dt));
        if constexpr (std::is_floating_point_v<T>) {
          time_s_ += dt;
        } else {
          time_.add_counts(time_us_.counts(dt));  // 1,024 s units would keep 3.9 ms of a 2 s step
        }
        covered_m_ += ds;
      }
      position_m_ += ds;
      if (!(position_m_ < len)) {
        ++leg_;
        position_m_ = T(0);
        segment_ = 0;
      }
    }
    if (!(leg_ < legs())) finish();
  }

  const RoutePrediction<T>& prediction() const { return prediction_; }

  // The active route's grade where the bus is now (distance_to_go_m from the route message),
  // for the model's step: linear between the points, held beyond the ends; 0 without a
  // profile. Where the message places the bus in a later route or a lap before, the grade of
  // the active profile at that distance before its end is taken (a loop route: the same road).
  T grade_at_to_go(T distance_to_go_m) const {
    if (!has_profile()) return T(0);
    const T s = points_[size_ - 1].distance_m - (distance_to_go_m - later_length_m_);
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
  using Sample = RouteSample<T>;

  void set_later(const RouteView<T>* later, std::size_t n) {
    later_ = later;
    later_count_ = n;
    later_length_m_ = T(0);
    for (std::size_t i = 0; i < n; ++i) later_length_m_ += later[i].length_m();
    const std::uint32_t generation = prediction_.generation;
    prediction_ = RoutePrediction<T>{};  // a new road: its ratio is measured again
    prediction_.generation = generation;
    reference_ratio_ = T(0);
    running_ = false;
    tick_ = 0;
  }

  // The virtual sequence of a pass: the active route loops_ times, then the later routes.
  std::size_t legs() const { return loops_ + later_count_; }
  RouteView<T> view(std::size_t leg) const {
    return leg < loops_ ? RouteView<T>{points_.data(), size_} : later_[leg - loops_];
  }
  T leg_length(std::size_t leg) const { return view(leg).length_m(); }

  void start(T distance_to_go_m, T soc, T capacity_As, const EnergyWindow& window) {
    const T len = points_[size_ - 1].distance_m;
    const T to_go = numerics::max(distance_to_go_m, T(0));
    const T active_m = to_go - later_length_m_;  // of the active route (laps of it)
    leg_ = 0;
    position_m_ = T(0);
    if (active_m > T(0)) {
      const T laps = active_m / len;
      std::uint32_t n = laps < T(static_cast<float>(kMaxLoops)) ? static_cast<std::uint32_t>(numerics::to_int32(laps)) : kMaxLoops;
      if (n < kMaxLoops && numerics::from_int<T>(static_cast<std::int32_t>(n)) < laps) ++n;
      if (n == 0) n = 1;
      loops_ = n;
      position_m_ = numerics::clamp(numerics::from_int<T>(static_cast<std::int32_t>(n)) * len - active_m, T(0), len);
    } else {
      // Past the active route: the pass starts inside the later routes.
      loops_ = 0;
      T skip = numerics::clamp(later_length_m_ - to_go, T(0), later_length_m_);
      while (leg_ < legs() && !(skip < leg_length(leg_))) {
        skip -= leg_length(leg_);
        ++leg_;
      }
      position_m_ = skip;
    }
    // The road behind the bus on the active route, as long as the newest window segments.
    back_left_m_ = T(0);
    back_measured_J_ = T(0);
    if (leg_ == 0 && loops_ > 0 && back_um_ > 0) {
      const Segment tail = window.tail(back_um_);
      const T tail_m = um_.value(tail.distance_um);
      if (tail.distance_um >= back_um_ && tail_m <= position_m_) {
        back_left_m_ = tail_m;
        back_measured_J_ = mJ_.value(tail.energy_mJ - tail.aux_mJ);
        position_m_ -= tail_m;
      }
    }
    back_covered_m_ = back_left_m_;
    segment_ = 0;
    counter_ = numerics::CoulombCounter<T>::from_scalar(capacity_As, soc);
    start_soc_ = soc;
    energy_.reset();
    traction_.reset();
    back_.reset();
    time_s_ = T(0);
    time_.reset();
    covered_m_ = T(0);
    running_ = true;
  }

  void finish() {
    RoutePrediction<T>& p = prediction_;
    p.valid = true;
    p.end_soc = counter_.soc();
    p.start_soc = start_soc_;
    p.energy_J = energy_.value();
    p.traction_J = traction_.value();
    p.time_s = std::is_floating_point_v<T> ? time_s_ : time_.value();
    p.distance_m = covered_m_;
    p.consumption_J_m = covered_m_ > T(0) ? energy_.value() / covered_m_ : T(0);
    // The road behind: measured over modelled traction (a stretch the model sees as regen or
    // nothing says nothing).
    const T modelled = back_.value();
    if (back_covered_m_ > T(0) && modelled > literal<T>(100.0f, U::kConsumption_J_m) * back_covered_m_) {
      p.ratio = numerics::clamp(back_measured_J_ / modelled, ratio_min_, ratio_max_);
      p.ratio_measured = true;
      p.back_rate_J_m = back_measured_J_ / back_covered_m_;
      if (!(reference_ratio_ > T(0))) reference_ratio_ = p.ratio;
      p.lookahead_wrong = numerics::abs(p.ratio / reference_ratio_ - T(1)) > lookback_ratio_;
    }
    ++p.generation;
    running_ = false;
  }

  // Linear in distance; the search resumes at the last segment (the pass moves forward).
  Sample at(const RouteView<T>& v, T s) {
    const Sample* pts = v.points;
    const std::size_t last = v.size - 1;
    if (!(s > pts[0].distance_m)) return pts[0];
    if (!(s < pts[last].distance_m)) return pts[last];
    if (segment_ >= last || pts[segment_].distance_m > s) segment_ = 0;
    while (pts[segment_ + 1].distance_m < s) ++segment_;
    const Sample& p0 = pts[segment_];
    const Sample& p1 = pts[segment_ + 1];
    const T t = (s - p0.distance_m) / (p1.distance_m - p0.distance_m);
    return {s, p0.speed_m_s + t * (p1.speed_m_s - p0.speed_m_s), p0.grade + t * (p1.grade - p0.grade)};
  }

  T step_m_;  // m
  T step_;    // the same in the trip's distance unit
  std::int64_t back_um_;
  T ratio_min_;
  T ratio_max_;
  T lookback_ratio_;
  std::uint32_t quota_;
  std::uint32_t every_ticks_;
  std::uint32_t tick_ = 0;  // calls since the last slice
  std::array<Sample, kRouteCapacity> points_{};
  std::size_t size_ = 0;
  const RouteView<T>* later_ = nullptr;  // the block's later routes (the app's table)
  std::size_t later_count_ = 0;
  T later_length_m_ = T(0);
  RoutePrediction<T> prediction_{};
  numerics::CoulombCounter<T> counter_{1.0, 0.0};
  // J (a 20 m step at 0.5 m/s and 200 kW is 8 MJ), from the tick's power x s, read in the trip's.
  Integral<T> energy_{1.0, U::kTickEnergy_J, U::kEnergy_J};
  Integral<T> traction_{1.0, U::kTickEnergy_J, U::kEnergy_J};
  Integral<T> back_{1.0, U::kTickEnergy_J, U::kEnergy_J};  // the model's traction over the road behind
  Integral<T> time_{1e-6, 1.0, U::kTime_s};  // us, Fixed's pass time (a float sums time_s_)
  static constexpr numerics::CountScale<T> time_us_{1e-6};
  static constexpr numerics::CountScale<T> um_ = numerics::CountScale<T>::of_literal(1e-6f, U::kDistance_m);
  static constexpr numerics::CountScale<T> mJ_ = numerics::CountScale<T>::of_literal(1e-3f, U::kEnergy_J);
  static constexpr T kMetresPerUnit = T(U::kDistance_m);
  T reference_ratio_ = T(0);  // the first ratio measured on this route (0: none yet)
  T back_measured_J_ = T(0);
  T back_left_m_ = T(0);
  T back_covered_m_ = T(0);
  T start_soc_ = T(0);
  T time_s_ = T(0);
  T covered_m_ = T(0);
  T position_m_ = T(0);  // in the leg
  std::size_t leg_ = 0;
  std::uint32_t loops_ = 1;
  std::size_t segment_ = 0;
  bool running_ = false;
};

}  // namespace busrange::estimator
