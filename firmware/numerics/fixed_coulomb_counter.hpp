// FixedCoulombCounter<F>: eq. 18 for the fixed-point model, in integers only.
//
// The same count as CoulombCounter (1 uA s a count, int64, clamped to [0, capacity]), with
// two differences the fixed scalar needs:
//  - the tick comes in whole microseconds, not as a Fixed: 10 ms in Q16.16 is 655 raw,
//    0.05 % short, and that error would be in every tick's charge;
//  - the current is a Fixed in the model's current unit (FixedUnits: 100 A), so one tick's
//    charge is round(raw x unit_A x dt_us / 2^F) uA s: a product and a shift.
// SoC is counts x 2^F / capacity, by a reciprocal computed once in integers (no 64-bit
// divide at run time or at construction).
#pragma once

#include <cstdint>

#include "firmware/numerics/fixed.hpp"

namespace busrange::numerics {

template <int F>
class FixedCoulombCounter {
 public:
  static constexpr std::int32_t kMaxTick_us = 1000000;  // a longer tick counts as 1 s
  static constexpr std::int64_t kStepLimit = 2000000000;  // uA s a tick, as CoulombCounter

  // capacity_counts in uA s, >= 2^30 (0.3 Ah); current_unit_A: amperes in one unit of the
  // current (a whole number: 100 for the model's hA); soc_counts: the starting charge.
  constexpr FixedCoulombCounter(std::int64_t capacity_counts, std::int32_t current_unit_A, std::int64_t soc_counts)
      : capacity_counts_(capacity_counts), current_unit_A_(current_unit_A), counts_(clamp_counts(soc_counts)) {
    // 2^(F + shift) / capacity with shift = 62 - F - 1, so that counts x multiplier < 2^62.
    // The capacity normalised to 32 bits first (a relative error below 2^-31).
    int k = 0;
    while ((capacity_counts_ >> k) >= (std::int64_t{1} << 32)) ++k;
    const auto c = static_cast<std::uint32_t>(capacity_counts_ >> k);
    soc_shift_ = 61 - F;
    soc_multiplier_ = fixed_detail::udiv64_32_round(std::uint64_t{1} << (61 - k), c);  // < 2^31 for c >= 2^30
  }

  // Discharge current (> 0) lowers the SoC. Returns true if the SoC had to be clamped.
  constexpr bool add(Fixed<F> current, std::int32_t dt_us) {
    const std::int32_t dt = dt_us < 0 ? 0 : (dt_us > kMaxTick_us ? kMaxTick_us : dt_us);
    // |raw| < 2^31, unit x dt <= 100 x 10^6 < 2^27: the product stays below 2^58.
    std::int64_t step = fixed_detail::round_shift(std::int64_t{current.raw()} * (std::int64_t{current_unit_A_} * dt), F);
    step = step > kStepLimit ? kStepLimit : (step < -kStepLimit ? -kStepLimit : step);
    counts_ -= step;
    if (counts_ < 0 || counts_ > capacity_counts_) {
      counts_ = clamp_counts(counts_);
      return true;
    }
    return false;
  }

  // counts / capacity in Q(F), rounded to nearest.
  constexpr Fixed<F> soc() const {
    const std::int64_t p = counts_ * static_cast<std::int64_t>(soc_multiplier_);  // <= 2^62
    return Fixed<F>::from_raw(fixed_detail::saturate(fixed_detail::round_shift(p, soc_shift_)));
  }
  constexpr std::int64_t counts() const { return counts_; }
  constexpr std::int64_t capacity_counts() const { return capacity_counts_; }

 private:
  constexpr std::int64_t clamp_counts(std::int64_t c) const {
    return c < 0 ? 0 : (c > capacity_counts_ ? capacity_counts_ : c);
  }

  std::int64_t capacity_counts_;
  std::int32_t current_unit_A_;
  std::int64_t counts_;
  std::uint64_t soc_multiplier_ = 0;
  int soc_shift_ = 1;
};

}  // namespace busrange::numerics

#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/count_scale.hpp"

