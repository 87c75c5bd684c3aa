// CapacityLearner on its own: dQ / dSoC between anchors, the gain, the bounds, small swings.
#include "firmware/estimator/capacity_learner.hpp"

#include <gtest/gtest.h>

namespace busrange::estimator {
namespace {

constexpr double kNominalAs = 841.13 * 3600.0;

// Anchors at SoC 0.9 and 0.5 with 0.4 x 0.9 x nominal counted between: measured 90 %; the
// estimate moves gain 0.3 of the way: 1 - 0.3 x 0.1 = 0.97 of nominal.
TEST(CapacityLearner, MovesTheGainOfTheWayToTheMeasurement) {
  const CapacityConfig c;
  CapacityLearner<double> l(kNominalAs, c);
  EXPECT_FALSE(l.at_anchor(0.9));  // the first anchor: nothing to compare with
  const double charge = 0.4 * 0.9 * kNominalAs;
  for (int k = 0; k < 1000; ++k) l.add_charge(charge / 1000.0, 1.0);
  EXPECT_TRUE(l.at_anchor(0.5));
  EXPECT_NEAR(l.capacity_As() / kNominalAs, 1.0 - c.gain * 0.1, 1e-6);
  EXPECT_NEAR(l.soh(), 1.0 - c.gain * 0.1, 1e-6);
  EXPECT_EQ(l.charge_since_anchor_counts(), 0);
  EXPECT_DOUBLE_EQ(l.anchor_soc(), 0.5);
}

TEST(CapacityLearner, SmallSwingsDoNotCount) {
  CapacityLearner<float> l(kNominalAs, CapacityConfig{});
  EXPECT_FALSE(l.at_anchor(0.9f));
  l.add_charge(1000.0f, 100.0f);
  EXPECT_FALSE(l.at_anchor(0.75f));  // 0.15 < min_delta_soc 0.2
  EXPECT_FLOAT_EQ(l.capacity_As(), static_cast<float>(kNominalAs));
}

// A measurement beyond the bounds is clamped first, and so is the estimate: a pack that
// seems to hold 3x nominal moves the estimate at most to capacity.max.
TEST(CapacityLearner, BoundedToItsRange) {
  CapacityConfig c;
  c.gain = 1.0;
  CapacityLearner<double> l(kNominalAs, c);
  EXPECT_FALSE(l.at_anchor(0.9));
  for (int k = 0; k < 10000; ++k) l.add_charge(3.0 * 0.4 * kNominalAs / 10000.0, 1.0);
  EXPECT_TRUE(l.at_anchor(0.5));
  EXPECT_NEAR(l.capacity_As(), c.max * kNominalAs, 1.0);
  l.restore(0.1 * kNominalAs, 0, -1.0);  // a record out of range is clamped too
  EXPECT_NEAR(l.capacity_As(), c.min * kNominalAs, 1.0);
}

}  // namespace
}  // namespace busrange::estimator
