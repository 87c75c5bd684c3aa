// Table1D: a fixed-size 1-D lookup table (breakpoints + linear interpolation).
// Used for the OCV curve, the regen efficiency vs SoC and the BMS limits.
// Outside the breakpoints the end values are held (no extrapolation). The inverse
// lookup needs strictly increasing values (an OCV curve) and gives x for a y.
#pragma once

#include <array>
#include <cstddef>

namespace busrange::numerics {

template <typename T, std::size_t N>
struct Table1D {
  static_assert(N >= 2, "a table needs at least two breakpoints");
  std::array<T, N> x;  // strictly increasing
  std::array<T, N> y;

  // y(x) with linear interpolation; end values held outside [x0, xN-1].
  constexpr T operator()(T xq) const { return interpolate(x, y, xq); }

  // x(y) for a strictly increasing y (monotonic inverse); ends held.
  constexpr T inverse(T yq) const { return interpolate(y, x, yq); }

  // True if x (and for inverse(), y) is strictly increasing: check once at start-up.
  constexpr bool x_increasing() const { return increasing(x); }
  constexpr bool y_increasing() const { return increasing(y); }

 private:
  static constexpr bool increasing(const std::array<T, N>& v) {
    for (std::size_t i = 1; i < N; ++i) {
      if (!(v[i - 1] < v[i])) return false;
    }
    return true;
  }
  static constexpr T interpolate(const std::array<T, N>& xs, const std::array<T, N>& ys, T q) {
    if (!(q > xs[0])) return ys[0];  // also catches NaN: hold the first value
    if (!(q < xs[N - 1])) return ys[N - 1];
    // Linear search: the tables are small (< 32 points) and this stays branch-predictable.
    std::size_t i = 1;
    while (q > xs[i]) ++i;
    const T t = (q - xs[i - 1]) / (xs[i] - xs[i - 1]);
    return ys[i - 1] + t * (ys[i] - ys[i - 1]);
  }
};

}  // namespace busrange::numerics
