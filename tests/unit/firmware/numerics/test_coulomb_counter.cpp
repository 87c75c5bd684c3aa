// Eq. 18 in an integer accumulator.
#include "firmware/numerics/coulomb_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>

using busrange::numerics::CoulombCounter;

TEST(CoulombCounter, OneAmpHourLowersSocByOneOverCapacity) {
  CoulombCounter<double> c(841.13 * 3600.0, 0.8);
  for (int i = 0; i < 3600; ++i) c.add(100.0, 0.01);  // 100 A for 36 s = 1 Ah
  EXPECT_NEAR(c.soc(), 0.8 - 1.0 / 841.13, 1e-9);
}

TEST(CoulombCounter, FloatDoesNotDriftOverADay) {
  // One day of 10 ms steps (8.64e6) at 10 A: 864000 A*s out of 841.13 Ah.
  const float capacity_As = 841.13f * 3600.0f;
  const double expected = 1.0 - 864000.0 / (841.13 * 3600.0);  // 0.714666
  CoulombCounter<float> c(capacity_As, 1.0);
  float naive = 1.0f;  // what a float SoC integrator does
  for (int i = 0; i < 8640000; ++i) {
    c.add(10.0f, 0.01f);
    naive -= 10.0f * 0.01f / capacity_As;
  }
  EXPECT_NEAR(c.soc(), expected, 1e-6);
  EXPECT_GT(std::abs(double(naive) - expected), 1e-2);  // why the counter exists
}

TEST(CoulombCounter, ClampsToZeroAndOneAndFlags) {
  CoulombCounter<double> c(3600.0, 0.001);  // 1 Ah pack
  EXPECT_TRUE(c.add(1000.0, 1.0));
  EXPECT_DOUBLE_EQ(c.soc(), 0.0);
  // Charging: each step is limited to 2000 A*s (int32 of uA*s), so it takes three.
  EXPECT_FALSE(c.add(-1500.0, 1.0));
  EXPECT_FALSE(c.add(-1500.0, 1.0));
  EXPECT_TRUE(c.add(-1500.0, 1.0));
  EXPECT_DOUBLE_EQ(c.soc(), 1.0);
  EXPECT_FALSE(c.add(std::nan(""), 1.0));  // NaN counts nothing
  EXPECT_DOUBLE_EQ(c.soc(), 1.0);
}
