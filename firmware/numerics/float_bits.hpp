// binary32 values read through their bits, in integers only: for a core without an FPU (the M3)
// that must take floats written by a host (the NV record's, a route image's samples; issue 13).
#pragma once

#include <cstdint>
#include <cstring>

namespace busrange::numerics {

// v x per_unit rounded half away from zero, exactly, in integers (v = m 2^e): a float into an
// integer unit without float arithmetic (the NV record's units; a route image's samples in
// Fixed). NaN: 0; beyond int64: its limit.
inline std::int64_t fixed_of_float(float v, std::uint64_t per_unit) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  const bool negative = (bits >> 31) != 0;
  const int biased = static_cast<int>((bits >> 23) & 0xFFu);
  std::uint64_t m = bits & 0x7FFFFFu;
  if (biased == 0xFF && m != 0) return 0;
  constexpr std::uint64_t kMax = 0x7FFFFFFFFFFFFFFFu;
  std::uint64_t r = kMax;
  if (biased != 0xFF) {
    if (biased != 0) m |= 0x800000u;
    const int e = (biased != 0 ? biased : 1) - 150;
    const std::uint64_t prod = m * per_unit;  // < 2^24 x 2^40: per_unit <= 1e12
    if (e >= 0) {
      if (e < 40 && prod <= (kMax >> e)) r = prod << e;
    } else {
      const int s = -e;
      r = s > 64 ? 0u : s == 64 ? prod >> 63 : (prod >> s) + ((prod >> (s - 1)) & 1u);
    }
  }
  const std::int64_t x = static_cast<std::int64_t>(r);
  return negative ? -x : x;
}
// The bits of a binary32 as an integer in the floats' order (sign and magnitude into two's
// complement, -0 as +0): a < b as floats exactly when order_key(a) < order_key(b), for every
// a, b that is not NaN (is_nan_bits). +-inf are the ends.
constexpr std::int32_t order_key(std::uint32_t bits) {
  const auto magnitude = static_cast<std::int32_t>(bits & 0x7FFFFFFFu);
  return (bits >> 31) != 0 ? -magnitude : magnitude;
}
constexpr bool is_nan_bits(std::uint32_t bits) { return (bits & 0x7FFFFFFFu) > 0x7F800000u; }

}  // namespace busrange::numerics
