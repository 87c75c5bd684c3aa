// The PBM's regen table fitted by least squares: a table the data were made from comes
// back, a breakpoint without data keeps its prior, the [0, 1] bound holds.
#include "tools/train/regen_table_fit.hpp"

#include <gtest/gtest.h>

#include <vector>

using namespace busrange::train;

namespace {
const std::vector<double> kSoc{0.0, 0.5, 0.9, 1.0};

// Samples of P = eta(SoC) T omega for SoC in [lo, hi], over a spread of operating points.
Dataset made_from(const std::vector<double>& eta, double lo, double hi, std::size_t n = 400) {
  Dataset d(5, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double soc = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
    const double torque = -100.0 - 10.0 * static_cast<double>(i % 37);
    const double speed = 40.0 + 3.0 * static_cast<double>(i % 23);
    // eta at soc by hand: linear between the breakpoints of kSoc
    double e = eta.back();
    for (std::size_t k = 0; k + 1 < kSoc.size(); ++k) {
      if (soc <= kSoc[k + 1]) {
        e = eta[k] + (eta[k + 1] - eta[k]) * (soc - kSoc[k]) / (kSoc[k + 1] - kSoc[k]);
        break;
      }
    }
    const double in[5] = {torque, speed, 0.9, soc, 25.0};
    const double out[1] = {e * torque * speed};
    d.add(in, out);
  }
  return d;
}
}  // namespace

TEST(RegenTableFit, RecoversTheTableTheDataCameFrom) {
  const std::vector<double> truth{0.91, 0.86, 0.62, 0.1};
  const std::vector<double> prior{0.88, 0.88, 0.8, 0.0};
  const RegenTableFit fit = fit_regen_table(made_from(truth, 0.0, 1.0), kSoc, prior, 1e-9);
  ASSERT_EQ(fit.efficiency.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(fit.efficiency[k], truth[k], 1e-6) << k;
  EXPECT_LT(fit.rmse_W, 1e-3 * fit.prior_rmse_W);
  EXPECT_EQ(fit.clamped, 0u);
}

TEST(RegenTableFit, ABreakpointWithoutDataKeepsItsPrior) {
  const std::vector<double> truth{0.91, 0.86, 0.62, 0.1};
  const std::vector<double> prior{0.88, 0.88, 0.8, 0.05};
  // SoC only up to 0.85: the 1.0 breakpoint has no data near it.
  const RegenTableFit fit = fit_regen_table(made_from(truth, 0.0, 0.85), kSoc, prior);
  EXPECT_EQ(fit.weight[3], 0.0);
  EXPECT_NEAR(fit.efficiency[3], prior[3], 1e-9);
  EXPECT_NEAR(fit.efficiency[0], truth[0], 2e-3);
  EXPECT_NEAR(fit.efficiency[1], truth[1], 2e-3);
}

TEST(RegenTableFit, EfficienciesStayWithinZeroAndOne) {
  const RegenTableFit fit = fit_regen_table(made_from({1.3, 0.86, 0.62, -0.2}, 0.0, 1.0), kSoc, {0.9, 0.9, 0.8, 0.0});
  EXPECT_EQ(fit.efficiency[0], 1.0);
  EXPECT_EQ(fit.efficiency[3], 0.0);
  EXPECT_EQ(fit.clamped, 2u);
}

TEST(RegenTableFit, ScoresByHand) {
  Dataset d(5, 1);
  const double a[5] = {-100.0, 10.0, 0.9, 0.5, 25.0};  // T omega = -1000 W
  const double ya[1] = {-800.0};                       // eta 0.86 predicts -860: error +60
  const double b[5] = {-200.0, 10.0, 0.9, 0.0, 25.0};  // -2000 W
  const double yb[1] = {-1900.0};                      // eta 0.91 predicts -1820: error -80
  d.add(a, ya);
  d.add(b, yb);
  const RegenTableScore s = score_regen_table(d, kSoc, {0.91, 0.86, 0.62, 0.1});
  EXPECT_NEAR(s.mean_error_W, -10.0, 1e-9);
  EXPECT_NEAR(s.rmse_W, 70.71067811865476, 1e-9);  // sqrt((60^2 + 80^2) / 2)
}

TEST(RegenTableFit, RefusesASetWithoutSoc) {
  Dataset d(3, 1);
  const double in[3] = {-100.0, 10.0, 0.9};
  const double out[1] = {-800.0};
  d.add(in, out);
  EXPECT_THROW(fit_regen_table(d, kSoc, {0.9, 0.9, 0.8, 0.0}), std::invalid_argument);
  EXPECT_THROW(fit_regen_table(made_from({0.9, 0.9, 0.8, 0.0}, 0, 1), {0.0, 0.5, 0.5, 1.0}, {0.9, 0.9, 0.8, 0.0}),
               std::invalid_argument);
}
