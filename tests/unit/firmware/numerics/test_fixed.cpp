// Fixed<F>: rounding to nearest on every narrowing, saturation counted, division without a
// 64-bit divide, sqrt by Newton. Expected values are worked out by hand in the comments
// (Q16.16: one = 65536 raw) or checked against exact integer arithmetic in Int128.
#include "firmware/numerics/fixed.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>

namespace {

using busrange::numerics::Fixed;
using busrange::numerics::fixed_saturations;
using busrange::numerics::Reciprocal;
using busrange::numerics::reset_fixed_saturations;
using Q16 = Fixed<16>;

constexpr std::int32_t kMax = 2147483647;
__extension__ typedef __int128 Int128;  // exact products of the reference (GCC, Clang)

// round(n / d), ties away from zero, exactly (the reference the tests trust).
std::int64_t round_div(Int128 n, Int128 d) {
  const bool negative = (n < 0) != (d < 0);
  const Int128 an = n < 0 ? -n : n;
  const Int128 ad = d < 0 ? -d : d;
  const Int128 q = (2 * an + ad) / (2 * ad);
  return static_cast<std::int64_t>(negative ? -q : q);
}

class FixedTest : public ::testing::Test {
 protected:
  void SetUp() override { reset_fixed_saturations(); }
};

TEST_F(FixedTest, FromDoubleRoundsToNearestTiesAwayFromZero) {
  EXPECT_EQ(Q16(1.5).raw(), 98304);                // 1.5 x 65536, exact
  EXPECT_EQ(Q16(0.5 / 65536).raw(), 1);            // half a step: away from zero
  EXPECT_EQ(Q16(-0.5 / 65536).raw(), -1);          // truncation would give 0
  EXPECT_EQ(Q16(0.49 / 65536).raw(), 0);
  EXPECT_EQ(Q16(-1.5 / 65536).raw(), -2);          // floor(x + 1/2) would give -1
  EXPECT_EQ(Q16(-1.25 / 65536).raw(), -1);         // floor would give -2
  EXPECT_EQ(Q16(1.75 / 65536).raw(), 2);           // truncation would give 1
  EXPECT_EQ(Q16(0.1).raw(), 6554);                 // 6553.6
  EXPECT_EQ(Q16(-0.1).raw(), -6554);
  EXPECT_EQ(Q16(3).raw(), 3 * 65536);
  EXPECT_EQ(Q16(-32767).raw(), -32767 * 65536);
  EXPECT_EQ(fixed_saturations(), 0u);
}

// The product's shift by 16 bits is the narrowing: x.25, x.5 and x.75 of a raw step, both
// signs, tell round to nearest from truncation, from floor and from floor(x + 1/2).
TEST_F(FixedTest, ProductRoundsToNearestTiesAwayFromZero) {
  const Q16 quarter(0.25);  // raw 16384
  const Q16 half(0.5);      // raw 32768
  EXPECT_EQ((Q16::from_raw(5) * quarter).raw(), 1);    // 1.25 -> 1
  EXPECT_EQ((Q16::from_raw(7) * quarter).raw(), 2);    // 1.75 -> 2 (truncation, floor: 1)
  EXPECT_EQ((Q16::from_raw(3) * half).raw(), 2);       // 1.5 -> 2
  EXPECT_EQ((Q16::from_raw(-5) * quarter).raw(), -1);  // -1.25 -> -1 (floor: -2)
  EXPECT_EQ((Q16::from_raw(-7) * quarter).raw(), -2);  // -1.75 -> -2 (truncation: -1)
  EXPECT_EQ((Q16::from_raw(-3) * half).raw(), -2);     // -1.5 -> -2 (floor(x + 1/2): -1)
  EXPECT_EQ((Q16::from_raw(3) * -half).raw(), -2);     // the sign of either factor
  EXPECT_EQ((Q16(-3) * Q16(-4)).raw(), 12 * 65536);    // whole numbers are exact
  // 0.1 x 0.1: 6554^2 = 42954916 raw^2 = 655.44... raw -> 655.
  EXPECT_EQ((Q16(0.1) * Q16(0.1)).raw(), 655);
  EXPECT_EQ(fixed_saturations(), 0u);
}

TEST_F(FixedTest, ProductMatchesExactRoundingOverRandomOperands) {
  std::mt19937 rng(13);
  std::uniform_int_distribution<std::int32_t> raw(-(1 << 23), 1 << 23);  // |x| < 128: no saturation
  for (int i = 0; i < 100000; ++i) {
    const std::int32_t a = raw(rng);
    const std::int32_t b = raw(rng);
    ASSERT_EQ((Q16::from_raw(a) * Q16::from_raw(b)).raw(), round_div(Int128{a} * b, 65536)) << a << " " << b;
  }
  EXPECT_EQ(fixed_saturations(), 0u);
}

TEST_F(FixedTest, SumAndDifferenceSaturateInsteadOfWrappingAndCount) {
  const Q16 big(30000);
  EXPECT_EQ((big + Q16(2767)).raw(), 32767 * 65536);  // inside the range: exact, not counted
  EXPECT_EQ(fixed_saturations(), 0u);
  EXPECT_EQ((big + big).raw(), kMax);  // 60000 > 32768: int32 would wrap to -5536
  EXPECT_EQ(fixed_saturations(), 1u);
  EXPECT_EQ((-big - big).raw(), -kMax);
  EXPECT_EQ(fixed_saturations(), 2u);
  EXPECT_EQ((Q16(200) * Q16(200)).raw(), kMax);  // 40000
  EXPECT_EQ((Q16(-200) * Q16(200)).raw(), -kMax);
  EXPECT_EQ(fixed_saturations(), 4u);
  EXPECT_EQ(Q16(1e5).raw(), kMax);  // a parameter out of range
  EXPECT_EQ(Q16(-1e5).raw(), -kMax);
  EXPECT_EQ(Q16(32768).raw(), kMax);  // the integer constructor too
  EXPECT_EQ(fixed_saturations(), 7u);
  // -2^31 is never made: it would overflow on negation.
  EXPECT_EQ(Q16::from_raw(INT32_MIN).raw(), -kMax);
  EXPECT_EQ((-Q16::from_raw(INT32_MIN)).raw(), kMax);
  EXPECT_EQ(fixed_saturations(), 9u);
  Q16 acc(32000);
  acc += Q16(1000);
  EXPECT_EQ(acc.raw(), kMax);
  EXPECT_EQ(fixed_saturations(), 10u);
}

TEST_F(FixedTest, QuotientRoundsToNearestWithoutA64BitDivide) {
  EXPECT_EQ((Q16(1) / Q16(3)).raw(), 21845);    // 21845.33
  EXPECT_EQ((Q16(2) / Q16(3)).raw(), 43691);    // 43690.67 (truncation: 43690)
  EXPECT_EQ((Q16(-2) / Q16(3)).raw(), -43691);  // (truncation: -43690; floor -43691)
  EXPECT_EQ((Q16(2) / Q16(-3)).raw(), -43691);
  EXPECT_EQ((Q16(-2) / Q16(-3)).raw(), 43691);
  EXPECT_EQ((Q16(-1) / Q16(3)).raw(), -21845);  // -21845.33 (floor: -21846)
  EXPECT_EQ((Q16::from_raw(1) / Q16(2)).raw(), 1);    // half a step: away from zero
  EXPECT_EQ((Q16::from_raw(-1) / Q16(2)).raw(), -1);
  EXPECT_EQ((Q16(30000) / Q16(2)).raw(), 15000 * 65536);
  EXPECT_EQ((Q16(1) / Q16(0.5)).raw(), 2 * 65536);
  EXPECT_EQ(fixed_saturations(), 0u);
}

TEST_F(FixedTest, QuotientMatchesExactRoundingOverRandomOperands) {
  std::mt19937 rng(31);
  std::uniform_int_distribution<std::int32_t> raw(-kMax, kMax);
  int saturated = 0;
  for (int i = 0; i < 100000; ++i) {
    const std::int32_t a = raw(rng);
    const std::int32_t b = raw(rng) >> (i % 31);  // divisors of every size
    if (b == 0) continue;
    const std::int64_t exact = round_div(Int128{a} * 65536, b);
    const std::uint32_t before = fixed_saturations();
    const std::int32_t got = (Q16::from_raw(a) / Q16::from_raw(b)).raw();
    if (exact > kMax || exact < -kMax) {
      ASSERT_EQ(got, exact > 0 ? kMax : -kMax);
      ASSERT_EQ(fixed_saturations(), before + 1);
      ++saturated;
    } else {
      ASSERT_EQ(got, exact) << a << " / " << b;
      ASSERT_EQ(fixed_saturations(), before);
    }
  }
  EXPECT_GT(saturated, 1000);  // both branches were exercised
}

// A numerator below 2^(32-F) raw takes the one-hardware-division path: the same rounding.
TEST_F(FixedTest, QuotientOfSmallNumeratorsMatchesExactRounding) {
  std::mt19937 rng(37);
  std::uniform_int_distribution<std::int32_t> small(-65535, 65535);  // |a| << 16 within 32 bits
  std::uniform_int_distribution<std::int32_t> raw(-kMax, kMax);
  for (int i = 0; i < 100000; ++i) {
    const std::int32_t a = small(rng);
    const std::int32_t b = raw(rng) >> (i % 31);
    if (b == 0) continue;
    const std::int64_t exact = round_div(Int128{a} * 65536, b);
    if (exact > kMax || exact < -kMax) continue;
    ASSERT_EQ((Q16::from_raw(a) / Q16::from_raw(b)).raw(), exact) << a << " / " << b;
  }
  EXPECT_EQ((Q16::from_raw(3) / Q16::from_raw(2 * 65536)).raw(), 2);  // 1.5 raw: away from zero
  EXPECT_EQ((Q16::from_raw(-3) / Q16::from_raw(2 * 65536)).raw(), -2);
  EXPECT_EQ(fixed_saturations(), 0u);
}

TEST_F(FixedTest, DivisionByZeroSaturatesTowardsTheSignAndCounts) {
  EXPECT_EQ((Q16(3) / Q16(0)).raw(), kMax);
  EXPECT_EQ((Q16(-3) / Q16(0)).raw(), -kMax);
  EXPECT_EQ((Q16(0) / Q16(0)).raw(), 0);
  EXPECT_EQ(fixed_saturations(), 3u);
  EXPECT_EQ((Q16(1) / Q16::from_raw(1)).raw(), kMax);  // 2^32 raw: beyond the range
  EXPECT_EQ(fixed_saturations(), 4u);
}

TEST_F(FixedTest, ReciprocalIsWithinOneStepOfTheQuotientAndExactForPowersOfTwo) {
  EXPECT_EQ(Reciprocal<16>::of(Q16(4)).times(Q16(1)).raw(), 16384);
  EXPECT_EQ(Reciprocal<16>::of(Q16(0.5)).times(Q16(-3)).raw(), -6 * 65536);
  EXPECT_EQ(Reciprocal<16>::of(Q16::from_raw(1)).times(Q16::from_raw(5)).raw(), 5 * 65536);
  EXPECT_EQ(Reciprocal<16>::of(Q16(3)).times(Q16(1)).raw(), 21845);
  EXPECT_EQ(Reciprocal<16>::of(Q16(-3)).times(Q16(2)).raw(), -43691);
  EXPECT_EQ(fixed_saturations(), 0u);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int32_t> raw(-kMax, kMax);
  for (int i = 0; i < 100000; ++i) {
    const std::int32_t x = raw(rng) >> 8;
    const std::int32_t d = raw(rng) >> (i % 24);
    if (d == 0) continue;
    const std::int64_t exact = round_div(Int128{x} * 65536, d);
    if (exact > kMax || exact < -kMax) continue;
    const std::int32_t got = Reciprocal<16>::of(Q16::from_raw(d)).times(Q16::from_raw(x)).raw();
    ASSERT_LE(std::abs(std::int64_t{got} - exact), 1) << x << " / " << d;
  }
  EXPECT_EQ(fixed_saturations(), 0u);
  EXPECT_EQ(Reciprocal<16>::of(Q16(0)).times(Q16(5)).raw(), 0);  // no divisor: counted
  EXPECT_EQ(fixed_saturations(), 1u);
}

TEST_F(FixedTest, SqrtByNewtonRoundsToNearest) {
  using busrange::numerics::sqrt;
  EXPECT_EQ(sqrt(Q16(0)).raw(), 0);
  EXPECT_EQ(sqrt(Q16(1)).raw(), 65536);           // sqrt(2^32) = 2^16
  EXPECT_EQ(sqrt(Q16(4)).raw(), 2 * 65536);
  EXPECT_EQ(sqrt(Q16::from_raw(1)).raw(), 256);   // sqrt(2^16)
  EXPECT_EQ(sqrt(Q16::from_raw(10)).raw(), 810);  // sqrt(655360) = 809.54 (truncation: 809)
  EXPECT_EQ(sqrt(Q16::from_raw(3)).raw(), 443);   // 443.41
  EXPECT_EQ(sqrt(Q16(2)).raw(), 92682);           // 92681.90
  EXPECT_EQ(sqrt(Q16(3)).raw(), 113512);          // 113511.68
  // The largest value: sqrt((2^31 - 1) x 2^16) = 11863283.20.
  EXPECT_EQ(sqrt(Q16::from_raw(kMax)).raw(), 11863283);
  EXPECT_EQ(fixed_saturations(), 0u);
  EXPECT_EQ(sqrt(Q16(-1)).raw(), 0);  // no root: 0, counted
  EXPECT_EQ(fixed_saturations(), 1u);
}

TEST_F(FixedTest, SqrtIsTheNearestRootOverSmallAndRandomValues) {
  using busrange::numerics::sqrt;
  // y is the nearest integer root of n exactly when (2y - 1)^2 <= 4n < (2y + 1)^2.
  auto nearest = [](std::int32_t raw, std::int32_t y) {
    const Int128 n4 = Int128{raw} * 65536 * 4;
    return Int128{2 * std::int64_t{y} - 1} * (2 * std::int64_t{y} - 1) <= n4 &&
           n4 < Int128{2 * std::int64_t{y} + 1} * (2 * std::int64_t{y} + 1);
  };
  for (std::int32_t raw = 1; raw < 200000; ++raw) ASSERT_TRUE(nearest(raw, sqrt(Q16::from_raw(raw)).raw())) << raw;
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int32_t> any(1, kMax);
  for (int i = 0; i < 100000; ++i) {
    const std::int32_t raw = any(rng) >> (i % 31);
    if (raw == 0) continue;
    ASSERT_TRUE(nearest(raw, sqrt(Q16::from_raw(raw)).raw())) << raw;
  }
  EXPECT_EQ(fixed_saturations(), 0u);
}

TEST_F(FixedTest, ScalarPolicyFunctionsWork) {
  using busrange::numerics::abs;
  using busrange::numerics::clamp;
  using busrange::numerics::from_double;
  using busrange::numerics::max;
  using busrange::numerics::min;
  const Q16 a(-2.5);
  const Q16 b(1.25);
  EXPECT_EQ(abs(a), Q16(2.5));
  EXPECT_EQ(abs(Q16::from_raw(-kMax)).raw(), kMax);
  EXPECT_EQ(min(a, b), a);
  EXPECT_EQ(max(a, b), b);
  EXPECT_EQ(clamp(Q16(3), a, b), b);
  EXPECT_EQ(clamp(Q16(-3), a, b), a);
  EXPECT_EQ(clamp(Q16(0), a, b), Q16(0));
  EXPECT_EQ(from_double<Q16>(0.75).raw(), 49152);
  EXPECT_TRUE(a < b && b > a && a <= a && a >= a && a != b && !(a == b));
  EXPECT_DOUBLE_EQ(Q16(-2.5).to_double(), -2.5);
  // Other formats: Q4.28 holds a resolution of 3.7e-9.
  EXPECT_EQ(Fixed<28>(0.001).raw(), 268435);  // 268435.456
  EXPECT_EQ((Fixed<28>(0.5) * Fixed<28>(0.5)).raw(), 1 << 26);
  EXPECT_EQ(fixed_saturations(), 0u);
}

// The raw operations are usable in constant expressions (parameters folded at build time).
static_assert(Q16(1.5).raw() == 98304);
static_assert((Q16(2) / Q16(3)).raw() == 43691);
static_assert(busrange::numerics::sqrt(Q16(4)).raw() == 131072);
static_assert(Reciprocal<16>::of(Q16(4)).times(Q16(1)).raw() == 16384);

}  // namespace
