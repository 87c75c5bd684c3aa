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

namespace coulomb_detail {
// counts -= step, clamped to [0, capacity]; true if it had to be clamped (every counter's rule).
constexpr bool apply_step(std::int64_t& counts, std::int64_t capacity, std::int64_t step) {
  counts -= step;
  if (counts < 0) {
    counts = 0;
    return true;
  }
  if (counts > capacity) {
    counts = capacity;
    return true;
  }
  return false;
}
}  // namespace coulomb_detail

template <typename T>
class CoulombCounter {
 public:
  static constexpr double kUnit_As = 1e-6;  // one count = 1 uA*s
  static constexpr double kCurrentLsb_A = 0.05;  // of a measured current (the DBC's; the app checks it)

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
    return apply(round_to_int32(limited));
  }

  // The same for a measured current: counted exactly (measured_counts()).
  constexpr bool add_measured(T current_A, T dt_s) { return apply(measured_counts(current_A, dt_s)); }
  // The same with the tick's microseconds, which Fixed counts with (fixed_coulomb_counter.hpp);
  // a float takes dt_s.
  constexpr bool add(T current_A, T dt_s, std::int32_t /*dt_us*/) { return add(current_A, dt_s); }
  constexpr bool add_measured(T current_A, T dt_s, std::int32_t /*dt_us*/) { return add_measured(current_A, dt_s); }
  static constexpr std::int32_t measured_counts(T current_A, T dt_s, std::int32_t /*dt_us*/) {
    return measured_counts(current_A, dt_s);
  }

  // The counts (1 uAs) of one tick of a measured current, exact: a measured current is a
  // whole number of kCurrentLsb_A steps (the DBC's current signals, BMS_BattCurrent and both
  // inverters' currents: 0.05 A a bit) and a tick a whole number of microseconds, so the
  // charge is steps x dt_us / 20 uAs, rounded once (half away from zero). In float the plain
  // current x dt x 1e6 was 1 uAs high in a quarter of the 10 ms ticks (the decoded float
  // raw x 0.05f - 1600 is up to 1.7e-4 A off; soak_report, docs/figures.md): 0.9 As a day,
  // always up. A current between steps (the bus model's, as a fallback) is rounded to the
  // nearest step. Integer arithmetic after the two roundings (no 64-bit division: the ECU
  // would call a helper); NaN counts nothing; saturated inside int32 like add().
  static constexpr std::int32_t measured_counts(T current_A, T dt_s) {
    if (!(current_A == current_A) || !(dt_s == dt_s)) return 0;
    const std::int32_t steps = round_to_int32(clamp(current_A * T(kStepsPerA), T(-kMaxSteps), T(kMaxSteps)));
    const std::int32_t dt_us = round_to_int32(clamp(dt_s * T(1e6f), T(-kStepLimit), T(kStepLimit)));
    // steps x dt_us / 20 = steps x (dt_us / 20) + steps x (dt_us % 20) / 20
    const std::int64_t whole = static_cast<std::int64_t>(steps) * (dt_us / kUsPerCount);
    const std::int32_t part = steps * (dt_us % kUsPerCount);  // |part| < 20 x 2^17
    const std::int32_t rounded = part >= 0 ? (part + kUsPerCount / 2) / kUsPerCount
                                           : -((-part + kUsPerCount / 2) / kUsPerCount);
    const std::int64_t c = whole + rounded;
    constexpr std::int64_t kLimit = static_cast<std::int64_t>(kStepLimit);
    return static_cast<std::int32_t>(c < -kLimit ? -kLimit : (c > kLimit ? kLimit : c));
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

  constexpr T soc() const { return from_count<T>(counts_) * inv_capacity_; }
  constexpr std::int64_t counts() const { return counts_; }
  constexpr std::int64_t capacity_counts() const { return capacity_counts_; }
  // Sets the SoC (rest correction, power-up restore). Clamped to [0, 1].
  constexpr void set_soc(double soc) {
    counts_ = static_cast<std::int64_t>(clamp(soc, 0.0, 1.0) * static_cast<double>(capacity_counts_) + 0.5);
  }
  // The same in T (the rest blend runs it every tick of a rest).
  // A first-order step towards `target`: soc + alpha (target - soc).
  constexpr void blend_towards(T target, T alpha) {
    const T s = soc();
    set_soc_scalar(s + alpha * (target - s));
  }
  constexpr void set_soc_scalar(T soc) {
    counts_ = static_cast<std::int64_t>(clamp(soc, T(0), T(1)) * static_cast<T>(capacity_counts_) + T(0.5));
  }

 private:
  static constexpr T kCountsPerAs = T(1e6);
  static constexpr float kStepsPerA = 20.0f;          // 1 / kCurrentLsb_A
  static constexpr float kMaxSteps = 131072.0f;        // 6,554 A: beyond every current signal's range
  static constexpr std::int32_t kUsPerCount = 20;      // 1 uAs = one step (0.05 A) for 20 us
  static constexpr float kStepLimit = 2.0e9f;  // inside int32 after rounding

  static constexpr std::int32_t round_to_int32(T v) {
    return static_cast<std::int32_t>(v < T(0) ? v - T(0.5) : v + T(0.5));
  }

  constexpr bool apply(std::int32_t step) { return coulomb_detail::apply_step(counts_, capacity_counts_, step); }

  std::int64_t capacity_counts_;
  T inv_capacity_;
  std::int64_t counts_;
};

}  // namespace busrange::numerics
