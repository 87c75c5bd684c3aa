// CapacityLearner on its own: dQ / dSoC between anchors weighted by their errors (a scalar
// Kalman filter), the sign check that drops a window with an unseen charge, the bounds.
#include "firmware/estimator/capacity_learner.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace busrange::estimator {
namespace {

constexpr double kNominalAs = 841.13 * 3600.0;

// About charge_As in 1000 s; returns what is counted: a measured current is counted in
// whole 0.05 A steps (CoulombCounter::measured_counts).
template <typename T>
double count(CapacityLearner<T>& l, double charge_As) {
  const double current_A = std::round(charge_As / 1000.0 / 0.05) * 0.05;
  for (int k = 0; k < 1000; ++k) l.add_charge(static_cast<T>(current_A), T(1));
  return current_A * 1000.0;
}

// Anchors at 0.9 and 0.5 (sigma 0.005 each) with 0.4 x 0.9 x nominal counted: measured 0.90.
// The gain is P / (P + R) with P = prior^2 and R = (2 x 0.005^2) / 0.4^2 + (drift / dQ)^2.
TEST(CapacityLearner, WeighsTheMeasurementByItsVariance) {
  const CapacityConfig c;
  const SocConfig s;
  CapacityLearner<double> l(kNominalAs, c, s);
  EXPECT_FALSE(l.at_anchor({0.9, 0.005}));  // the first anchor: nothing to compare with
  const double charge = count(l, 0.4 * 0.9 * kNominalAs);
  const double measured = charge / kNominalAs / 0.4;  // 0.9 within a 0.05 A step
  const double drift = (s.current_sensor_offset_A * 1000.0 + s.current_sensor_gain * charge) / kNominalAs;
  const double dq = charge / kNominalAs;
  const double r = 2 * 0.005 * 0.005 / (0.4 * 0.4) + (drift / dq) * (drift / dq);
  const double p = c.prior_sigma * c.prior_sigma;
  const double k = p / (p + r);
  EXPECT_TRUE(l.at_anchor({0.5, 0.005}));
  EXPECT_NEAR(l.soh(), 1.0 + k * (measured - 1.0), 1e-9);
  EXPECT_NEAR(l.variance(), (1 - k) * p + c.ageing_sigma * c.ageing_sigma, 1e-9 * p);
  EXPECT_GT(k, 0.9);  // a clean 40 % window outweighs an unknown pack
  EXPECT_EQ(l.charge_since_anchor_counts(), 0);
  EXPECT_DOUBLE_EQ(l.anchor().soc, 0.5);
}

// A noisy pair (OCV points on the flat top of the curve, 2 pp each) moves the estimate much
// less than a clean one: the weights differ.
TEST(CapacityLearner, ANoisyPairMovesItLess) {
  CapacityLearner<double> clean(kNominalAs, CapacityConfig{}, SocConfig{});
  CapacityLearner<double> noisy(kNominalAs, CapacityConfig{}, SocConfig{});
  for (auto* l : {&clean, &noisy}) {
    l->at_anchor({0.95, l == &clean ? 0.002 : 0.02});
    count(*l, 0.3 * 0.9 * kNominalAs);
    l->at_anchor({0.65, l == &clean ? 0.002 : 0.02});
  }
  EXPECT_LT(std::abs(clean.soh() - 0.9), 0.005);
  EXPECT_GT(std::abs(noisy.soh() - 0.9), 3 * std::abs(clean.soh() - 0.9));
}

// A depot charge counted by the ECU (awake while charging): charge < 0 and SoC rising.
TEST(CapacityLearner, LearnsFromACountedCharge) {
  CapacityLearner<double> l(kNominalAs, CapacityConfig{}, SocConfig{});
  l.at_anchor({0.30, 0.004});
  count(l, -0.65 * 0.85 * kNominalAs);
  EXPECT_TRUE(l.at_anchor({0.95, 0.012}));
  EXPECT_NEAR(l.soh(), 0.85, 0.01);
}

// The capacity bug of issue 11: the pack charged while the ECU was off. The window from an
// anchor at 0.30 saw a day's discharge (dQ > 0), the next anchor is at 0.95 (dSoC < 0): the
// old learner divided one by the other, clamped the negative result to capacity.min and did
// it again every such day. Now the window is dropped and the estimate is untouched.
TEST(CapacityLearner, AChargeItDidNotSeeIsDroppedNotClamped) {
  CapacityLearner<double> l(kNominalAs, CapacityConfig{}, SocConfig{});
  l.at_anchor({0.30, 0.004});
  count(l, 0.25 * kNominalAs);  // driving on after the anchor, then charged while off
  EXPECT_FALSE(l.at_anchor({0.95, 0.012}));
  EXPECT_DOUBLE_EQ(l.soh(), 1.0);
  EXPECT_EQ(l.rejected(), 1u);
  for (int day = 0; day < 5; ++day) {  // and it never compounds
    count(l, 0.6 * kNominalAs);
    l.at_anchor({0.95, 0.012});
  }
  EXPECT_DOUBLE_EQ(l.soh(), 1.0);
}

TEST(CapacityLearner, SmallSwingsDoNotCount) {
  CapacityLearner<float> l(kNominalAs, CapacityConfig{}, SocConfig{});
  EXPECT_FALSE(l.at_anchor({0.9f, 0.005f}));
  l.add_charge(1000.0f, 100.0f);
  EXPECT_FALSE(l.at_anchor({0.75f, 0.005f}));  // 0.15 < min_delta_soc 0.2
  EXPECT_FLOAT_EQ(l.capacity_As(), static_cast<float>(kNominalAs));
  EXPECT_EQ(l.rejected(), 0u);
}

// A measurement beyond the bounds is refused (not clamped in); a record out of range is
// clamped to the bounds.
TEST(CapacityLearner, AbsurdMeasurementsAreRefused) {
  const CapacityConfig c;
  CapacityLearner<double> l(kNominalAs, c, SocConfig{});
  EXPECT_FALSE(l.at_anchor({0.9, 0.005}));
  count(l, 3.0 * 0.4 * kNominalAs);
  EXPECT_FALSE(l.at_anchor({0.5, 0.005}));
  EXPECT_DOUBLE_EQ(l.soh(), 1.0);
  l.restore(0.1 * kNominalAs, 0.01, 0, 0, {});  // a record out of range is clamped
  EXPECT_NEAR(l.capacity_As(), c.min * kNominalAs, 1.0);
  EXPECT_DOUBLE_EQ(l.variance(), 0.01);
}

// Partial windows: a day of layovers 5 pp apart (the morning's key-on OCV at 0.95, then points
// down to 0.30), a pack of 0.85 x nominal. No window between two layovers reaches
// min_delta_soc (0.2), so closing the window at each point would learn nothing; the window from
// the morning's anchor to the point with the least variance (the last, at 0.30) is held as
// pending, goes in at the end of the drive, and its point becomes the anchor.
TEST(CapacityLearner, LayoverPointsHoldOnePartialWindowUntilTheEndOfTheDrive) {
  const CapacityConfig c;
  const SocConfig s;
  CapacityLearner<double> l(kNominalAs, c, s);
  l.at_anchor({0.95, 0.012});
  double counted = 0;
  for (int i = 1; i <= 13; ++i) {
    counted += count(l, 0.05 * 0.85 * kNominalAs);
    l.at_point({0.95 - 0.05 * i, 0.004});
    EXPECT_DOUBLE_EQ(l.soh(), 1.0);  // nothing moves before the end of the drive
    if (i <= 3) {
      EXPECT_FALSE(l.has_pending());  // within 0.2 of the anchor
    }
    if (i >= 5) {
      EXPECT_TRUE(l.has_pending());
    }
  }
  const double after = count(l, 0.01 * 0.85 * kNominalAs);  // the run back to the depot
  EXPECT_DOUBLE_EQ(l.anchor().soc, 0.95);
  ASSERT_TRUE(l.commit_pending());
  // The window 0.95 -> 0.30: measured = counted / 0.65, R = (0.012^2 + 0.004^2) / 0.65^2 + drift^2.
  const double measured = counted / kNominalAs / 0.65;
  const double drift = (s.current_sensor_offset_A * 13000.0 + s.current_sensor_gain * counted) / kNominalAs;
  const double dq = counted / kNominalAs;
  const double r = (0.012 * 0.012 + 0.004 * 0.004) / (0.65 * 0.65) + (drift / dq) * (drift / dq);
  const double p = c.prior_sigma * c.prior_sigma;
  EXPECT_NEAR(l.soh(), 1.0 + p / (p + r) * (measured - 1.0), 1e-9);
  EXPECT_NEAR(l.soh(), 0.85, 0.01);
  EXPECT_DOUBLE_EQ(l.anchor().soc, 0.30);
  EXPECT_NEAR(static_cast<double>(l.charge_since_anchor_counts()) * 1e-6, after, 1e-3);
  EXPECT_FALSE(l.commit_pending());
  EXPECT_EQ(l.updates(), 1u);
}

// The pending window goes in before the next anchor (a rest, the charge's start), which then
// opens a window of its own from the pending point; a broken window loses it; a point with no
// anchor opens the window.
TEST(CapacityLearner, APendingWindowBeforeTheNextAnchorAndNoneAfterABreak) {
  CapacityLearner<double> l(kNominalAs, CapacityConfig{}, SocConfig{});
  l.at_point({0.9, 0.004});  // no anchor yet: this one opens the window
  EXPECT_FALSE(l.has_pending());
  EXPECT_DOUBLE_EQ(l.anchor().soc, 0.9);
  count(l, 0.4 * 0.9 * kNominalAs);
  l.at_point({0.5, 0.004});
  ASSERT_TRUE(l.has_pending());
  count(l, 0.02 * 0.9 * kNominalAs);
  EXPECT_TRUE(l.at_anchor({0.48, 0.004}));  // the pending window, then 0.50 -> 0.48 (too small)
  EXPECT_NEAR(l.soh(), 0.9, 0.01);
  EXPECT_EQ(l.updates(), 1u);
  EXPECT_DOUBLE_EQ(l.anchor().soc, 0.48);
  count(l, 0.3 * 0.9 * kNominalAs);
  l.at_point({0.18, 0.004});
  ASSERT_TRUE(l.has_pending());
  l.drop_window();  // charged while the ECU was off
  EXPECT_FALSE(l.has_pending());
  EXPECT_FALSE(l.commit_pending());
  EXPECT_EQ(l.updates(), 1u);
}

}  // namespace
}  // namespace busrange::estimator
