// Integral: a quantity summed over 10 ms steps in an integer accumulator (energy,
// distance, charge), for the same reason as numerics::CoulombCounter: a float sum over a
// day of steps would lose most of each step to rounding. Each step is rounded once to
// the count (saturated inside int32, NaN counts nothing) and summed exactly in an int64.
// The step comes in the tick's unit (rate x dt) and the sum is read in the trip's
// (EstimatorUnits: the same for a float; kJ in, MJ out for Fixed).
#pragma once

#include <cstdint>
#include <type_traits>

#include "firmware/numerics/count_scale.hpp"

namespace busrange::estimator {

namespace integral_detail {
// The scale a sum is read with: its own for Fixed (the trip's unit is not the step's); none for
// a float, which reads it in the step's (SI both), an empty base that takes no room.
template <typename T, bool = std::is_floating_point_v<T>>
struct ValueScale {
  explicit constexpr ValueScale(double unit) : value_(unit) {}
  numerics::CountScale<T> value_;
};
template <typename T>
struct ValueScale<T, true> {
  explicit constexpr ValueScale(double /*unit*/) {}
};
}  // namespace integral_detail

template <typename T>
class Integral : private integral_detail::ValueScale<T> {
 public:
  // count_si: one count's SI value (1e-3 for energy in mJ); step_si, value_si: the SI value
  // of one unit of the step (rate x dt) and of the sum as read. All > 0.
  constexpr Integral(double count_si, double step_si, double value_si)
      : integral_detail::ValueScale<T>(count_si / value_si), step_(count_si / step_si) {}
  explicit constexpr Integral(double count_si) : Integral(count_si, 1.0, 1.0) {}

  // Adds rate x dt; returns the counts added (for a caller's own sub-sums). dt_us: the same
  // tick in whole microseconds, which Fixed counts with (CountScale::counts_per_us; < 0: it
  // multiplies by dt_s too); a float multiplies by dt_s.
  constexpr std::int32_t add(T rate, T dt_s, std::int32_t dt_us) {
    if constexpr (std::is_floating_point_v<T>) {
      static_cast<void>(dt_us);
      return add(rate, dt_s);
    } else {
      const std::int32_t step = dt_us >= 0 ? step_.counts_per_us(rate, dt_us) : step_.counts(rate * dt_s);
      counts_ += step;
      return step;
    }
  }
  // rate x dt for a step that is not a tick (no exact microseconds).
  constexpr std::int32_t add(T rate, T dt_s) {
    const std::int32_t step = step_.counts(rate * dt_s);
    counts_ += step;
    return step;
  }
  constexpr void add_counts(std::int64_t counts) { counts_ += counts; }
  constexpr void reset() { counts_ = 0; }

  constexpr std::int64_t counts() const { return counts_; }
  constexpr T value() const { return value_of(counts_); }
  // A count of this sum's kind (a saved one, a window's) in the sum's unit.
  constexpr T value_of(std::int64_t counts) const { return value_scale().value(counts); }
  constexpr T value_cast_of(std::int64_t counts) const { return value_scale().value_cast(counts); }  // CountScale::value_cast

 private:
  constexpr const numerics::CountScale<T>& value_scale() const {
    if constexpr (std::is_floating_point_v<T>) {
      return step_;
    } else {
      return this->value_;
    }
  }

  numerics::CountScale<T> step_;
  std::int64_t counts_ = 0;
};

// A period's schedule: time since the last reset against a period, from each tick's dt for a
// float and from its exact microseconds for Fixed (10 ms as a Fixed is 0.017 % short: a
// once-a-second schedule would fall a tick behind the float build's every 60 s).
template <typename T>
class Schedule {
 public:
  explicit constexpr Schedule(double period_s)
      : period_(make_period(period_s)) {}

  constexpr void add(T dt_s, std::int32_t dt_us) {
    if constexpr (std::is_floating_point_v<T>) {
      static_cast<void>(dt_us);
      age_ += dt_s;
    } else {
      static_cast<void>(dt_s);
      age_ += dt_us > 0 ? dt_us : 0;
    }
  }
  constexpr bool due() const { return !(age_ < period_); }
  constexpr void reset() { age_ = Time{0}; }

 private:
  // Seconds as the scalar for a float; whole microseconds for Fixed.
  using Time = std::conditional_t<std::is_floating_point_v<T>, T, std::int64_t>;
  static constexpr Time make_period(double period_s) {
    if constexpr (std::is_floating_point_v<T>) {
      return numerics::from_double<T>(period_s);
    } else {
      return static_cast<std::int64_t>(period_s * 1e6 + 0.5);
    }
  }
  Time period_;
  Time age_ = Time{0};
};

}  // namespace busrange::estimator
