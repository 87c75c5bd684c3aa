// Fixed<F>: the third scalar type of the core (numerics/scalar.hpp), for an ECU without
// an FPU (Cortex-M3). A value is raw * 2^-F with raw an int32 in [-(2^31-1), 2^31-1].
//
// The rules (docs/numerics.md, Fixed point):
//  - Arithmetic goes through int64 intermediates; every narrowing (the product's shift,
//    a quotient, a square root, a double at construction) rounds to nearest, ties away
//    from zero, the same rule as the network's integer kernels (nn/quantized.hpp).
//  - A result outside the raw range saturates to +-(2^31-1) and counts one saturation in
//    fixed_saturations(), which the application reports. -2^31 is never produced, so
//    negation and abs never overflow.
//  - No 64-bit division anywhere: the Cortex-M3 has none, and `/` on an int64 would call
//    the library's __aeabi_ldivmod. A quotient is a 64-by-32 division written
//    out in 32-bit operations (udiv64_32: two 16-bit digits, each one hardware UDIV on the
//    M3). Where the divisor is a
//    parameter, precompute Reciprocal::of(divisor) at construction: one multiplication and
//    a shift at run time.
//  - sqrt by integer Newton iteration (numerics::sqrt(Fixed), through sqrt_of).
//  - A double enters only through the explicit constructor, at construction
//    (from_double<Fixed<F>>); to_double() is for tests and host tools.
#pragma once

#include <cstdint>

#include "firmware/numerics/scalar.hpp"

namespace busrange::numerics {

// Saturations of every Fixed operation since start-up (or the last reset by its reader).
// One plain counter for all F: the model has one scalar type, and the count is a
// diagnostic (an operation that saturated is wrong, whichever it was).
inline std::uint32_t g_fixed_saturations = 0;
inline std::uint32_t fixed_saturations() { return g_fixed_saturations; }
inline void reset_fixed_saturations() { g_fixed_saturations = 0; }

namespace fixed_detail {

inline constexpr std::int64_t kRawMax = 2147483647;  // 2^31 - 1; -kRawMax is the minimum

// The rare path of saturate: counted, out of line.
__attribute__((noinline, cold)) inline std::int32_t saturated(std::int64_t v) {
  ++g_fixed_saturations;
  return static_cast<std::int32_t>(v > 0 ? kRawMax : -kRawMax);
}
// Narrows an int64 to the raw range, counting a saturation. Inlined everywhere with the basic
// operations (a call per + and * cost the M3 app a third of its tick): the common path is a
// compare of the high word.
__attribute__((always_inline)) constexpr std::int32_t saturate(std::int64_t v) {
  // In range: v is its own low word sign-extended, and not -2^31 (two compares on the M3).
  const auto low = static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::uint64_t>(v)));
  if (low != v || low == INT32_MIN) return saturated(v);
  return low;
}

// p / 2^s rounded to nearest, ties away from zero (s in [1, 62], |p| < 2^62), without a
// branch: >> is floor (arithmetic, as GCC defines it), and for p < 0
// -floor((-p + half) / 2^s) = floor((p + half - 1) / 2^s): the sign's -1 added.
constexpr std::int64_t round_shift(std::int64_t p, int s) {
  const std::int64_t half = std::int64_t{1} << (s - 1);
  return (p + half + (p >> 63)) >> s;
}

// n / d truncated, for d > 0 and (n >> 32) < d (the quotient fits 32 bits), in 32-bit
// operations only: Knuth's algorithm D with two 16-bit quotient digits on a normalised
// divisor (Hacker's Delight, divlu). Each digit is one 32-by-32 division, which the M3 does
// in hardware (UDIV); no __aeabi_uldivmod. `remainder` gets n - q d. The intermediate
// products wrap modulo 2^32 by design: their true values differ from the wrapped ones only
// in bits the algorithm discards.
constexpr std::uint32_t udiv64_32(std::uint64_t n, std::uint32_t d, std::uint64_t& remainder) {
  constexpr std::uint32_t kBase = 65536;
  const auto high = static_cast<std::uint32_t>(n >> 32);
  const auto low = static_cast<std::uint32_t>(n);
  const int s = __builtin_clz(d);  // 0..31: shift the divisor's top bit to bit 31
  const std::uint32_t v = d << s;
  const std::uint32_t v1 = v >> 16;
  const std::uint32_t v0 = v & 0xFFFFu;
  const std::uint32_t u32 = s == 0 ? high : (high << s) | (low >> (32 - s));
  const std::uint32_t u10 = low << s;
  const std::uint32_t u1 = u10 >> 16;
  const std::uint32_t u0 = u10 & 0xFFFFu;
  // First digit: estimate from the top two digits, then correct (at most twice).
  std::uint32_t q1 = u32 / v1;
  std::uint32_t rhat = u32 - q1 * v1;
  while (q1 >= kBase || q1 * v0 > kBase * rhat + u1) {
    --q1;
    rhat += v1;
    if (rhat >= kBase) break;
  }
  const std::uint32_t u21 = u32 * kBase + u1 - q1 * v;  // wraps by design
  // Second digit.
  std::uint32_t q0 = u21 / v1;
  rhat = u21 - q0 * v1;
  while (q0 >= kBase || q0 * v0 > kBase * rhat + u0) {
    --q0;
    rhat += v1;
    if (rhat >= kBase) break;
  }
  remainder = (u21 * kBase + u0 - q0 * v) >> s;
  return q1 * kBase + q0;
}

