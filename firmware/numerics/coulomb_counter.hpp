// CoulombCounter: charge counted in an integer accumulator (eq. 18).
//
// SoC must not drift from rounding over a day of 10 ms steps: in float, one step of
// 300 A x 10 ms changes an SoC of 0.8 by 1e-6, only ~16 float ulps, so each step would
// lose up to 3 %. Here each step's charge is rounded once to 1 uA*s (int32: up to
// +-2147 A*s per step) and summed exactly in an int64 (capacity 841 Ah = 3.0e12 uA*s,
// far from the 9.2e18 limit). SoC is then one division: no accumulation of error.
#pragma once

#include <cstdint>

#include "firmware/numerics/scalar.hpp"

namespace busrange::numerics {

template <typename T>
class CoulombCounter {
 public:
  static constexpr double kUnit_As = 1e-6;  // one count = 1 uA*s

  // capacity_As > 0; soc is the starting state of charge (0..1, clamped).
  constexpr CoulombCounter(double capacity_As, double soc)
      : capacity_counts_(static_cast<std::int64_t>(capacity_As / kUnit_As + 0.5)),
        inv_capacity_(from_double<T>(kUnit_As / capacity_As)),
        counts_(static_cast<std::int64_t>(clamp(soc, 0.0, 1.0) * capacity_As / kUnit_As + 0.5)) {}

  // Discharge current is positive (it lowers SoC), charge negative.
  // Returns true if the SoC had to be clamped to [0, 1].
  constexpr bool add(T current_A, T dt_s) {
    const T counts = current_A * dt_s * kCountsPerAs;
    // Saturate to int32 before converting: a NaN or huge current must not be UB.
    T limited = clamp(counts, T(-kStepLimit), T(kStepLimit));
    if (!(counts == counts)) limited = T(0);  // NaN: count nothing
    const std::int32_t step = round_to_int32(limited);
    counts_ -= step;
    if (counts_ < 0) {
      counts_ = 0;
      return true;
    }
    if (counts_ > capacity_counts_) {
      counts_ = capacity_counts_;
      return true;
    }
    return false;
  }

  // The same from T values (the estimator's capacity learner: no double on the ECU path).
  // The capacity is rounded to T's precision first (float: 0.25 A*s of 3e6).
  static constexpr CoulombCounter from_scalar(T capacity_As, T soc) {
    CoulombCounter c(1.0, 0.0);
    c.capacity_counts_ = static_cast<std::int64_t>(capacity_As * kCountsPerAs + T(0.5));
    c.inv_capacity_ = T(kUnit_As) / capacity_As;
    c.set_soc_scalar(soc);
    return c;
  }

  constexpr T soc() const { return static_cast<T>(counts_) * inv_capacity_; }
  constexpr std::int64_t counts() const { return counts_; }
  constexpr std::int64_t capacity_counts() const { return capacity_counts_; }
  // Sets the SoC (rest correction, power-up restore). Clamped to [0, 1].
  constexpr void set_soc(double soc) {
    counts_ = static_cast<std::int64_t>(clamp(soc, 0.0, 1.0) * static_cast<double>(capacity_counts_) + 0.5);
  }
  // The same in T (the rest blend runs it every tick of a rest).
  constexpr void set_soc_scalar(T soc) {
    counts_ = static_cast<std::int64_t>(clamp(soc, T(0), T(1)) * static_cast<T>(capacity_counts_) + T(0.5));
  }

 private:
  static constexpr T kCountsPerAs = T(1e6);
  static constexpr float kStepLimit = 2.0e9f;  // inside int32 after rounding

  static constexpr std::int32_t round_to_int32(T v) {
    return static_cast<std::int32_t>(v < T(0) ? v - T(0.5) : v + T(0.5));
  }

  std::int64_t capacity_counts_;
  T inv_capacity_;
  std::int64_t counts_;
};

}  // namespace busrange::numerics
