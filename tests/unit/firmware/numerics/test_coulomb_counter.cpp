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

// A measured current is counted exactly (issue 16, the soak): every raw value of the DBC's
// current signals (0.05 A a bit, offset -1600 A) as the generated decoder gives it in float,
// over a 10 ms tick as the app gives it (10000 us / 1e6f), is (raw - 32000) x 500 uAs. The
// plain float current x dt x 1e6 (add()) is 1 uAs off for 16,689 of the 64,256 raw values.
TEST(CoulombCounter, MeasuredCurrentIsCountedExactly) {
  const float dt = static_cast<float>(10000) / 1e6f;
  int plain_off = 0;
  for (int raw = 0; raw <= 64255; ++raw) {
    const float current_A = static_cast<float>(raw) * 0.05f + -1600.0f;
    const std::int64_t exact = static_cast<std::int64_t>(raw - 32000) * 500;
    ASSERT_EQ(CoulombCounter<float>::measured_counts(current_A, dt), exact) << "raw " << raw;
    ASSERT_EQ(CoulombCounter<double>::measured_counts(static_cast<double>(current_A), 0.01), exact) << "raw " << raw;
    const float v = current_A * dt * 1e6f;
    if (static_cast<std::int64_t>(v < 0 ? v - 0.5f : v + 0.5f) != exact) ++plain_off;
  }
  EXPECT_GT(plain_off, 10000);  // why measured_counts exists
  // Other ticks: the first (0), a late one, one not a multiple of 20 us (rounded once).
  EXPECT_EQ(CoulombCounter<float>::measured_counts(100.0f, 0.0f), 0);
  EXPECT_EQ(CoulombCounter<float>::measured_counts(100.05f, 0.013f), 1300650);
  EXPECT_EQ(CoulombCounter<float>::measured_counts(-0.05f, 0.000011f), -1);   // -0.55 uAs
  EXPECT_EQ(CoulombCounter<float>::measured_counts(0.05f, 0.000009f), 0);     // 0.45 uAs
  // A current between steps (the model's) goes to the nearest step; NaN counts nothing;
  // huge values saturate like add().
  EXPECT_EQ(CoulombCounter<float>::measured_counts(10.02f, 0.01f), 100000);
  EXPECT_EQ(CoulombCounter<float>::measured_counts(std::nanf(""), 0.01f), 0);
  EXPECT_EQ(CoulombCounter<float>::measured_counts(1.0f, std::nanf("")), 0);
  EXPECT_EQ(CoulombCounter<float>::measured_counts(1e30f, 1.0f), 2000000000);
  EXPECT_EQ(CoulombCounter<float>::measured_counts(-1e30f, 1e30f), -2000000000);
  // add_measured lowers the SoC by exactly that.
  CoulombCounter<float> c(3600.0, 0.5);
  const std::int64_t before = c.counts();
  c.add_measured(100.05f, 0.01f);
  EXPECT_EQ(before - c.counts(), 1000500);
}