// n / d truncated for any n and d > 0 (`remainder` gets n mod d), by two udiv64_32 digits: a
// 64-bit quotient without __aeabi_uldivmod (a timestamp's seconds, a mean over many ticks).
constexpr std::uint64_t udiv64_by_32(std::uint64_t n, std::uint32_t d, std::uint32_t& remainder) {
  const auto high = static_cast<std::uint32_t>(n >> 32);
  const std::uint32_t q1 = high / d;
  std::uint64_t r = 0;
  const std::uint32_t q0 = udiv64_32((std::uint64_t{high % d} << 32) | static_cast<std::uint32_t>(n), d, r);
  remainder = static_cast<std::uint32_t>(r);
  return (std::uint64_t{q1} << 32) | q0;
}

// n / d rounded to nearest, ties away from zero (up: n and d are magnitudes); the same
// precondition. The result may be 2^32 (the rounding of 2^32 - 1/2), hence 64 bits.
constexpr std::uint64_t udiv64_32_round(std::uint64_t n, std::uint32_t d) {
  std::uint64_t r = 0;
  const std::uint64_t q = udiv64_32(n, d, r);
  return 2 * r >= d ? q + 1 : q;
}

// floor(sqrt(n)) for n < 2^62 by Newton's iteration x' = (x + n / x) / 2 from a power of
// two at or above the root; the sequence falls monotonically to the floor root (integer
// Newton never steps below it from above: (x + n/x) / 2 >= sqrt(n) by AM-GM). n / x
// meets udiv64_32's precondition: x >= floor(sqrt(n)) > n / 2^32 for n < 2^62.
constexpr std::uint32_t isqrt_floor(std::uint64_t n) {
  if (n == 0) return 0;
  const int bits = 64 - __builtin_clzll(n);  // CLZ: 2^(bits-1) <= n < 2^bits
  const int e = (bits + 1) / 2;
  // From x = 2^e >= sqrt(n), the first step (x + n / x) / 2 divides by a power of two: a shift.
  std::uint64_t x = ((std::uint64_t{1} << e) + (n >> e)) >> 1;  // still >= floor(sqrt(n))
  for (;;) {
    std::uint64_t unused = 0;
    const std::uint64_t next = (x + udiv64_32(n, static_cast<std::uint32_t>(x), unused)) >> 1;
    if (next >= x) return static_cast<std::uint32_t>(x);
    x = next;
  }
}

}  // namespace fixed_detail

template <int F>
class Fixed {
  static_assert(F >= 1 && F <= 30, "Fixed<F>: 1 to 30 fractional bits of an int32");

 public:
  using Raw = std::int32_t;
  static constexpr int kFractionBits = F;
  static constexpr std::int64_t kOne = std::int64_t{1} << F;

  constexpr Fixed() = default;
  // An integer, exactly (saturated if it does not fit).
  __attribute__((always_inline)) explicit constexpr Fixed(int v) : raw_(fixed_detail::saturate(std::int64_t{v} * kOne)) {}
  // A count (numerics::from_count): exactly, saturated beyond the range (+-2^(31-F)).
  explicit constexpr Fixed(std::int64_t v)
      : raw_(fixed_detail::saturate(v > (std::int64_t{1} << 40) ? (std::int64_t{1} << 40) * kOne
                                    : v < -(std::int64_t{1} << 40) ? -(std::int64_t{1} << 40) * kOne
                                                                   : v * kOne)) {}
  // A double, rounded to nearest (ties away from zero) and saturated; NaN gives 0 and
  // counts. At construction only (from_double): on the M3 a double is soft-float code. A
  // literal in model code (T(0.5)) is folded by the compiler: always inlined, so that -Os
  // does not keep a call with a constant argument (ctest ecu_m3_no_float_helpers).
  __attribute__((always_inline)) explicit constexpr Fixed(double v) : raw_(from_double_raw(v)) {}
  // A float literal of the SI code (T(0.05f)) exactly as the double it widens to (said, not
  // implied: -Wdouble-promotion).
  __attribute__((always_inline)) explicit constexpr Fixed(float v) : raw_(from_double_raw(static_cast<double>(v))) {}

