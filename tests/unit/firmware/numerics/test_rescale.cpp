// AffineRescale: round(x a + b) in integers, against the same in long double.
#include "firmware/numerics/rescale.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <algorithm>
#include <cstdlib>
#include <random>

using namespace busrange::numerics;

TEST(WideMultiplier, HoldsTheFactorToItsBits) {
  for (double f : {1.0, 3.0e-7, 0.7071, 12345.678, -0.25, 1.0 / 3.0}) {
    const WideMultiplier m = wide_multiplier_of(f, 30);
    ASSERT_NE(m.multiplier, 0) << f;
    EXPECT_GE(std::llabs(m.multiplier), std::int64_t{1} << 29) << f;
    EXPECT_LT(std::llabs(m.multiplier), std::int64_t{1} << 30) << f;
    EXPECT_NEAR(std::ldexp(double(m.multiplier), -m.shift) / f, 1.0, 1.0 / (1 << 29)) << f;
  }
  EXPECT_EQ(wide_multiplier_of(0.0, 16).multiplier, 0);
  EXPECT_EQ(wide_multiplier_of(std::nan(""), 16).multiplier, 0);
  EXPECT_EQ(wide_multiplier_of(1.0e6, 16).multiplier, 0);  // needs a left shift: not held
}

// Over random factors, offsets and inputs of 8 to 32 bits: the integer result is the real
// round(x a + b), except where x a + b is within its resolution ((|x| + 1) 2^-(k+1)) of a half.
TEST(AffineRescale, IsRoundOfTheAffineMap) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int checked = 0, near_half = 0;
  for (int x_bits : {8, 16, 24, 32}) {
    std::uniform_real_distribution<double> log_a(-12.0, 24.0 - x_bits);  // |x a| < 2^24
    std::uniform_int_distribution<std::int64_t> xs(-(std::int64_t{1} << x_bits) + 1, (std::int64_t{1} << x_bits) - 1);
    for (int n = 0; n < 500; ++n) {
      const double a = std::exp2(log_a(rng)) * (unit(rng) < 0 ? -1.0 : 1.0);
      const double b = unit(rng) * 1e6;
      const AffineRescale r(a, b, x_bits);
      ASSERT_TRUE(r.valid()) << a << " " << b;
      for (int i = 0; i < 20; ++i) {
        const std::int64_t x = i == 0 ? xs.max() : (i == 1 ? xs.min() : xs(rng));
        const long double exact = static_cast<long double>(x) * a + b;
        const long double frac = exact - std::floor(exact);
        const long double tolerance = (std::fabs(static_cast<long double>(x)) + 1.0L) * std::ldexp(1.0L, -(r.shift() + 1)) + 1e-12L;
        if (std::fabs(frac - 0.5L) < tolerance) {
          ++near_half;
          EXPECT_LE(std::fabs(static_cast<long double>(r(x)) - exact), 0.5L + tolerance);
          continue;
        }
        EXPECT_EQ(r(x), static_cast<std::int64_t>(std::llround(exact))) << "a " << a << " b " << b << " x " << x;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 39000);
  EXPECT_LT(near_half, 100);
}

TEST(AffineRescale, RefusesWhatItCannotHold) {
  EXPECT_FALSE(AffineRescale(0.0, 1.0, 16).valid());
  EXPECT_FALSE(AffineRescale(1.0e17, 0.0, 16).valid());  // a needs a left shift
  EXPECT_FALSE(AffineRescale(1.0e-6, 1.0e30, 16).valid());  // b beyond 2^61 at the product's scale
  EXPECT_FALSE(AffineRescale(1.0, 0.0, 41).valid());  // an input too wide
  EXPECT_FALSE(AffineRescale(1.0e-30, 0.0, 16).valid());  // a below 2^-62 with 24 bits
  EXPECT_FALSE(AffineRescale().valid());
}
