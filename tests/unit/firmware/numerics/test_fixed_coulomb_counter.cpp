// Eq. 18 for the fixed-point model: each tick's charge from a Q14.18 current in hA and whole
// microseconds, worked out by hand; SoC by the integer reciprocal of the capacity.
#include "firmware/numerics/fixed_coulomb_counter.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace {

using busrange::numerics::Fixed;
using Counter = busrange::numerics::FixedCoulombCounter<18>;
using Q = Fixed<18>;
constexpr std::int64_t kAh = 3600000000;  // uA s

TEST(FixedCoulombCounter, OneTickIsTheCurrentTimesTheTickExactly) {
  Counter c(841 * kAh, 100, 500 * kAh);
  // 1.5 hA = 150 A (raw 393216, exact) for 10,000 us: 1.5 A s = 1,500,000 uA s.
  EXPECT_FALSE(c.add(Q(1.5), 10000));
  EXPECT_EQ(c.counts(), 500 * kAh - 1500000);
  // Charging: -0.25 hA for 10 ms gives back 250,000 uA s.
  EXPECT_FALSE(c.add(Q(-0.25), 10000));
  EXPECT_EQ(c.counts(), 500 * kAh - 1250000);
}

TEST(FixedCoulombCounter, ATickRoundsToNearestOnce) {
  Counter c(841 * kAh, 100, 500 * kAh);
  // One raw step, 2^-18 hA = 3.81e-4 A, for 10 ms: 100 x 10,000 / 2^18 = 3.81 uA s -> 4
  // (truncation would count 3).
  c.add(Q::from_raw(1), 10000);
  EXPECT_EQ(c.counts(), 500 * kAh - 4);
  c.add(Q::from_raw(-1), 10000);  // and back: -3.81 -> -4, symmetric
  EXPECT_EQ(c.counts(), 500 * kAh);
  // raw 5243 for 5 us: 5243 x 500 / 2^18 = 10.0002 -> 10; raw 5242: 9.998 -> 10; raw 5506:
  // 10.5018 -> 11 (truncation: 10).
  c.add(Q::from_raw(5243), 5);
  c.add(Q::from_raw(5242), 5);
  c.add(Q::from_raw(5506), 5);
  EXPECT_EQ(c.counts(), 500 * kAh - 31);
}

TEST(FixedCoulombCounter, SocIsCountsOverCapacity) {
  Counter half(std::int64_t{1} << 32, 100, std::int64_t{1} << 31);
  EXPECT_EQ(half.soc().raw(), 131072);  // 0.5 exactly
  for (std::int64_t counts : {std::int64_t{0}, 841 * kAh / 3, 500 * kAh, 841 * kAh - 1, 841 * kAh}) {
    Counter d(841 * kAh, 100, counts);
    const double exact = static_cast<double>(counts) / static_cast<double>(841 * kAh) * 262144.0;
    EXPECT_LE(std::abs(d.soc().raw() - exact), 0.5 + 1e-3) << counts;  // nearest raw step
  }
  EXPECT_EQ(Counter(841 * kAh, 100, 841 * kAh).soc().raw(), 262144);  // full is 1 exactly
}

TEST(FixedCoulombCounter, ClampsAtEmptyAndFullAndSaysSo) {
  Counter c(kAh, 100, kAh / 1000);  // 1 Ah, 3.6 A s left
  EXPECT_TRUE(c.add(Q(5), 10000));  // 500 A for 10 ms = 5 A s
  EXPECT_EQ(c.counts(), 0);
  EXPECT_EQ(c.soc().raw(), 0);
  EXPECT_FALSE(c.add(Q(-8000), 1000000));  // a tick counts at most 2,000 A s of 3,600
  EXPECT_EQ(c.counts(), 2000000000);
  EXPECT_TRUE(c.add(Q(-8000), 1000000));
  EXPECT_EQ(c.counts(), kAh);
  EXPECT_FALSE(c.add(Q(0), 10000));
  EXPECT_FALSE(c.add(Q(-1), -5));  // a negative tick counts nothing
  EXPECT_EQ(c.counts(), kAh);
}

}  // namespace
