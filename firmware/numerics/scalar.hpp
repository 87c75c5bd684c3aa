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

}  // namespace busrange::numerics