namespace busrange::numerics {

// CoulombCounter for the estimator in fixed point: CoulombCounter's interface and count (1 uA s,
// int64, clamped to [0, capacity]; a measured current in its 0.05 A steps times whole
// microseconds, exactly), in the estimator's fixed units (estimator/units.hpp): the current in
// hA, a capacity in hA x 1,024 s. A tick's charge takes its exact microseconds (dt_us): 10 ms
// as a Fixed is 2,621 raw of Q14.18, 9,998 us, 0.017 % short (docs/numerics.md). SoC = counts /
// capacity by a reciprocal found in integers whenever the capacity is set (no 64-bit divide).
template <int F>
class CoulombCounter<Fixed<F>> {
  using T = Fixed<F>;

 public:
  static constexpr double kUnit_As = 1e-6;
  static constexpr double kCurrentLsb_A = 0.05;
  static constexpr double kCurrentUnit_A = 100.0;   // the model's hA
  static constexpr double kCapacityUnit_As = 1.024e5;  // hA x 1,024 s (estimator/units.hpp)

  constexpr CoulombCounter(double capacity_As, double soc)
      : capacity_counts_(static_cast<std::int64_t>(capacity_As / kUnit_As + 0.5)),
        counts_(static_cast<std::int64_t>((soc < 0.0 ? 0.0 : soc > 1.0 ? 1.0 : soc) * capacity_As / kUnit_As + 0.5)) {
    set_reciprocal();
  }

  // The model's own count (any current, its unit hA): round(I x dt) in uA s; a tick's with its
  // exact microseconds (dt_us; < 0: from dt_s). dt_s alone: a route look-ahead step (up to 40 s).
  constexpr bool add(T current, T dt_s) { return apply(charge(current, kUs.counts(dt_s))); }
  constexpr bool add(T current, T dt_s, std::int32_t dt_us) {
    return apply(charge(current, dt_us >= 0 ? dt_us : kUs.counts(dt_s)));
  }
  constexpr bool add_measured(T current, T dt_s, std::int32_t dt_us) { return apply(measured_counts(current, dt_s, dt_us)); }
  constexpr bool add_measured(T current, T dt_s) { return add_measured(current, dt_s, -1); }
  static constexpr std::int32_t measured_counts(T current, T dt_s) { return measured_counts(current, dt_s, -1); }

  // A measured current's charge: its 0.05 A steps x whole microseconds / 20 (CoulombCounter's
  // rule), the tick's exact microseconds.
  static constexpr std::int32_t measured_counts(T current, T dt_s, std::int32_t given_us) {
    // The float counter's bound: 131,072 steps (6,554 A), so that a step's part below fits 32 bits
    // and is divided in 32 bits (an int64 / 20 is __aeabi_ldivmod on the M3).
    constexpr std::int32_t kMaxSteps = 131072;
    const std::int32_t counted = kSteps.counts(current);
    const std::int32_t steps = counted > kMaxSteps ? kMaxSteps : (counted < -kMaxSteps ? -kMaxSteps : counted);
    const std::int32_t dt_us = given_us >= 0 ? given_us : kUs.counts(dt_s);
    constexpr std::int32_t kUsPerCount = 20;
    const std::int64_t whole = static_cast<std::int64_t>(steps) * (dt_us / kUsPerCount);
    const std::int32_t part = steps * (dt_us % kUsPerCount);  // |part| < 20 x 2^17
    const std::int32_t rounded = part >= 0 ? (part + kUsPerCount / 2) / kUsPerCount : -((-part + kUsPerCount / 2) / kUsPerCount);
    const std::int64_t c = whole + rounded;
    constexpr std::int64_t kLimit = 2000000000;
    return static_cast<std::int32_t>(c < -kLimit ? -kLimit : (c > kLimit ? kLimit : c));
  }

  // capacity in hA x 1,024 s.
  static constexpr CoulombCounter from_scalar(T capacity, T soc) {
    CoulombCounter c(1.0, 0.0);
    c.capacity_counts_ = kCapacityCounts.counts64(capacity);
    c.set_reciprocal();
    c.set_soc_scalar(soc);
    return c;
  }

