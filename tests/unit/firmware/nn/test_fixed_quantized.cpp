// FixedQuantMlp: the bundled int16 network with integer input and output rescales, fed the
// regen operating point in the model's fixed units (model/fixed_units.hpp: kNm, kW), against
// the same network's float-boundary kernel (QuantMlp) at the same physical point.
#include "firmware/nn/fixed_quantized.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "firmware/model/fixed_regen.hpp"
#include "firmware/model/fixed_units.hpp"
#include "firmware/nn/bundled_regen.hpp"
#include "firmware/nn/regen_shapes.hpp"

using namespace busrange;
using model::FixedUnits;
using model::ModelFixed;

namespace {
using Shape = nn::BundledRegenShape;
using FixedNet = model::FixedRegenNetwork;
const FixedNet& kFixedNet = model::kBundledRegenFixed;  // torque kNm, speed rad/s, fractions; P_EM kW
constexpr std::array<double, Shape::kInputs> kUnitsIn = model::fixed_regen_input_units();

// The rule's steps 1 and 4 in double at the Fixed inputs' own values (the independent
// reference): normalise, scale, round to nearest, the integer layers, de-quantise.
double ideal_W(const FixedNet::Input& xf) {
  const auto& p = nn::kBundledRegenInt16.params();
  const auto& n = p.normalisation;
  nn::QuantMlp<std::int16_t, Shape>::QuantInput q{};
  for (std::size_t i = 0; i < Shape::kInputs; ++i) {
    const double x = xf[i].to_double() * kUnitsIn[i];
    const double v = (x - double(n.input_offset[i])) * double(n.input_scale[i]) * double(p.input_inv_scale[i]);
    q[i] = static_cast<nn::Activation>(std::clamp(std::llround(v), -32767LL, 32767LL));
  }
  std::uint32_t s = 0;
  const auto acc = nn::kBundledRegenInt16.forward_quantised(q, s);
  return double(acc[0]) * double(p.output_scale[0]) * double(n.output_scale[0]) + double(n.output_offset[0]);
}

template <typename F>
void over_the_envelope(F&& f) {
  for (double speed = 10; speed < 440; speed += 7) {
    const double t_max = std::min(1400.0, 160000.0 / speed);
    for (double u = 0.05; u <= 1.0; u += 0.05) {
      for (double soc : {0.35, 0.7, 0.93}) f(-u * t_max, speed, 0.9 - 0.1 * u, soc);
    }
  }
}
}  // namespace

// Over the regen envelope at three SoCs: the integer rescales give the rule's network at the
// Fixed inputs within 0.1 W (an input step of the network is worth 10-60 W: one flipped step
// would show), with no saturation.
TEST(FixedQuantMlp, IsTheRulesNetworkAtItsInputs) {
  int points = 0;
  double worst = 0.0;
  over_the_envelope([&](double torque_Nm, double speed, double efficiency, double soc) {
    const FixedNet::Input x{ModelFixed(torque_Nm / FixedUnits::kTorque_Nm), ModelFixed(speed), ModelFixed(efficiency),
                            ModelFixed(soc)};
    std::uint32_t sat = 0;
    const double fixed_W = kFixedNet.predict(x, sat)[0].to_double() * FixedUnits::kPower_W;
    ASSERT_EQ(sat, 0u);
    const double err = std::abs(fixed_W - ideal_W(x));
    worst = std::max(worst, err);
    EXPECT_LE(err, 0.1) << "speed " << speed << " torque " << torque_Nm;
    ++points;
  });
  std::printf("[ figures  ] fixed int16 network vs the rule in double at its inputs: %d points, max |dP| %.4f W\n",
              points, worst);
}

// Against the float-boundary kernel at the SI point: the Fixed inputs' own rounding (2^-18 of a
// unit: 3.8e-6 of the machine efficiency, near a fifth of its input step) flips an input step at
// some points; what that costs, stated, and bounded by 100 W (0.2 A at the pack).
TEST(FixedQuantMlp, NearTheFloatBoundaryKernel) {
  int points = 0, over_2W = 0;
  double worst = 0.0;
  over_the_envelope([&](double torque_Nm, double speed, double efficiency, double soc) {
    const FixedNet::Input x{ModelFixed(torque_Nm / FixedUnits::kTorque_Nm), ModelFixed(speed), ModelFixed(efficiency),
                            ModelFixed(soc)};
    const double fixed_W = kFixedNet.predict(x)[0].to_double() * FixedUnits::kPower_W;
    const double float_W =
        nn::kBundledRegenInt16.predict({float(torque_Nm), float(speed), float(efficiency), float(soc)})[0];
    const double err = std::abs(fixed_W - float_W);
    worst = std::max(worst, err);
    over_2W += err > 2.0;
    EXPECT_LE(err, 100.0);
    ++points;
  });
  std::printf("[ figures  ] fixed vs float-boundary int16 network: %d points, max |dP| %.1f W, %d over 2 W\n", points,
              worst, over_2W);
}

// An input beyond the network's activation range is clamped and counted, as in QuantMlp.
TEST(FixedQuantMlp, AnInputBeyondItsRangeSaturatesAndCounts) {
  const FixedNet::Input huge{ModelFixed(-8000.0), ModelFixed(100.0), ModelFixed(0.9), ModelFixed(0.7)};
  std::uint32_t sat = 0;
  const ModelFixed p = kFixedNet.predict(huge, sat)[0];
  EXPECT_GE(sat, 1u);
  EXPECT_TRUE(std::isfinite(p.to_double()));
}
