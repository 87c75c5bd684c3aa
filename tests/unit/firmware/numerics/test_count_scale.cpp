// CountScale (numerics/count_scale.hpp), the fixed-point Coulomb counter of the estimator
// (CoulombCounter<Fixed>) and the estimator's Schedule: each against the exact value in
// double or long double arithmetic, never against their own output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "firmware/estimator/integral.hpp"
#include "firmware/estimator/nv_record.hpp"
#include "firmware/numerics/count_scale.hpp"
#include "firmware/numerics/fixed.hpp"
#include "firmware/numerics/fixed_coulomb_counter.hpp"

namespace busrange::numerics {
namespace {

using Q = Fixed<18>;
constexpr double kStep = 1.0 / 262144.0;  // one raw step of Q14.18

TEST(CountScale, FixedValueOfCountsFarBeyondTheFormat) {
  reset_fixed_saturations();
  const CountScale<Q> mJ_in_MJ(1e-3 / 1.024e6);  // the estimator's trip energy
  for (std::int64_t c : {std::int64_t{0}, std::int64_t{1}, std::int64_t{999'999}, std::int64_t{123'456'789'012},
                         std::int64_t{1'500'000'000'000}, std::int64_t{-987'654'321'098}}) {
    const long double exact = static_cast<long double>(c) * 1e-3L / 1.024e6L;
    EXPECT_NEAR(mJ_in_MJ.value(c).to_double(), static_cast<double>(exact), 0.51 * kStep) << c;  // rounded
  }
  EXPECT_EQ(fixed_saturations(), 0u);
}

TEST(CountScale, FixedValueSaturatesAndCountsBeyondTheRange) {
  reset_fixed_saturations();
  const CountScale<Q> um_in_m(1e-6);
  const Q v = um_in_m.value(std::int64_t{9'000'000'000});  // 9,000 m: beyond +-8,192
  EXPECT_EQ(v.raw(), 2147483647);
  EXPECT_EQ(fixed_saturations(), 1u);
  EXPECT_EQ(um_in_m.value(-std::int64_t{9'000'000'000}).raw(), -2147483647);
  EXPECT_EQ(fixed_saturations(), 2u);
}

TEST(CountScale, FixedCountsRoundToNearestHalvesAwayFromZero) {
  const CountScale<Q> to_mJ(1e-3 / 1e3);  // kJ -> mJ: a count is 1e-6 of the unit
  for (double kJ : {0.0, 0.0123, 1.0, 3.25, -2.5, 100.0, -7.77}) {
    const Q v(kJ);
    const long double exact = static_cast<long double>(v.raw()) / 262144.0L * 1e6L;
    EXPECT_EQ(to_mJ.counts(v), static_cast<std::int32_t>(std::llround(exact))) << kJ;
  }
  // A count finer than a raw step's 1/2^30 (um of a km): the left-shift path.
  const CountScale<Q> um_of_km(1e-9);
  const Q d(3.0);  // 3 km
  EXPECT_EQ(um_of_km.counts(d), 2000000000);  // 3e9 um: held at the limit
  EXPECT_EQ(um_of_km.counts(Q(1.5)), 1500000000);
}

TEST(CountScale, FixedCountsPerMicrosecondAreTheExactProduct) {
  const CountScale<Q> um(1e-6);  // m/s x s -> um
  for (double v : {0.0, 0.5, 13.7, 27.8, -3.1}) {
    const Q speed(v);
    const long double exact = static_cast<long double>(speed.raw()) / 262144.0L * 10000.0L;  // 10,000 us
    EXPECT_EQ(um.counts_per_us(speed, 10000), static_cast<std::int32_t>(std::llround(exact))) << v;
  }
  // Against the Fixed product speed x dt: 10 ms is 2,621 raw, 0.017 % short; the microseconds are not.
  const Q speed(20.0);
  EXPECT_EQ(um.counts_per_us(speed, 10000), 200000);
  EXPECT_LT(um.counts(speed * Q(0.01)), 200000 - 20);
}

TEST(CountScale, FloatKeepsTheCoresExpressions) {
  const CountScale<float> mJ(1e-3);
  const float p = 123.456f, dt = 0.01f;
  const float x = p * dt * 1000.0f;
  EXPECT_EQ(mJ.counts(p * dt), static_cast<std::int32_t>(x + 0.5f));
  EXPECT_EQ(mJ.counts(-p * dt), static_cast<std::int32_t>(-x - 0.5f));
  EXPECT_EQ(mJ.value(std::int64_t{123'456'789}), from_count<float>(123'456'789) * 1e-3f);
  EXPECT_EQ(mJ.value_cast(std::int64_t{123'456'789}), static_cast<float>(123'456'789LL) * 1e-3f);
  const float nan = std::nanf("");
  EXPECT_EQ(mJ.counts(nan), 0);
  EXPECT_EQ(mJ.counts(1e30f), 2000000000);
}

TEST(ScaleCount, FixedIsTheExactFloorOfCountsTimesTheFactor) {
  const Q f(0.3);
  for (std::int64_t c : {std::int64_t{0}, std::int64_t{1'000'000}, std::int64_t{987'654'321'012}, std::int64_t{-5'000'001}}) {
    const long double exact = static_cast<long double>(c) * static_cast<long double>(f.raw()) / 262144.0L;
    EXPECT_EQ(scale_count(c, f), static_cast<std::int64_t>(std::trunc(exact))) << c;
  }
}

TEST(FixedCoulombCounterForTheEstimator, MeasuredCountsAreTheFloatRuleInIntegers) {
  // The 0.05 A steps x whole microseconds / 20: the same integers for the float and the fixed
  // counter, the current in hA for Fixed.
  for (double amps : {0.0, 0.05, 12.35, 250.0, -87.65, 1999.95}) {
    const std::int32_t f = CoulombCounter<float>::measured_counts(static_cast<float>(amps), 0.01f);
    const std::int32_t x = CoulombCounter<Q>::measured_counts(Q(amps / 100.0), Q(0.01), 10000);
    EXPECT_EQ(x, f) << amps;
  }
  // From the Fixed dt alone it is 9,998 us: 0.02 % short.
  EXPECT_EQ(CoulombCounter<Q>::measured_counts(Q(1.0), Q(0.01)), 999800);
}

TEST(FixedCoulombCounterForTheEstimator, SocAndCapacityRoundTrip) {
  const double capacity_As = 841.13 * 3600.0;
  const auto c = CoulombCounter<Q>::from_scalar(Q(capacity_As / 1.024e5), Q(0.8543));
  EXPECT_NEAR(static_cast<double>(c.capacity_counts()) * 1e-6, capacity_As, capacity_As * 1e-5);
  EXPECT_NEAR(c.soc().to_double(), 0.8543, 2 * kStep);
  CoulombCounter<Q> d(capacity_As, 0.5);
  EXPECT_NEAR(d.soc().to_double(), 0.5, kStep);
  d.set_soc_scalar(Q(0.25));
  EXPECT_NEAR(d.soc().to_double(), 0.25, kStep);
  // 100 A for 36 s: 3,600 As off.
  for (int i = 0; i < 3600; ++i) d.add_measured(Q(1.0), Q(0.01), 10000);
  EXPECT_NEAR(d.soc().to_double(), 0.25 - 3600.0 / capacity_As, kStep);
}

TEST(NvRecordFixed, ValuesIntoTheRecordsUnitsAndBack) {
  using estimator::nv_fixed;
  using estimator::nv_value;
  constexpr std::uint64_t kE9 = 1'000'000'000u;
  constexpr auto kPerCapacity = static_cast<std::uint64_t>(1e6 * 1.024e5);  // uA s per hA x 1,024 s
  for (double soc : {0.0, 0.123456, 0.5, 0.999}) {
    const Q q(soc);
    const long double exact = static_cast<long double>(q.raw()) / 262144.0L * 1e9L;
    EXPECT_NEAR(static_cast<double>(nv_fixed(q, kE9)), static_cast<double>(exact), 1.0 + 1e-9 * static_cast<double>(exact));
    EXPECT_NEAR(nv_value<Q>(static_cast<std::int64_t>(soc * 1e9), kE9).to_double(), soc, kStep);
  }
  const std::int64_t uAs = 3'028'068'000'000;  // 841 Ah
  EXPECT_NEAR(nv_value<Q>(uAs, kPerCapacity).to_double(), 3'028'068.0 / 1.024e5, kStep);
  EXPECT_NEAR(nv_value<Q>(-uAs, kPerCapacity).to_double(), -3'028'068.0 / 1.024e5, kStep);
}

TEST(Schedule, FixedRunsOnTheTicksMicrosecondsFloatOnItsDt) {
  estimator::Schedule<Q> fixed(1.0);
  int ticks = 0;
  do {
    fixed.add(Q(0.01), 10000);  // as a Fixed, 100 of these make 0.9998 s
    ++ticks;
  } while (!fixed.due());
  EXPECT_EQ(ticks, 100);
  estimator::Schedule<double> exact(1.0);
  ticks = 0;
  do {
    exact.add(0.01, 10000);
    ++ticks;
  } while (!exact.due());
  EXPECT_EQ(ticks, 100);
  fixed.reset();
  EXPECT_FALSE(fixed.due());
}

}  // namespace
}  // namespace busrange::numerics
