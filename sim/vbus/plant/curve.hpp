// Host-side lookup tables for the virtual bus: a 1-D curve and a 2-D map, both with
// linear interpolation and end values held (no extrapolation). Sizes come from the
// plant file, so they live in std::vector; they are built once, never per step.
#pragma once

#include <cstddef>
#include <vector>

namespace busrange::sim {

struct Curve {
  std::vector<double> x;  // strictly increasing, at least 2 points
  std::vector<double> y;

  double operator()(double xq) const;
  bool valid() const;  // sizes match, >= 2 points, x strictly increasing
};

// z(x, y) on a grid: z[i * y.size() + j] at (x[i], y[j]); bilinear inside.
struct Map2D {
  std::vector<double> x;
  std::vector<double> y;
  std::vector<double> z;

  double operator()(double xq, double yq) const;
  bool valid() const;
};

}  // namespace busrange::sim
