// The least-squares slope of the last samples: by hand, centred on the middle sample,
// over uneven intervals, and restarted.
#include "firmware/numerics/sample_window.hpp"

#include <gtest/gtest.h>

using busrange::numerics::SampleWindow;

TEST(SampleWindow, SlopeOfALineIsItsSlopeOverUnevenIntervals) {
  SampleWindow<double, 7> w;
  // v = 12 - 0.8 t at t = 0, 0.1, 0.25, 0.3, 0.4, 0.52, 0.6
  const double t[7] = {0.0, 0.1, 0.25, 0.3, 0.4, 0.52, 0.6};
  for (int i = 0; i < 7; ++i) w.push(12.0 - 0.8 * t[i], i == 0 ? 0.0 : t[i] - t[i - 1]);
  ASSERT_TRUE(w.full());
  EXPECT_NEAR(w.slope(), -0.8, 1e-12);
  EXPECT_DOUBLE_EQ(w.middle(), 12.0 - 0.8 * 0.3);  // the centre sample
  EXPECT_NEAR(w.middle_age_s(), 0.3, 1e-12);
}

TEST(SampleWindow, LeastSquaresByHand) {
  // Three samples 1 s apart: v = 0, 2, 1. t_mean 0, v_mean 1; sxy = (-1)(-1) + 0 + (1)(0) = 1,
  // sxx = 2: slope 0.5 (a backward difference would say -1).
  SampleWindow<double, 3> w;
  w.push(0.0, 0.0);
  w.push(2.0, 1.0);
  w.push(1.0, 1.0);
  EXPECT_DOUBLE_EQ(w.slope(), 0.5);
  EXPECT_DOUBLE_EQ(w.middle(), 2.0);
}

TEST(SampleWindow, SlidesAndKeepsTheLastSamples) {
  SampleWindow<double, 7> w(5);
  EXPECT_EQ(w.size(), 5u);
  for (int i = 0; i < 9; ++i) w.push(i < 5 ? 0.0 : 1.0 * (i - 4), 0.1);  // a ramp starts at i = 5
  // The last five: 0 (i=4), 1, 2, 3, 4 at 0.1 s: slope 10 m/s per s.
  EXPECT_NEAR(w.slope(), 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(w.newest(), 4.0);
}

TEST(SampleWindow, PartialAndClearedWindows) {
  SampleWindow<float, 7> w;
  EXPECT_EQ(w.slope(), 0.0f);
  w.push(5.0f, 0.0f);
  EXPECT_EQ(w.slope(), 0.0f);  // one sample has no slope
  w.push(4.0f, 0.5f);
  EXPECT_FLOAT_EQ(w.slope(), -2.0f);
  EXPECT_FALSE(w.full());
  w.clear();
  EXPECT_EQ(w.count(), 0u);
}
