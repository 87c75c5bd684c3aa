// Integral: a quantity summed over 10 ms steps in an integer accumulator (energy,
// distance, charge), for the same reason as numerics::CoulombCounter: a float sum over a
// day of steps would lose most of each step to rounding. Each step is rounded once to
// the unit (saturated to int32, NaN counts nothing) and summed exactly in an int64.
#pragma once

#include <cstdint>

#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

template <typename T>
class Integral {
 public:
  // unit: the value of one count (e.g. 1e-3 for energy in mJ). unit > 0.
  explicit constexpr Integral(double unit)
      : unit_(numerics::from_double<T>(unit)), per_unit_(numerics::from_double<T>(1.0 / unit)) {}

  // Adds rate x dt; returns the counts added (for a caller's own sub-sums).
  constexpr std::int32_t add(T rate, T dt_s) {
    const std::int32_t step = to_counts(rate * dt_s * per_unit_);
    counts_ += step;
    return step;
  }
  constexpr void add_counts(std::int64_t counts) { counts_ += counts; }
  constexpr void reset() { counts_ = 0; }

  constexpr std::int64_t counts() const { return counts_; }
  constexpr T value() const { return numerics::from_count<T>(counts_) * unit_; }
  constexpr T unit() const { return unit_; }

  // Rounds to nearest (halves away from zero), saturated inside int32; NaN is 0.
  static constexpr std::int32_t to_counts(T v) {
    constexpr T kLimit = T(2.0e9f);
    if (!(v == v)) return 0;
    const T limited = numerics::clamp(v, -kLimit, kLimit);
    return static_cast<std::int32_t>(limited < T(0) ? limited - T(0.5) : limited + T(0.5));
  }

 private:
  T unit_;
  T per_unit_;
  std::int64_t counts_ = 0;
};

}  // namespace busrange::estimator
