// The scalar policy of the core.
//
// The model and the network are templates over a scalar type T: double (host
// reference), float (ECU with an FPU) and, later, a fixed-point type (ECU without
// one, numerics/fixed.hpp). Model code may use only what every such T provides:
//   + - * /, comparisons, conversion from double at construction (from_double),
//   numerics::sqrt, numerics::min/max/clamp.
// No libm transcendental functions: host and ECU libraries differ, and so would the
// results. IEEE sqrt is correctly rounded, so it is bit-exact everywhere.
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

namespace busrange::numerics {

// Converts a (double) parameter into T once, at construction. Never on the hot path.
template <typename T>
constexpr T from_double(double v) {
  return static_cast<T>(v);
}

inline float sqrt(float v) { return std::sqrt(v); }
inline double sqrt(double v) { return std::sqrt(v); }
// Any other scalar (Fixed, numerics/fixed.hpp) gives its root as sqrt_of(v), found by
// argument-dependent lookup where the model is instantiated: the model's qualified call
// numerics::sqrt sees only what is declared before it, and the scalar's header may come later.
template <typename T>
constexpr T sqrt(T v) {
  return sqrt_of(v);
}

template <typename T>
constexpr T min(T a, T b) {
  return b < a ? b : a;
}
template <typename T>
constexpr T max(T a, T b) {
  return a < b ? b : a;
}
// Clamps v into [lo, hi]; a NaN v becomes lo, so nothing unbounded leaves a clamp.
template <typename T>
constexpr T clamp(T v, T lo, T hi) {
  if (!(v > lo)) return lo;
  if (v > hi) return hi;
  return v;
}
template <typename T>
constexpr T abs(T v) {
  return v < T(0) ? -v : v;
}

// An int64 count (charge, energy, distance) as the scalar. For float: the two 32-bit halves
// converted by the FPU and added, within one float ulp of the exact value (rounded twice;
// exact below 2^32),
// instead of libgcc's soft conversion (__aeabi_l2f: ~30 instructions on the M4F; a tick
// reads a dozen counts). Other scalars: their own conversion.
template <typename T>
constexpr T from_count(std::int64_t v) {
  if constexpr (std::is_same_v<T, float>) {
    // Of the magnitude: halves of one sign do not cancel (-1 is not 2^32 x -1 + (2^32 - 1)).
    const bool negative = v < 0;
    const std::uint64_t m = negative ? 0u - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
    const float f = static_cast<float>(static_cast<std::uint32_t>(m >> 32)) * 4294967296.0f +
                    static_cast<float>(static_cast<std::uint32_t>(m));
    return negative ? -f : f;
  } else {
    return static_cast<T>(v);
  }
}

// A small integer (a bin, a count of samples) as the scalar, exactly.
template <typename T>
constexpr T from_int(std::int32_t v) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(v);
  } else {
    return T(static_cast<int>(v));  // int32_t is long on the ECU: Fixed takes an int
  }
}

// The scalar truncated towards zero (static_cast's rule for a float), for a value the caller
// knows to be inside int32. Any other scalar: truncate_of(v), found by argument-dependent lookup.
template <typename T>
constexpr std::int32_t to_int32(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<std::int32_t>(v);
  } else {
    return truncate_of(v);
  }
}

}  // namespace busrange::numerics