  __attribute__((always_inline)) static constexpr Fixed from_raw(Raw r) {
    Fixed f;
    f.raw_ = r == INT32_MIN ? fixed_detail::saturated(std::int64_t{r}) : r;
    return f;
  }
  __attribute__((always_inline)) constexpr Raw raw() const { return raw_; }
  // For tests and host tools only.
  constexpr double to_double() const { return static_cast<double>(raw_) / static_cast<double>(kOne); }

  __attribute__((always_inline)) constexpr Fixed operator-() const { return from_raw(-raw_); }
  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    return of_saturated(fixed_detail::saturate(std::int64_t{a.raw_} + b.raw_));
  }
  // Inlined, as + is not: its calls were 600 instructions a tick of the M3 app, and + inlined as
  // well would take 2.2 KB more of the M3's flash (docs/decisions.md, Inlining on the M3).
  __attribute__((always_inline)) friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return of_saturated(fixed_detail::saturate(std::int64_t{a.raw_} - b.raw_));
  }
  friend constexpr Fixed operator*(Fixed a, Fixed b) {
    return of_saturated(fixed_detail::saturate(fixed_detail::round_shift(std::int64_t{a.raw_} * b.raw_, F)));
  }
  // a / b rounded to nearest. Division by zero saturates towards the sign of a (0 / 0
  // gives 0) and counts. Costs two hardware 32-bit divisions and their corrections on the
  // M3: where b is a parameter, multiply by a Reciprocal instead.
  friend constexpr Fixed operator/(Fixed a, Fixed b) {
    if (b.raw_ == 0) {
      ++g_fixed_saturations;
      return from_raw(a.raw_ > 0 ? static_cast<Raw>(fixed_detail::kRawMax)
                                 : (a.raw_ < 0 ? static_cast<Raw>(-fixed_detail::kRawMax) : 0));
    }
    const bool negative = (a.raw_ < 0) != (b.raw_ < 0);
    const std::uint64_t n = static_cast<std::uint64_t>(a.raw_ < 0 ? -std::int64_t{a.raw_} : a.raw_) << F;
    const auto d = static_cast<std::uint32_t>(b.raw_ < 0 ? -std::int64_t{b.raw_} : b.raw_);
    if ((n >> 32) >= d) {  // |a / b| >= 2^32 raw steps: far beyond the range
      ++g_fixed_saturations;
      return from_raw(negative ? static_cast<Raw>(-fixed_detail::kRawMax) : static_cast<Raw>(fixed_detail::kRawMax));
    }
    // A numerator within 32 bits (|a| below 2^(32-F) raw, 1/16 in Q14.18: a table interval's
    // fraction, most ratios of small values) takes one hardware division.
    std::int64_t q = 0;
    if ((n >> 32) == 0) {
      const auto n32 = static_cast<std::uint32_t>(n);
      const std::uint32_t q32 = n32 / d;
      q = q32 + ((n32 - q32 * d) >= d - (n32 - q32 * d) ? 1 : 0);  // remainder >= d / 2: round up
    } else {
      q = static_cast<std::int64_t>(fixed_detail::udiv64_32_round(n, d));
    }
    return from_raw(fixed_detail::saturate(negative ? -q : q));
  }
  constexpr Fixed& operator+=(Fixed b) { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw_ == b.raw_; }
  friend constexpr bool operator!=(Fixed a, Fixed b) { return a.raw_ != b.raw_; }
  friend constexpr bool operator<(Fixed a, Fixed b) { return a.raw_ < b.raw_; }
  friend constexpr bool operator<=(Fixed a, Fixed b) { return a.raw_ <= b.raw_; }
  friend constexpr bool operator>(Fixed a, Fixed b) { return a.raw_ > b.raw_; }
  friend constexpr bool operator>=(Fixed a, Fixed b) { return a.raw_ >= b.raw_; }

 private:
  // A result of saturate (never -2^31): from_raw's check is not needed.
  __attribute__((always_inline)) static constexpr Fixed of_saturated(Raw r) {
    Fixed f;
    f.raw_ = r;
    return f;
  }
  __attribute__((always_inline)) static constexpr Raw from_double_raw(double v) {
    if (!(v == v)) {
      ++g_fixed_saturations;
      return 0;
    }
    const double scaled = v * static_cast<double>(kOne);
    constexpr double kLimit = 2147483647.5;  // rounds to 2^31 and beyond
    if (scaled >= kLimit) return fixed_detail::saturate(fixed_detail::kRawMax + 1);
    if (scaled <= -kLimit) return fixed_detail::saturate(-fixed_detail::kRawMax - 1);
    // Round half away from zero, exactly: the truncation and the fraction are exact.
    auto t = static_cast<std::int64_t>(scaled);
    const double fraction = scaled - static_cast<double>(t);
    if (fraction >= 0.5) ++t;
    if (fraction <= -0.5) --t;
    return fixed_detail::saturate(t);
  }

  Raw raw_ = 0;
};

