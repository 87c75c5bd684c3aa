// CountScale: an integer count (charge in uAs, energy in mJ, distance in um: the core's
// int64 sums) as a value of the scalar in the scalar's own unit of that kind, and a value
// back into counts. Each way is one multiplication by a factor fixed at construction:
//  - a float: the unit and its inverse (the sums' conversion the core always had);
//  - Fixed<F>: an integer multiplier in [2^30, 2^31) and a shift, so that a count far beyond
//    the format (1.5e12 mJ of a day) becomes the value it stands for (1,465 units of 1.024 MJ) without a
//    64-bit divide and without passing through the format's +-2^(31-F).
#pragma once

#include <cstdint>
#include <type_traits>

#include "firmware/numerics/fixed.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::numerics {

namespace count_scale_detail {

// x = m * 2^-s with m in [2^30, 2^31), for x > 0, in constexpr double (construction only).
struct Factor {
  std::uint32_t m = 0;
  int s = 0;
};
constexpr Factor factor_of(double x) {
  Factor f;
  if (!(x > 0.0)) return f;
  int s = 0;
  while (x < 1073741824.0) {  // 2^30
    x *= 2.0;
    ++s;
  }
  while (x >= 2147483648.0) {  // 2^31
    x *= 0.5;
    --s;
  }
  auto m = static_cast<std::uint64_t>(x + 0.5);
  if (m >= (std::uint64_t{1} << 31)) {
    m >>= 1;
    --s;
  }
  f.m = static_cast<std::uint32_t>(m);
  f.s = s;
  return f;
}

// round(|v| * m * 2^-s), saturated to `limit`, for s >= 1: the 96-bit product in two 64-bit
// halves (no 128-bit type on a 32-bit ECU), rounded at the dropped bits' top.
constexpr std::uint64_t mul_shift(std::uint64_t v, std::uint32_t m, int s, std::uint64_t limit) {
  const std::uint64_t lo = (v & 0xFFFFFFFFu) * m;
  const std::uint64_t hi = (v >> 32) * m;  // the product is hi * 2^32 + lo
  if (s >= 32) {
    // hi * 2^32 + lo over 2^s: (hi + lo / 2^32) / 2^(s - 32); the rounding bit from lo alone when s == 32.
    const std::uint64_t top = hi + (lo >> 32);
    const int r = s - 32;
    const std::uint64_t q = r == 0 ? top + ((lo >> 31) & 1u) : (top + (std::uint64_t{1} << (r - 1))) >> r;
    return q > limit ? limit : q;
  }
  // s < 32: the result is hi * 2^(32 - s) + lo / 2^s; beyond 64 bits once hi reaches 2^(32 + s).
  if ((hi >> (32 + s)) != 0) return limit;
  const std::uint64_t q = (hi << (32 - s)) + ((lo + (std::uint64_t{1} << (s - 1))) >> s);
  return q > limit ? limit : q;
}

}  // namespace count_scale_detail

template <typename T>
class CountScale {
 public:
  // unit: what one count is worth in the scalar's unit (> 0): 1e-3 for mJ in J; 1e-9 / 1.024 for mJ in 1.024 MJ.
  explicit constexpr CountScale(double unit) : f_(make(unit)) {}

  // A count's unit as the float code wrote it (T(1e-6f)) for a float or double, which keep
  // that literal; for Fixed the same in `unit` (the SI value of one unit of the scalar).
  static constexpr CountScale of_literal(float si, double unit) {
    CountScale c(static_cast<double>(si) / unit);
    if constexpr (std::is_floating_point_v<T>) c.f_.unit = static_cast<T>(si);
    return c;
  }

  // counts x unit; for Fixed saturated (and counted) beyond the format.
  constexpr T value(std::int64_t counts) const {
    if constexpr (std::is_floating_point_v<T>) {
      return from_count<T>(counts) * f_.unit;
    } else {
      constexpr std::uint64_t kLimit = 2147483647u;
      const bool negative = counts < 0;
      const std::uint64_t mag = negative ? 0u - static_cast<std::uint64_t>(counts) : static_cast<std::uint64_t>(counts);
      // A count worth 2^31 raw steps or more (s < 1) is beyond the format unless it is 0.
      const std::uint64_t q = f_.to_value.s >= 1 ? count_scale_detail::mul_shift(mag, f_.to_value.m, f_.to_value.s, kLimit + 1)
                                               : (mag == 0 ? 0 : kLimit + 1);
      const std::int64_t signed_q = negative ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
      return T::from_raw(fixed_detail::saturate(signed_q));
    }
  }

  // The same by a correctly rounded conversion of the count for a float (static_cast: where the
  // core always used it; value()'s from_count is within one float ulp of it). Fixed: value().
  constexpr T value_cast(std::int64_t counts) const {
    if constexpr (std::is_floating_point_v<T>) {
      return static_cast<T>(counts) * f_.unit;
    } else {
      return value(counts);
    }
  }

