// ResistanceLearner on its own: steps of a known resistance at the pack meter's samples, the
// OCV's move between two samples taken out, samples without a sign skipped, steps out of the
// bounds refused, the datasheet's R0 until enough steps. Noise is a fixed pattern (no <random>).
#include "firmware/estimator/resistance_learner.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {
namespace {

constexpr double kDatasheet = 1.5e-3;
const double kCapacityAs = kXcelsiorCharge40.capacity_As();

// A pack of resistance r: one pack-meter sample a second (ticks of 10 ms between), current
// i_k, V = OCV(SoC) - r i + noise (+-20 mV in a fixed pattern), SoC counted down.
struct Pack {
  double r = kDatasheet;
  double soc = 0.6;
  int k = 0;
  void sample(ResistanceLearner<double>& l, double current_A, double battery_sign_A = 0.0) {
    for (int t = 0; t < 100; ++t) soc -= current_A * 0.01 / kCapacityAs;
    static constexpr double kNoise[7] = {0.02, -0.01, 0.0, -0.02, 0.01, 0.015, -0.015};
    const double v = kXcelsiorCharge40.pack_ocv_V(soc) - r * current_A + kNoise[k++ % 7];
    l.sample(v, std::abs(current_A), battery_sign_A != 0.0 ? battery_sign_A : current_A, kXcelsiorCharge40.pack_ocv_V(soc));
  }
};

// 60 samples alternating 40 A and 290 A (a bus pulling away from stops): 59 steps of 250 A.
// A pack at 2.2x the datasheet's R0 is found within 2 %, with an error that covers it.
TEST(ResistanceLearner, FitsTheStepsOfAKnownResistance) {
  ResistanceLearner<double> l(kDatasheet, ResistanceConfig{});
  Pack p;
  p.r = 2.2 * kDatasheet;
  for (int s = 0; s < 60; ++s) p.sample(l, s % 2 == 0 ? 40.0 : 290.0);
  ASSERT_TRUE(l.learnt());
  EXPECT_EQ(l.steps(), 59);
  EXPECT_NEAR(l.r0_ohm(), p.r, 0.02 * p.r);
  EXPECT_GT(l.sigma_ohm(), 0.0);
  EXPECT_LT(l.sigma_ohm(), 0.05 * p.r);
  EXPECT_LT(std::abs(l.r0_ohm() - p.r), 4 * l.sigma_ohm());
}

// Only steps up (100 A -> 300 A, then the meter stale: no pair across the gap). Between the two samples
// of a step the OCV falls by 300 A x 1 s of charge (11 mV at SoC 0.6): without taking it out the
// fit would read 4 % high.
TEST(ResistanceLearner, TheOcvMoveBetweenTwoSamplesIsTakenOut) {
  ResistanceLearner<double> l(kDatasheet, ResistanceConfig{});
  Pack p;
  for (int s = 0; s < 40; ++s) {
    p.sample(l, 100.0);
    p.sample(l, 300.0);
    l.break_pair();  // the estimator: the meter stale
  }
  ASSERT_TRUE(l.learnt());
  EXPECT_EQ(l.steps(), 40);
  EXPECT_NEAR(l.r0_ohm(), kDatasheet, 0.01 * kDatasheet);
}

// A sample whose BMS current is below resistance.sign_current_A (30 A) has no sign: no step to
// or from it. A step whose R is beyond the bounds (a sign misread: the BMS says regen while the
// meter's magnitude is a discharge's) is refused. Until min_steps nothing is learnt.
TEST(ResistanceLearner, NoSignNoStepAndAbsurdStepsAreRefused) {
  ResistanceLearner<double> l(kDatasheet, ResistanceConfig{});
  Pack p;
  p.r = 3e-3;
  for (int s = 0; s < 31; ++s) p.sample(l, s % 2 == 0 ? 10.0 : 200.0);  // 10 A: no sign (first and last)
  EXPECT_EQ(l.steps(), 0);
  for (int s = 0; s < 10; ++s) p.sample(l, s % 2 == 0 ? 40.0 : 240.0, s % 2 == 0 ? 40.0 : -240.0);
  EXPECT_EQ(l.steps(), 0);
  EXPECT_GT(l.refused(), 0);
  for (int s = 0; s < 19; ++s) p.sample(l, s % 2 == 0 ? 40.0 : 240.0);
  EXPECT_FALSE(l.learnt());  // 18 steps (the first sample pairs with the last refused one's)
  EXPECT_DOUBLE_EQ(l.r0_ohm(), 0.0);
  EXPECT_DOUBLE_EQ(l.sigma_ohm(), 0.0);
  p.sample(l, 240.0);
  p.sample(l, 40.0);
  EXPECT_TRUE(l.learnt());
  EXPECT_NEAR(l.r0_ohm(), 3e-3, 0.05 * 3e-3);
}

}  // namespace
}  // namespace busrange::estimator