// Division by a divisor known at construction: 1/d as m * 2^-s with m in [2^30, 2^31),
// computed once in integers (no double, no 64-bit divide); x / d is then
// round(x.raw * m * 2^-s), within one raw step of x / d (exact when d is a power of two).
template <int F>
class Reciprocal {
 public:
  // d != 0; a zero divisor gives a reciprocal of 0 (x / 0 is then 0) and counts.
  static constexpr Reciprocal of(Fixed<F> d) {
    Reciprocal r;
    if (d.raw() == 0) {
      ++g_fixed_saturations;
      return r;
    }
    r.negative_ = d.raw() < 0;
    const auto magnitude = static_cast<std::uint32_t>(r.negative_ ? -std::int64_t{d.raw()} : d.raw());
    // x_raw / d_raw * 2^F = x_raw * (2^(F + s) / d_raw) * 2^-s: choose s so that the
    // quotient 2^(F + s) / d_raw lies in [2^30, 2^31).
    int bits = 0;
    for (std::uint32_t m = magnitude; m != 0; m >>= 1) ++bits;  // 2^(bits-1) <= d < 2^bits
    r.shift_ = 30 + bits - F;  // >= 1; 2^(30+bits) / d in (2^30, 2^31]
    std::uint64_t m = fixed_detail::udiv64_32_round(std::uint64_t{1} << (30 + bits), magnitude);
    if (m >= (std::uint64_t{1} << 31)) {  // d a power of two: 2^31 exactly; halve both
      m >>= 1;
      --r.shift_;
    }
    r.multiplier_ = static_cast<std::uint32_t>(m);
    return r;
  }

  // x / d.
  constexpr Fixed<F> times(Fixed<F> x) const {
    const std::int64_t p = std::int64_t{x.raw()} * multiplier_;  // |p| < 2^62
    const std::int64_t q = shift_ >= 1 ? fixed_detail::round_shift(p, shift_) : p;  // shift 0: d = 2^-F, F = 30
    return Fixed<F>::from_raw(fixed_detail::saturate(negative_ ? -q : q));
  }

  constexpr std::uint32_t multiplier() const { return multiplier_; }
  constexpr int shift() const { return shift_; }

 private:
  std::uint32_t multiplier_ = 0;
  int shift_ = 1;
  bool negative_ = false;
};

// numerics::to_int32(Fixed) (scalar.hpp): truncated towards zero, as static_cast of a float.
template <int F>
constexpr std::int32_t truncate_of(Fixed<F> x) {
  const std::int32_t r = x.raw();
  return r >= 0 ? r >> F : -((-r) >> F);
}

// numerics::sqrt(Fixed) (scalar.hpp) by integer Newton iteration: raw = round(sqrt(x.raw *
// 2^F)). A negative x has no root: it gives 0 and counts a saturation (the model guards its
// one sqrt argument).
template <int F>
constexpr Fixed<F> sqrt_of(Fixed<F> x) {
  if (x.raw() < 0) {
    ++g_fixed_saturations;
    return Fixed<F>{};
  }
  const std::uint64_t n = static_cast<std::uint64_t>(x.raw()) << F;  // < 2^61
  const std::uint64_t y = fixed_detail::isqrt_floor(n);
  // Round to nearest: sqrt(n) >= y + 1/2  <=>  n >= y^2 + y + 1/4  <=>  n > y^2 + y.
  const std::uint64_t rounded = n > y * y + y ? y + 1 : y;
  return Fixed<F>::from_raw(static_cast<std::int32_t>(rounded));  // <= 2^30.5: fits
}

}  // namespace busrange::numerics
