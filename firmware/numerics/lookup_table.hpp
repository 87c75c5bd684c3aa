// Table1D: a 1-D lookup table (breakpoints + linear interpolation) in static storage.
// Used for the OCV curve, the regen efficiency vs SoC and the BMS limits.
// Capacity is a template parameter; `size` breakpoints are used (default: all), so a
// vehicle file can give a shorter table without code changes.
// Outside the breakpoints the end values are held (no extrapolation). The inverse
// lookup needs strictly increasing values (an OCV curve) and gives x for a y.
#pragma once

#include <array>
#include <cstddef>

namespace busrange::numerics {

template <typename T, std::size_t N>
struct Table1D {
  static_assert(N >= 2, "a table needs at least two breakpoints");
  std::array<T, N> x;  // strictly increasing over [0, size)
  std::array<T, N> y;
  std::size_t size = N;  // breakpoints in use, 2..N

  // y(x) with linear interpolation; end values held outside [x0, xN-1].
  constexpr T operator()(T xq) const { return interpolate(x, y, xq); }

  // x(y) for a strictly increasing y (monotonic inverse); ends held.
  constexpr T inverse(T yq) const { return interpolate(y, x, yq); }

  // True if x (and for inverse(), y) is strictly increasing and size is valid:
  // check once at start-up (a table from a file may be bad).
  constexpr bool x_increasing() const { return increasing(x); }
  constexpr bool y_increasing() const { return increasing(y); }

  // Convert the stored values to another scalar type (e.g. the double parameters of
  // the vehicle into the model's float).
  template <typename U>
  constexpr Table1D<U, N> as() const {
    Table1D<U, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      out.x[i] = static_cast<U>(x[i]);
      out.y[i] = static_cast<U>(y[i]);
    }
    out.size = size;
    return out;
  }

 private:
  constexpr bool increasing(const std::array<T, N>& v) const {
    if (size < 2 || size > N) return false;
    for (std::size_t i = 1; i < size; ++i) {
      if (!(v[i - 1] < v[i])) return false;
    }
    return true;
  }
  constexpr T interpolate(const std::array<T, N>& xs, const std::array<T, N>& ys, T q) const {
    const std::size_t last = size - 1;
    if (!(q > xs[0])) return ys[0];  // also catches NaN: hold the first value
    if (!(q < xs[last])) return ys[last];
    // The first breakpoint at or above q, by bisection (xs[lo] < q <= xs[hi]): the same
    // segment a linear search finds, in 5 steps for 32 points instead of up to 31.
    std::size_t lo = 0, hi = last;
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (xs[mid] < q ? lo : hi) = mid;
    }
    const std::size_t i = hi;
    const T t = (q - xs[i - 1]) / (xs[i] - xs[i - 1]);
    return ys[i - 1] + t * (ys[i] - ys[i - 1]);
  }
};

// The float table of the ECU, compiled once (model/bus_model.cpp): each translation unit that
// inlines a lookup otherwise keeps its own out-of-line copy of interpolate (136 B of flash each).
extern template struct Table1D<float, 32>;

}  // namespace busrange::numerics
