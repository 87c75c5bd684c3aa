// float -> 64-bit integer conversions for the Cortex-M4F, in integer arithmetic. libgcc's
// __aeabi_f2lz / __aeabi_f2ulz (a C cast of a float to int64_t / uint64_t: the estimator's
// integer Coulomb and energy counts, every tick) go through soft double: __aeabi_f2d,
// __aeabi_dmul, __aeabi_d2uiz, __aeabi_dsub, ~1.6 KB of code and a few hundred instructions
// a call on a core whose FPU is single precision. These definitions replace them in the
// images that link busrange_target_startup (the linker takes a symbol from the first archive
// that defines it; libgcc comes last). In range the result is the exact truncation (the C++
// conversion, as on the host); out of range, where C++ leaves it undefined, they saturate
// like the FPU's VCVT (NaN gives 0). AEABI helpers use the base procedure call standard
// (the float arrives in r0) also in a hard-float build: pcs("aapcs").
#include <cstdint>
#include <cstring>

extern "C" {
__attribute__((pcs("aapcs"))) std::int64_t __aeabi_f2lz(float f);
__attribute__((pcs("aapcs"))) std::uint64_t __aeabi_f2ulz(float f);
}

namespace {

struct Parts {
  bool negative;
  bool nan;
  int exponent;           // unbiased; the value is significand * 2^(exponent - 23)
  std::uint32_t significand;  // with the hidden bit; 0 for zeros and subnormals (|f| < 1 anyway)
};

Parts split(float f) {
  std::uint32_t b = 0;
  std::memcpy(&b, &f, sizeof b);
  const auto biased = static_cast<int>((b >> 23) & 0xFFu);
  const std::uint32_t fraction = b & 0x7FFFFFu;
  return {(b >> 31) != 0u, biased == 0xFF && fraction != 0u, biased - 127,
          biased == 0 ? 0u : (fraction | 0x800000u)};
}

// |f| truncated, for 0 <= exponent < 64.
std::uint64_t magnitude(const Parts& p) {
  if (p.exponent < 0) return 0u;
  const std::uint64_t m = p.significand;
  return p.exponent >= 23 ? m << (p.exponent - 23) : m >> (23 - p.exponent);
}

}  // namespace

std::int64_t __aeabi_f2lz(float f) {
  const Parts p = split(f);
  if (p.nan) return 0;
  if (p.exponent >= 63) return p.negative ? INT64_MIN : INT64_MAX;  // also -2^63 exactly
  const std::uint64_t v = magnitude(p);
  return p.negative ? -static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v);
}

std::uint64_t __aeabi_f2ulz(float f) {
  const Parts p = split(f);
  if (p.nan || p.negative) return 0u;  // (-1, 0) truncates to 0; below, C++ leaves it undefined
  if (p.exponent >= 64) return UINT64_MAX;
  return magnitude(p);
}