  constexpr T soc() const {
    const std::int64_t p = counts_ * static_cast<std::int64_t>(soc_multiplier_);  // < 2^62
    return T::from_raw(fixed_detail::saturate(fixed_detail::round_shift(p, soc_shift_)));
  }
  constexpr std::int64_t counts() const { return counts_; }
  constexpr std::int64_t capacity_counts() const { return capacity_counts_; }
  // A first-order step towards `target` in the counts: alpha (3.3e-4 for 10 ms of a 30 s blend)
  // times a SoC difference would round to 0 below 0.57 pp as a Fixed product, and the blend stall there.
  constexpr void blend_towards(T target, T alpha) {
    counts_ += scale_count(counts_at(target) - counts_, alpha);
    counts_ = counts_ < 0 ? 0 : (counts_ > capacity_counts_ ? capacity_counts_ : counts_);
  }
  constexpr void set_soc_scalar(T soc) { counts_ = counts_at(soc); }

 private:
  // Counts of a capacity in hA x 1,024 s: raw x 1.024e11 / 2^F uA s, beyond int32 (a 1,100 Ah pack is 4e12).
  struct CapacityCounts {
    std::uint32_t m;
    int s;
    constexpr std::int64_t counts64(T capacity) const {
      if (capacity.raw() <= 0) return 1;
      return static_cast<std::int64_t>(
          count_scale_detail::mul_shift(static_cast<std::uint64_t>(capacity.raw()), m, s, std::uint64_t{1} << 52));
    }
  };
  static constexpr count_scale_detail::Factor kCap = count_scale_detail::factor_of(kCapacityUnit_As / kUnit_As / static_cast<double>(T::kOne));
  static constexpr CapacityCounts kCapacityCounts{kCap.m, kCap.s};
  static constexpr CountScale<T> kSteps{kCurrentLsb_A / kCurrentUnit_A};  // hA -> 0.05 A steps
  static constexpr CountScale<T> kUs{1e-6};                               // s -> us

  // 2^(F + shift) / capacity, so that counts x multiplier < 2^62 (FixedCoulombCounter's). A
  // capacity is held at 2^30 counts (0.3 Ah) or more, the quotient's precondition.
  constexpr void set_reciprocal() {
    constexpr std::int64_t kMin = std::int64_t{1} << 30;
    if (capacity_counts_ < kMin) capacity_counts_ = kMin;
    int k = 0;
    while ((capacity_counts_ >> k) >= (std::int64_t{1} << 32)) ++k;
    const auto c = static_cast<std::uint32_t>(capacity_counts_ >> k);
    soc_shift_ = 61 - F;
    soc_multiplier_ = fixed_detail::udiv64_32_round(std::uint64_t{1} << (61 - k), c);
  }
  constexpr bool apply(std::int64_t step) { return coulomb_detail::apply_step(counts_, capacity_counts_, step); }
  // The counts of a SoC (clamped to [0, 1]): capacity x soc, rounded.
  constexpr std::int64_t counts_at(T soc) const {
    const std::int32_t s = soc.raw() < 0 ? 0 : (soc.raw() > T::kOne ? static_cast<std::int32_t>(T::kOne) : soc.raw());
    return static_cast<std::int64_t>(count_scale_detail::mul_shift(static_cast<std::uint64_t>(capacity_counts_),
                                                                    static_cast<std::uint32_t>(s), F,
                                                                    static_cast<std::uint64_t>(capacity_counts_)));
  }
  // round(I x us) in uA s (I in hA: raw x 100 x us / 2^F), the 96-bit product in halves; us held
  // at 42.9 s (100 x us in 32 bits), the step at 2e9 counts as CoulombCounter's.
  static constexpr std::int64_t charge(T current, std::int32_t us) {
    constexpr std::int32_t kMaxUs = 42'949'672;
    const std::int32_t held = us < 0 ? 0 : (us > kMaxUs ? kMaxUs : us);
    const std::int32_t raw = current.raw();
    const std::uint64_t mag = raw < 0 ? 0u - static_cast<std::uint64_t>(std::int64_t{raw}) : static_cast<std::uint64_t>(raw);
    const auto q = static_cast<std::int64_t>(
        count_scale_detail::mul_shift(mag, static_cast<std::uint32_t>(held) * 100u, F, 2000000000u));
    return raw < 0 ? -q : q;
  }

  std::int64_t capacity_counts_;
  std::int64_t counts_;
  std::uint64_t soc_multiplier_ = 0;
  int soc_shift_ = 1;
};

}  // namespace busrange::numerics