  // counts(rate x dt) for Fixed with the tick's exact microseconds (10 ms as a Fixed is 2,621
  // raw, 0.017 % short): round(rate x us x 1e-6 / unit), the product exact in an int64.
  constexpr std::int32_t counts_per_us(T rate, std::int32_t us) const {
    static_assert(!std::is_floating_point_v<T>, "a float multiplies by its dt");
    constexpr std::uint64_t kLimit = 2000000000u;
    const std::int32_t raw = rate.raw();
    const bool negative = raw < 0;
    const std::uint64_t mag = negative ? 0u - static_cast<std::uint64_t>(std::int64_t{raw}) : static_cast<std::uint64_t>(raw);
    const std::uint64_t u = us < 0 ? 0u : static_cast<std::uint64_t>(us);
    const std::uint64_t q = count_scale_detail::mul_shift(mag * u, f_.per_us.m, f_.per_us.s, kLimit);  // < 2^31 x 2^31
    return negative ? -static_cast<std::int32_t>(q) : static_cast<std::int32_t>(q);
  }

  // counts(v) in two steps, for a product whose float code scales a factor first ((P x 1000) x
  // dt): prescale(x) is x / unit for a float (x for Fixed), counts_prescaled() the rounding of
  // that (counts() for Fixed). The float builds keep their order of operations.
  constexpr T prescale(T x) const {
    if constexpr (std::is_floating_point_v<T>) {
      return x * f_.per_unit;
    } else {
      return x;
    }
  }
  constexpr std::int32_t counts_prescaled(T x) const {
    if constexpr (std::is_floating_point_v<T>) {
      return round_float(x);
    } else {
      return counts(x);
    }
  }

  // v / unit rounded to nearest (halves away from zero), held inside +-2e9; NaN is 0.
  constexpr std::int32_t counts(T v) const {
    if constexpr (std::is_floating_point_v<T>) {
      return round_float(v * f_.per_unit);
    } else {
      constexpr std::uint64_t kLimit = 2000000000u;
      const std::int32_t raw = v.raw();
      const bool negative = raw < 0;
      const std::uint64_t mag = negative ? 0u - static_cast<std::uint64_t>(std::int64_t{raw}) : static_cast<std::uint64_t>(raw);
      std::uint64_t q = 0;
      if (f_.to_counts.s >= 1) {
        q = count_scale_detail::mul_shift(mag, f_.to_counts.m, f_.to_counts.s, kLimit);
      } else {  // a count finer than 2^-30 of a raw step (um of a km): raw x m x 2^-s, held at the limit
        const std::uint64_t p = mag * f_.to_counts.m;  // < 2^62
        const int left = -f_.to_counts.s;
        q = left >= 32 || (p >> (62 - left)) != 0 ? kLimit : p << left;
        q = q > kLimit ? kLimit : q;
      }
      return negative ? -static_cast<std::int32_t>(q) : static_cast<std::int32_t>(q);
    }
  }

 private:
  // Rounds to nearest (halves away from zero), held inside +-2e9; NaN is 0.
  static constexpr std::int32_t round_float(T x) {
    constexpr T kLimit = T(2.0e9f);
    if (!(x == x)) return 0;
    const T limited = clamp(x, -kLimit, kLimit);
    return static_cast<std::int32_t>(limited < T(0) ? limited - T(0.5) : limited + T(0.5));
  }

  // One raw step's value for Fixed (2^-F), 1 for a float (its factors are not used).
  static constexpr double raw_one() {
    if constexpr (std::is_floating_point_v<T>) {
      return 1.0;
    } else {
      return 1.0 / static_cast<double>(T::kOne);
    }
  }
  // A float keeps the unit and its inverse; Fixed its three integer factors (the ECU's
  // constant estimator holds a few dozen of these in flash: each only what it uses).
  struct FloatFactors {
    T unit;
    T per_unit;
  };
  struct FixedFactors {
    count_scale_detail::Factor to_value;   // raw steps a count
    count_scale_detail::Factor to_counts;  // counts a raw step
    count_scale_detail::Factor per_us;     // counts a raw step x us
  };
  using Factors = std::conditional_t<std::is_floating_point_v<T>, FloatFactors, FixedFactors>;
  static constexpr Factors make(double unit) {
    if constexpr (std::is_floating_point_v<T>) {
      return {from_double<T>(unit), from_double<T>(1.0 / unit)};
    } else {
      return {count_scale_detail::factor_of(unit / raw_one()), count_scale_detail::factor_of(raw_one() / unit),
              count_scale_detail::factor_of(raw_one() * 1e-6 / unit)};
    }
  }

  Factors f_;
};

// counts x f truncated towards zero, for a factor f in [0, 1] (a blend's share of a count):
// static_cast of the product for a float (the core's rule), the exact integer product for Fixed.
template <typename T>
constexpr std::int64_t scale_count(std::int64_t counts, T f) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<std::int64_t>(f * static_cast<T>(counts));
  } else {
    const std::int32_t r = f.raw() < 0 ? 0 : (f.raw() > T::kOne ? static_cast<std::int32_t>(T::kOne) : f.raw());
    const bool negative = counts < 0;
    const std::uint64_t mag = negative ? 0u - static_cast<std::uint64_t>(counts) : static_cast<std::uint64_t>(counts);
    const std::uint64_t lo = (mag & 0xFFFFFFFFu) * static_cast<std::uint32_t>(r);
    const std::uint64_t hi = (mag >> 32) * static_cast<std::uint32_t>(r);
    const std::uint64_t q = (hi << (32 - T::kFractionBits)) + (lo >> T::kFractionBits);  // exact floor; < 2^63
    return negative ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
  }
}

}  // namespace busrange::numerics
