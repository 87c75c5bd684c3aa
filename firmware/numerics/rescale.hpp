// AffineRescale: y = round(x * a + b) on integers, with a and b real and fixed at compile time,
// in integer operations only: the conversions of a core without an FPU (a CAN signal's raw
// value into a Fixed unit, a Fixed input into a network's quantised activation; issue 13).
//
//   x of at most x_bits bits with its sign (|x| < 2^x_bits); a = m * 2^-k with the largest
//   k <= 62 that keeps |m| below 2^(61 - x_bits) (at most 52 bits: a double's mantissa;
//   |x m| < 2^61) and |b| 2^k below 2^61; B = round(b * 2^k), the offset at the product's
//   scale, so that y is rounded once; y = round_shift(x * m + B, k) (to nearest, ties away
//   from zero). Refused (valid() false) where m would keep fewer than 24 bits.
//
// Exact up to a's resolution, 2^-23 relative at worst: y differs from the real round(x a + b)
// only where x a + b lies within |x a| 2^-23 (usually far less) of a half.
#pragma once

#include <cstdint>

namespace busrange::numerics {

// A real factor as m * 2^-k with m of `bits` bits (sign in m) and k in [0, 62]; m = 0 where the
// factor is 0, NaN, below 2^-(62 - bits + 1) or too large for k = 0.
struct WideMultiplier {
  std::int64_t multiplier = 0;
  int shift = 0;
};

constexpr WideMultiplier wide_multiplier_of(double factor, int bits) {
  const bool negative = factor < 0.0;
  double a = negative ? -factor : factor;
  if (!(a > 0.0)) return {};  // 0 and NaN
  const double lo = static_cast<double>(std::int64_t{1} << (bits - 1));
  int k = 0;
  while (a < lo && k < 62) {
    a *= 2.0;
    ++k;
  }
  if (a < lo || a >= 2.0 * lo) return {};
  auto m = static_cast<std::int64_t>(a + 0.5);
  if (m == (std::int64_t{1} << bits)) {  // rounded up to the next power of two
    if (k == 0) return {};
    m /= 2;
    --k;
  }
  return {negative ? -m : m, k};
}

// round(v) of a double at construction, ties away from zero.
constexpr std::int64_t round_to_int64(double v) { return static_cast<std::int64_t>(v < 0.0 ? v - 0.5 : v + 0.5); }

// p / 2^k rounded to nearest, ties away from zero (k in [0, 62], |p| < 2^62).
__attribute__((always_inline)) constexpr std::int64_t round_shift_signed(std::int64_t p, int k) {
  if (k == 0) return p;
  const std::int64_t half = std::int64_t{1} << (k - 1);
  return p >= 0 ? (p + half) >> k : -((-p + half) >> k);
}

class AffineRescale {
 public:
  static constexpr int kMinBits = 24;  // at least a float's precision in a

  constexpr AffineRescale() = default;
  constexpr AffineRescale(double a, double b, int x_bits) {
    if (!(x_bits >= 1 && x_bits <= 37)) return;
    const int bits = 61 - x_bits > 52 ? 52 : 61 - x_bits;
    const double abs_a = a < 0.0 ? -a : a;
    const double abs_b = b < 0.0 ? -b : b;
    if (!(abs_a > 0.0) || !(abs_b < kOffsetLimit)) return;
    // The largest shift that keeps m within `bits` bits, k <= 62 and |b| 2^k below 2^61.
    int k = 0;
    double scaled_a = abs_a;
    double scaled_b = abs_b;
    const double m_limit = static_cast<double>(std::int64_t{1} << (bits - 1));
    while (k < 62 && scaled_a < m_limit && scaled_b * 2.0 < kOffsetLimit) {
      scaled_a *= 2.0;
      scaled_b *= 2.0;
      ++k;
    }
    const std::int64_t m = round_to_int64(scaled_a);
    if (m < (std::int64_t{1} << (kMinBits - 1)) || m >= (std::int64_t{1} << bits)) return;
    m_ = {a < 0.0 ? -m : m, k};
    offset_ = round_to_int64(b * static_cast<double>(std::int64_t{1} << k));
    ok_ = true;
  }

  // a was representable to kMinBits bits with b in range, for inputs of x_bits bits.
  constexpr bool valid() const { return ok_; }
  // k: a and b are held to 2^-(k+1) each, so y to (|x| + 1) 2^-(k+1) before its rounding.
  constexpr int shift() const { return m_.shift; }
  // round(x a + b), for |x| < 2^x_bits.
  constexpr std::int64_t operator()(std::int64_t x) const { return inlined(x); }
  // The same, always inlined: for a rescale known at compile time (a CAN signal's), whose
  // multiplier, offset and shift then fold into the code (the call took 30 instructions a frame).
  __attribute__((always_inline)) constexpr std::int64_t inlined(std::int64_t x) const {
    return round_shift_signed(x * m_.multiplier + offset_, m_.shift);
  }

 private:
  static constexpr double kOffsetLimit = 2305843009213693952.0;  // 2^61

  WideMultiplier m_{};
  std::int64_t offset_ = 0;
  bool ok_ = false;
};

}  // namespace busrange::numerics
