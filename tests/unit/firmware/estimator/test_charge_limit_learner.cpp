// ChargeLimitLearner on its own: BMS tables of the plant's form (plateau to a knee, a taper
// above, derated by temperature) swept by a driving day (SoC falling) and by a depot charge
// (SoC rising); the knee found within a bin, the prior kept until it is bracketed, a
// one-bin "plateau" at a taper's top not taken for one, the knee kept through the NV byte.
#include "firmware/estimator/charge_limit_learner.hpp"

#include <gtest/gtest.h>

#include "firmware/estimator/nv_record.hpp"
#include "tests/unit/firmware/estimator/nv_fields.hpp"

namespace busrange::estimator {
namespace {

constexpr double kPrior = 0.80;
constexpr double kBin = 0.0375;
constexpr double kRated = 450.0;  // the vehicle file's max charge current (the plateau is 420 A)  // the knee within 1.5 bins of 0.025

// A BMS's charge limit: `plateau` A up to `knee`, linearly to 10 % of it at SoC 0.95, 0 at 1
// (the gentlest taper, knee 0.50: 4.4 % of the plateau per bin);
// times the derate at the temperature (1 from 25 degC, 0.7 at 10).
double limit_A(double soc, double knee, double temp_C, double plateau = 420.0) {
  double a = plateau;
  if (soc > 0.95) {
    a = plateau * 0.1 * (1.0 - soc) / 0.05;
  } else if (soc > knee) {
    a = plateau * (1.0 - 0.9 * (soc - knee) / (0.95 - knee));
  }
  const double derate = temp_C >= 25.0 ? 1.0 : temp_C <= 10.0 ? 0.7 : 0.7 + 0.3 * (temp_C - 10.0) / 15.0;
  return a * derate;
}

// The SoC from `from` to `to` in steps of 0.001 (a sample a second of a bus is ~1e-4: 10x fewer,
// the same bins), the limit sampled at each.
void sweep(ChargeLimitLearner<double>& l, double from, double to, double knee, double temp_C) {
  const int n = static_cast<int>((to > from ? to - from : from - to) / 0.001);
  for (int i = 0; i <= n; ++i) {
    const double soc = from + (to > from ? 1 : -1) * 0.001 * i;
    l.sample(soc, temp_C, limit_A(soc, knee, temp_C));
  }
}

TEST(ChargeLimitLearner, PriorUntilAnythingIsSeen) {
  const ChargeLimitLearner<double> l(kPrior, kRated);
  EXPECT_DOUBLE_EQ(l.free_soc(20.0), kPrior);
  EXPECT_EQ(l.stored_knee(), 0u);
}

TEST(ChargeLimitLearner, ADrivingDayThroughTheKneeFindsItWithinABin) {
  for (const double knee : {0.50, 0.60, 0.72, 0.85}) {
    ChargeLimitLearner<double> l(kPrior, kRated);
    sweep(l, 0.95, 0.30, knee, 26.0);
    EXPECT_NEAR(l.free_soc(26.0), knee, kBin) << "knee " << knee;
    EXPECT_TRUE(l.knee_known(3));
  }
}

TEST(ChargeLimitLearner, ADepotChargeSweepsTheTaperToo) {
  ChargeLimitLearner<double> l(kPrior, kRated);
  sweep(l, 0.25, 0.95, 0.55, 20.0);
  EXPECT_NEAR(l.free_soc(20.0), 0.55, kBin);
}

TEST(ChargeLimitLearner, NotBracketedTheTaperIsTracedBackToTheRatedCurrent) {
  // Down to 0.70 with the knee at 0.60: every bin seen tapers, no plateau yet. The taper's line
  // back to 450 A (the plateau is 420) is a little below the knee: 0.60 - 30 / 1080 = 0.572.
  ChargeLimitLearner<double> l(kPrior, kRated);
  sweep(l, 0.95, 0.70, 0.60, 26.0);
  EXPECT_FALSE(l.knee_known(3));
  EXPECT_NEAR(l.free_soc(26.0), 0.572, 0.01);
  // The knee above the prior: 0.85 - 30 / 3780.
  ChargeLimitLearner<double> high(kPrior, kRated);
  sweep(high, 0.949, 0.88, 0.85, 26.0);
  EXPECT_FALSE(high.knee_known(3));
  EXPECT_NEAR(high.free_soc(26.0), 0.842, 0.01);
  // Nothing but one bin: the prior.
  ChargeLimitLearner<double> one(kPrior, kRated);
  one.sample(0.9, 26.0, 100.0);
  EXPECT_DOUBLE_EQ(one.free_soc(26.0), kPrior);
  // Only the plateau seen (a day below the knee): no taper above it, no knee to lend.
  ChargeLimitLearner<double> low(kPrior, kRated);
  sweep(low, 0.50, 0.30, 0.60, 26.0);
  sweep(low, 0.95, 0.30, 0.55, 8.0);
  EXPECT_FALSE(low.knee_known(3));
  EXPECT_NEAR(low.free_soc(26.0), 0.55, kBin);  // band 1's, not band 3's plateau top
}

TEST(ChargeLimitLearner, ATapersTopBinIsNoPlateau) {
  // One full-looking bin (the top of the taper reached on a short day) is not a plateau.
  ChargeLimitLearner<double> l(kPrior, kRated);
  l.sample(0.91, 26.0, 100.0);
  l.sample(0.88, 26.0, 150.0);
  l.sample(0.86, 26.0, 200.0);
  l.sample(0.84, 26.0, 200.0);
  EXPECT_FALSE(l.knee_known(3));
  EXPECT_LT(l.free_soc(26.0), 0.84);  // the taper followed down, not a knee at the flat bins' top
}

TEST(ChargeLimitLearner, EachTemperatureBandLearnsItsOwnAndLendsItToTheOthers) {
  ChargeLimitLearner<double> l(kPrior, kRated);
  sweep(l, 0.95, 0.30, 0.55, 8.0);  // band 1: derated (0.7), the knee the same
  EXPECT_TRUE(l.knee_known(1));
  EXPECT_FALSE(l.knee_known(3));
  EXPECT_NEAR(l.free_soc(8.0), 0.55, kBin);
  EXPECT_NEAR(l.free_soc(30.0), 0.55, kBin);  // lent: the nearest band that knows one
  sweep(l, 0.95, 0.30, 0.75, 30.0);                  // its own, different
  EXPECT_NEAR(l.free_soc(30.0), 0.75, kBin);
  EXPECT_NEAR(l.free_soc(8.0), 0.55, kBin);
}

TEST(ChargeLimitLearner, TheLatestVisitCounts) {
  // A day with the knee at 0.50, then the BMS's table changes (a new calibration) to 0.70.
  ChargeLimitLearner<double> l(kPrior, kRated);
  sweep(l, 0.95, 0.30, 0.50, 26.0);
  EXPECT_NEAR(l.free_soc(26.0), 0.50, kBin);
  sweep(l, 0.30, 0.95, 0.70, 26.0);
  EXPECT_NEAR(l.free_soc(26.0), 0.70, kBin);
}

TEST(ChargeLimitLearner, TheKneeSurvivesThePowerCycleInOneByte) {
  ChargeLimitLearner<double> l(kPrior, kRated);
  sweep(l, 0.95, 0.30, 0.60, 26.0);
  const std::uint8_t stored = l.stored_knee();
  EXPECT_NEAR(stored / 250.0, l.free_soc(26.0), 0.002);
  ChargeLimitLearner<double> next(kPrior, kRated);
  next.restore_knee(stored);
  EXPECT_NEAR(next.free_soc(26.0), l.free_soc(26.0), 0.002);
  EXPECT_NEAR(next.free_soc(0.0), l.free_soc(26.0), 0.002);
  EXPECT_EQ(next.stored_knee(), stored);  // kept while nothing new is learnt
  ChargeLimitLearner<double> bad(kPrior, kRated);
  bad.restore_knee(251);
  EXPECT_DOUBLE_EQ(bad.free_soc(26.0), kPrior);
}

TEST(ChargeLimitLearner, TheRecordKeepsTheKneeAtByte110AndRefusesMoreThan250) {
  NvFields f;
  f.charge_knee_250 = 150;
  auto rec = test::encoded_record(f);
  EXPECT_EQ(rec[110], 150u);
  const Result<NvFields> back = test::decoded(rec);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back.value().charge_knee_250, 150u);
  rec[110] = 251;
  const std::uint32_t c = crc32(rec.data(), 120);
  for (int i = 0; i < 4; ++i) rec[120 + i] = static_cast<std::uint8_t>(c >> (8 * i));
  EXPECT_FALSE(test::decoded(rec).ok());
}

TEST(ChargeLimitLearner, NonsenseIsNotLearnt) {
  ChargeLimitLearner<double> l(kPrior, kRated);
  const double nan = __builtin_nan("");
  for (int i = 0; i < 100; ++i) {
    l.sample(nan, 20.0, 420.0);
    l.sample(0.5, nan, 420.0);
    l.sample(0.5, 20.0, nan);
    l.sample(1.5, 20.0, 420.0);
    l.sample(0.5, 20.0, -5.0);
  }
  EXPECT_EQ(l.stored_knee(), 0u);
  EXPECT_DOUBLE_EQ(l.free_soc(20.0), kPrior);
}

}  // namespace
}  // namespace busrange::estimator
