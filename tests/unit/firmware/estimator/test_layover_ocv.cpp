// LayoverOcv on its own: a quasi-rest's block means, the extrapolation of an exponential
// relaxation (Aitken), the shortest quasi-rest that gives a point, and what resets it. The
// relaxation is a geometric series made by hand (no libm): x_k = x_inf + A q^k, one sample a
// second, q per second.
#include "firmware/estimator/layover_ocv.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace busrange::estimator {
namespace {

constexpr double kCycle = 1.0;  // PackMeter_Measure's

// `seconds` of quiet ticks (10 ms), a pack-meter sample every second with x_k = x_inf + a q^k;
// `k` carries the sample index over calls.
void relax(LayoverOcv<double>& l, int seconds, double x_inf, double a, double q, int& k) {
  for (int s = 0; s < seconds; ++s) {
    double qk = 1.0;
    for (int j = 0; j < k; ++j) qk *= q;
    for (int t = 0; t < 100; ++t) {
      l.add_time(0.01);
      if (t == 50) l.add_sample(x_inf + a * qk);
    }
    ++k;
  }
}

// A relaxation with a time constant of ~100 s (q = 0.99 a second) seen for 5 min: the last
// block's mean is still 0.2 pp from the end value; the point is the end value, and its
// relaxation error is what was extrapolated.
TEST(LayoverOcv, ExtrapolatesAnExponentialRelaxation) {
  LayoverOcv<double> l(LayoverConfig{}, kCycle);
  int k = 0;
  relax(l, 305, 0.004, -0.02, 0.99, k);  // five whole blocks of 60 samples
  EXPECT_EQ(l.blocks(), 5);
  const LayoverPoint<double> p = l.finish();  // the bus drives off
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.offset, 0.004, 1e-9);
  // The last block (samples 240-299) is about -0.02 x 0.99^270 = -0.13 pp from the end.
  double last = 0, qk = 1.0;
  for (int j = 0; j < 300; ++j, qk *= 0.99) {
    if (j >= 240) last += (0.004 - 0.02 * qk) / 60.0;
  }
  EXPECT_GT(std::abs(last - 0.004), 1e-3);
  EXPECT_NEAR(p.relax_sigma, std::abs(0.004 - last), 1e-9);
  EXPECT_DOUBLE_EQ(p.current_A, LayoverConfig{}.current_A);  // the quasi-rest's bound
}

// No decay to extrapolate (a flat, noisy offset: the block means go up and down): the point
// is the last block's mean, and its relaxation error the last step between blocks.
TEST(LayoverOcv, NotAnExponentialIsNotExtrapolated) {
  LayoverOcv<double> l(LayoverConfig{}, kCycle);
  const double means[] = {0.010, 0.012, 0.011};
  for (double m : means) {
    for (int s = 0; s < 60; ++s) {
      for (int t = 0; t < 100; ++t) {
        l.add_time(0.01);
        if (t == 50) l.add_sample(m);
      }
    }
  }
  const LayoverPoint<double> p = l.finish();
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.offset, 0.011, 1e-12);
  EXPECT_NEAR(p.relax_sigma, 0.001, 1e-12);
}

// layover.time_s (180 s): a stop of 170 s gives nothing, one of 180 s a point.
TEST(LayoverOcv, OnlyALongEnoughQuasiRestGivesAPoint) {
  LayoverOcv<double> l(LayoverConfig{}, kCycle);
  int k = 0;
  relax(l, 170, 0.0, 0.01, 0.95, k);
  EXPECT_FALSE(l.finish().valid);
  EXPECT_EQ(l.blocks(), 0);
  EXPECT_FALSE(l.active());
  k = 0;
  relax(l, 181, 0.0, 0.01, 0.95, k);
  EXPECT_TRUE(l.finish().valid);
}

// The pack meter gone for longer than a block (a minute) starts the quasi-rest again; a
// shorter gap only makes that block longer.
TEST(LayoverOcv, APackMeterGapLongerThanABlockStartsAgain) {
  LayoverOcv<double> l(LayoverConfig{}, kCycle);
  int k = 0;
  relax(l, 125, 0.0, 0.01, 0.95, k);
  EXPECT_EQ(l.blocks(), 2);
  for (int t = 0; t < 5000; ++t) l.add_time(0.01);  // 50 s quiet, no sample
  relax(l, 60, 0.0, 0.01, 0.95, k);
  EXPECT_EQ(l.blocks(), 3);
  for (int t = 0; t < 6100; ++t) l.add_time(0.01);  // 61 s without a sample
  EXPECT_FALSE(l.finish().valid);
  EXPECT_EQ(l.blocks(), 0);
}

}  // namespace
}  // namespace busrange::estimator
