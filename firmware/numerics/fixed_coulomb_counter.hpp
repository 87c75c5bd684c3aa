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
