// The trainer's network: the backward pass against finite differences (double), with
// batch normalisation, dropout and the physics penalty all active; batch-norm folding.
#include "tools/train/network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/vbus/sensors/random.hpp"

namespace busrange::train {
namespace {

struct GradientCase {
  NetworkConfig config;
  std::size_t batch = 6;
  std::vector<double> x_n, t_n, x_raw;
  DropoutMasks masks;
  LossOptions options;
};

GradientCase make_case(double penalty_weight) {
  GradientCase c;
  c.config.inputs = 3;
  c.config.outputs = 2;
  c.config.hidden = {{5, true, 0.0}, {4, false, 0.3}, {3, true, 0.0}};
  c.config.leaky_slope = 0.1;
  sim::Pcg32 rng(42);
  for (std::size_t k = 0; k < c.batch * 3; ++k) c.x_n.push_back(rng.normal());
  for (std::size_t k = 0; k < c.batch * 2; ++k) c.t_n.push_back(rng.normal());
  for (std::size_t s = 0; s < c.batch; ++s) {
    c.x_raw.push_back(rng.uniform(-2.0, 2.0));  // torque: both signs
    c.x_raw.push_back(rng.uniform(0.5, 1.5));   // speed
    c.x_raw.push_back(0.9);
  }
  c.masks.resize(3);
  for (std::size_t k = 0; k < c.batch * 4; ++k) c.masks[1].push_back(rng.uniform() < 0.3 ? 0.0 : 1.0 / 0.7);
  c.options.penalty = {penalty_weight, 0, 1};
  c.options.output_scale = 0.8;
  c.options.output_offset = 0.1;
  return c;
}

// Central differences over every parameter; h relative to the parameter.
void expect_gradient_matches(Network& net, const GradientCase& c, std::size_t* checked) {
  const Batch batch{c.batch, c.x_n.data(), c.t_n.data(), c.x_raw.data()};
  std::vector<double> grad;
  net.loss_and_gradient(batch, c.masks, c.options, grad);
  std::vector<double>& p = net.parameters();
  ASSERT_EQ(grad.size(), p.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double saved = p[k];
    const double h = 1e-6 * (std::fabs(saved) > 1.0 ? std::fabs(saved) : 1.0);
    p[k] = saved + h;
    const double up = net.loss(batch, c.masks, c.options);
    p[k] = saved - h;
    const double down = net.loss(batch, c.masks, c.options);
    p[k] = saved;
    const double numeric = (up - down) / (2.0 * h);
    // The floor 1e-4 is far above the differences' rounding noise (~1e-10 here), far below
    // the gradients (1e-3 .. 1); a dense bias before batch norm has a zero gradient.
    const double err = std::fabs(numeric - grad[k]) / (1e-4 + std::fabs(numeric) + std::fabs(grad[k]));
    worst = err > worst ? err : worst;
    EXPECT_LT(err, 1e-5) << "parameter " << k << ": analytic " << grad[k] << ", numeric " << numeric;
  }
  *checked = p.size();
  ::testing::Test::RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("gradient check: %zu parameters, worst relative error %.2e\n", p.size(), worst);
}

TEST(NetworkGradient, MatchesFiniteDifferencesWithBatchNormDropoutAndPenalty) {
  GradientCase c = make_case(0.7);
  Network net(c.config);
  sim::Pcg32 rng(7);
  net.initialise(rng);
  // Gamma and beta away from 1 and 0 (and biases from 0), so no gradient is a special case.
  for (double& v : net.parameters()) v += 0.05 * rng.normal();

  // The penalty must be active in this case, or the test would not cover it.
  GradientCase no_penalty = c;
  no_penalty.options.penalty.weight = 0.0;
  const Batch batch{c.batch, c.x_n.data(), c.t_n.data(), c.x_raw.data()};
  const Batch batch0{c.batch, no_penalty.x_n.data(), no_penalty.t_n.data(), no_penalty.x_raw.data()};
  EXPECT_GT(net.loss(batch, c.masks, c.options), net.loss(batch0, no_penalty.masks, no_penalty.options) + 1e-3);

  std::size_t checked = 0;
  expect_gradient_matches(net, c, &checked);
  // 3x5+5 +5+5 | 5x4+4 | 4x3+3 +3+3 | 3x2+2 parameters
  EXPECT_EQ(checked, 20u + 10u + 24u + 15u + 6u + 8u);
}

TEST(NetworkGradient, PenaltyAloneMatchesFiniteDifferences) {
  GradientCase c = make_case(2.0);
  c.config.hidden = {{4, false, 0.0}};
  c.masks.assign(1, {});
  for (double& t : c.t_n) t = 0.0;
  // P = y_n * 0.8 - 1.5 is near -1.5: wrong-signed where T > 0, beyond the shaft's power
  // where -1.5 < T omega < 0. Both terms must be active, or the check would not cover them.
  c.options.output_offset = -1.5;
  Network net(c.config);
  sim::Pcg32 rng(9);
  net.initialise(rng);
  int sign = 0, magnitude = 0;
  for (std::size_t s = 0; s < c.batch; ++s) {
    double y[2];
    net.forward(&c.x_n[s * 3], y);
    const double p = y[0] * c.options.output_scale + c.options.output_offset;
    const double torque = c.x_raw[s * 3], mech = torque * c.x_raw[s * 3 + 1];
    sign += (torque > 0 && p < 0) || (torque < 0 && p > 0);
    magnitude += torque < 0 && mech - p > 0;
  }
  EXPECT_GT(sign, 0);
  EXPECT_GT(magnitude, 0);
  std::size_t checked = 0;
  expect_gradient_matches(net, c, &checked);
}

TEST(NetworkGradient, PenaltyIsZeroForPhysicalOutputs) {
  // One sample in regen (T < 0) whose prediction lies between T omega and 0, one in
  // traction with a positive prediction: no penalty.
  NetworkConfig cfg;
  cfg.inputs = 3;
  cfg.outputs = 1;
  cfg.hidden = {{2, false, 0.0}};
  Network net(cfg);
  std::vector<double>& p = net.parameters();
  for (double& v : p) v = 0.0;
  // Output bias only: y_n = b.
  p.back() = -0.5;
  const double x_n[3] = {0, 0, 0};
  const double t_n[1] = {-0.5};
  const double regen[3] = {-2.0, 1.0, 0.9};  // T omega = -2, P = -0.5
  LossOptions opt;
  opt.penalty = {1.0, 0, 1};
  EXPECT_EQ(net.loss({1, x_n, t_n, regen}, {}, opt), 0.0);
  const double regen_small[3] = {-0.25, 1.0, 0.9};  // T omega = -0.25 > P = -0.5: too much power
  EXPECT_DOUBLE_EQ(net.loss({1, x_n, t_n, regen_small}, {}, opt), 0.25 * 0.25);
  const double traction[3] = {2.0, 1.0, 0.9};  // wrong sign: P < 0 with T > 0
  EXPECT_DOUBLE_EQ(net.loss({1, x_n, t_n, traction}, {}, opt), 0.5 * 0.5);
}

TEST(NetworkBatchNorm, FoldedLayersGiveTheSameInference) {
  NetworkConfig cfg;
  cfg.inputs = 3;
  cfg.outputs = 1;
  cfg.hidden = {{6, true, 0.0}, {5, true, 0.2}};
  Network net(cfg);
  sim::Pcg32 rng(3);
  net.initialise(rng);
  for (double& v : net.parameters()) v += 0.1 * rng.normal();
  std::vector<double> x(50 * 3);
  for (double& v : x) v = rng.normal(0.3, 2.0);
  net.update_batch_norm_statistics(x.data(), 50);
  EXPECT_NE(net.batch_norm_mean(0)[0], 0.0);
  for (std::size_t s = 0; s < 50; ++s) {
    double y = 0.0;
    net.forward(&x[s * 3], &y);
    // The folded network by hand.
    std::vector<double> a(x.begin() + static_cast<long>(s * 3), x.begin() + static_cast<long>(s * 3 + 3));
    for (std::size_t l = 0; l < net.dense_layers(); ++l) {
      std::vector<double> w, b;
      net.folded_layer(l, w, b);
      std::vector<double> z(b.size());
      for (std::size_t j = 0; j < b.size(); ++j) {
        double acc = b[j];
        for (std::size_t i = 0; i < a.size(); ++i) acc += w[j * a.size() + i] * a[i];
        z[j] = l + 1 < net.dense_layers() && acc <= 0.0 ? cfg.leaky_slope * acc : acc;
      }
      a = z;
    }
    EXPECT_NEAR(a[0], y, 1e-12 * (1.0 + std::fabs(y)));
  }
}

TEST(NetworkConfig, RejectsBadConfigurations) {
  NetworkConfig cfg;
  cfg.hidden = {{0, false, 0.0}};
  EXPECT_THROW(Network{cfg}, std::invalid_argument);
  cfg.hidden = {{4, false, 1.0}};
  EXPECT_THROW(Network{cfg}, std::invalid_argument);
  cfg.hidden = {{4, false, 0.0}};
  cfg.leaky_slope = -0.1;
  EXPECT_THROW(Network{cfg}, std::invalid_argument);
}

}  // namespace
}  // namespace busrange::train
