#include "tools/train/regen_table_fit.hpp"

#include <cmath>
#include <stdexcept>

#include "firmware/nn/regen_shapes.hpp"

namespace busrange::train {
namespace {

// Hat functions of the breakpoints at `s` (clamped outside the table, as Table1D is).
void hats(const std::vector<double>& bp, double s, std::vector<double>& phi) {
  phi.assign(bp.size(), 0.0);
  if (s <= bp.front()) {
    phi.front() = 1.0;
    return;
  }
  if (s >= bp.back()) {
    phi.back() = 1.0;
    return;
  }
  for (std::size_t k = 0; k + 1 < bp.size(); ++k) {
    if (s <= bp[k + 1]) {
      const double w = (s - bp[k]) / (bp[k + 1] - bp[k]);
      phi[k] = 1.0 - w;
      phi[k + 1] = w;
      return;
    }
  }
}

// Solves A x = b (symmetric positive definite, small) by Gaussian elimination with
// partial pivoting.
std::vector<double> solve(std::vector<std::vector<double>> a, std::vector<double> b) {
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;
    for (std::size_t r = c + 1; r < n; ++r) {
      if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
    }
    std::swap(a[c], a[p]);
    std::swap(b[c], b[p]);
    if (a[c][c] == 0.0) throw std::invalid_argument("regen table fit: singular system");
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  std::vector<double> x(n);
  for (std::size_t i = n; i-- > 0;) {
    double s = b[i];
    for (std::size_t k = i + 1; k < n; ++k) s -= a[i][k] * x[k];
    x[i] = s / a[i][i];
  }
  return x;
}

double table_at(const std::vector<double>& bp, const std::vector<double>& eta, double s, std::vector<double>& phi) {
  hats(bp, s, phi);
  double e = 0.0;
  for (std::size_t k = 0; k < bp.size(); ++k) e += phi[k] * eta[k];
  return e;
}

}  // namespace

RegenTableFit fit_regen_table(const Dataset& d, const std::vector<double>& soc, const std::vector<double>& prior,
                              double lambda) {
  if (d.inputs <= nn::kRegenSoc || d.outputs != 1) {
    throw std::invalid_argument("regen table fit: the training set needs the SoC input (extract --inputs extended)");
  }
  if (soc.size() < 2 || soc.size() != prior.size()) {
    throw std::invalid_argument("regen table fit: the breakpoints and the prior table differ in size");
  }
  for (std::size_t k = 0; k < soc.size(); ++k) {
    if (!(soc[k] >= 0.0 && soc[k] <= 1.0) || (k > 0 && !(soc[k] > soc[k - 1]))) {
      throw std::invalid_argument("regen table fit: SoC breakpoints must increase within [0, 1]");
    }
  }
  if (d.size() == 0) throw std::invalid_argument("regen table fit: no samples");

  const std::size_t m = soc.size();
  std::vector<std::vector<double>> a(m, std::vector<double>(m, 0.0));
  std::vector<double> b(m, 0.0);
  RegenTableFit fit;
  fit.soc = soc;
  fit.weight.assign(m, 0.0);
  fit.samples = d.size();
  std::vector<double> phi;
  double scale = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double* x = d.input(i);
    const double mech = x[nn::kRegenTorque] * x[nn::kRegenSpeed];
    const double p = d.output(i)[0];
    hats(soc, x[nn::kRegenSoc], phi);
    for (std::size_t j = 0; j < m; ++j) {
      fit.weight[j] += phi[j];
      b[j] += phi[j] * mech * p;
      for (std::size_t k = 0; k < m; ++k) a[j][k] += phi[j] * phi[k] * mech * mech;
    }
    scale += mech * mech;
  }
  scale /= static_cast<double>(d.size());
  for (std::size_t k = 0; k < m; ++k) {
    a[k][k] += lambda * scale;
    b[k] += lambda * scale * prior[k];
  }
  fit.efficiency = solve(a, b);
  for (double& e : fit.efficiency) {
    if (e < 0.0 || e > 1.0) {
      e = e < 0.0 ? 0.0 : 1.0;
      ++fit.clamped;
    }
  }

  const RegenTableScore fitted = score_regen_table(d, soc, fit.efficiency);
  const RegenTableScore before = score_regen_table(d, soc, prior);
  fit.rmse_W = fitted.rmse_W;
  fit.mean_error_W = fitted.mean_error_W;
  fit.prior_rmse_W = before.rmse_W;
  fit.prior_mean_error_W = before.mean_error_W;
  return fit;
}

RegenTableScore score_regen_table(const Dataset& d, const std::vector<double>& soc,
                                  const std::vector<double>& efficiency) {
  RegenTableScore score;
  if (d.size() == 0 || d.inputs <= nn::kRegenSoc) return score;
  std::vector<double> phi;
  double se = 0, sum = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double* x = d.input(i);
    const double err = d.output(i)[0] - table_at(soc, efficiency, x[nn::kRegenSoc], phi) * x[nn::kRegenTorque] * x[nn::kRegenSpeed];
    se += err * err;
    sum += err;
  }
  const double n = static_cast<double>(d.size());
  score.rmse_W = std::sqrt(se / n);
  score.mean_error_W = sum / n;
  return score;
}

}  // namespace busrange::train
