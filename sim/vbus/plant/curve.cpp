#include "sim/vbus/plant/curve.hpp"

#include <algorithm>

namespace busrange::sim {
namespace {

bool strictly_increasing(const std::vector<double>& v) {
  if (v.size() < 2) return false;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (!(v[i] > v[i - 1])) return false;
  }
  return true;
}

// Index i and weight w such that xq = (1 - w) x[i] + w x[i+1], ends held.
void locate(const std::vector<double>& x, double xq, std::size_t& i, double& w) {
  if (!(xq > x.front())) {
    i = 0;
    w = 0.0;
    return;
  }
  if (xq >= x.back()) {
    i = x.size() - 2;
    w = 1.0;
    return;
  }
  i = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin()) - 1;
  w = (xq - x[i]) / (x[i + 1] - x[i]);
}

}  // namespace

double Curve::operator()(double xq) const {
  std::size_t i;
  double w;
  locate(x, xq, i, w);
  return y[i] + w * (y[i + 1] - y[i]);
}

bool Curve::valid() const { return x.size() == y.size() && strictly_increasing(x); }

double Map2D::operator()(double xq, double yq) const {
  std::size_t i, j;
  double wx, wy;
  locate(x, xq, i, wx);
  locate(y, yq, j, wy);
  const std::size_t n = y.size();
  const double z0 = z[i * n + j] + wy * (z[i * n + j + 1] - z[i * n + j]);
  const double z1 = z[(i + 1) * n + j] + wy * (z[(i + 1) * n + j + 1] - z[(i + 1) * n + j]);
  return z0 + wx * (z1 - z0);
}

bool Map2D::valid() const {
  return strictly_increasing(x) && strictly_increasing(y) && z.size() == x.size() * y.size();
}

}  // namespace busrange::sim
