// The metrics on hand-computed runs: every expected value is worked out in the comment above it.
#include "sim/metrics/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

using namespace busrange::sim::metrics;
using Samples = std::vector<RunSample>;  // not "Run": gtest's Test::Run would hide it

namespace {

constexpr double kTol = 1e-9;

// An available metric is finite; an absent one says why and carries no value.
void expect_sane(const Metric& m) {
  if (m.available) {
    EXPECT_TRUE(std::isfinite(m.value));
  } else {
    EXPECT_EQ(m.value, 0.0);
    ASSERT_NE(m.reason, nullptr);
    EXPECT_GT(std::strlen(m.reason), 0u);
  }
}

void expect_absent(const Metric& m) {
  EXPECT_FALSE(m.available);
  expect_sane(m);
}

// Absent for the stated reason, not by accident (a 0 / 0 that came out not finite).
void expect_absent_because(const Metric& m, const char* words) {
  expect_absent(m);
  EXPECT_NE(std::strstr(m.reason, words), nullptr) << m.reason;
}

void expect_sane(const EnergyFlow& f) {
  expect_sane(f.kWh);
  expect_sane(f.kWh_per_km);
  expect_sane(f.kWh_per_mi);
}

void expect_sane(const EnergyReport& r) {
  expect_sane(r.distance_km);
  for (const EnergyComparison* c : {&r.consumed, &r.regenerated}) {
    expect_sane(c->measured);
    expect_sane(c->predicted);
    expect_sane(c->error);
    expect_sane(c->error_pct);
  }
  expect_sane(r.motor_consumed);
  expect_sane(r.motor_regenerated);
}

RunSample tick(double t_s, double measured_A, double predicted_A) {
  RunSample s;
  s.time_s = t_s;
  s.battery_current_A = measured_A;
  s.predicted_current_A = predicted_A;
  return s;
}

// Times 0, 0.01, 0.03, 0.04 s: holds 0.01, 0.02, 0.01 and 0.01 (the last repeats the one before).
// measured  -100  -60  50  -20
// predicted  -70  -50  50    0
// error      -30  -10   0  -20   (measured - predicted)
Samples regen_run() {
  return {tick(0.00, -100, -70), tick(0.01, -60, -50), tick(0.03, 50, 50), tick(0.04, -20, 0)};
}

}  // namespace

// Measured < 0: ticks 0, 1, 3, errors -30, -10, -20.
//   mean = -60 / 3 = -20 A (the model under-predicts regen: negative, as the thesis's -40 A)
//   population std = sqrt((10^2 + 10^2 + 0^2) / 3) = sqrt(200 / 3) = 8.1650 A (sample std: 10)
//   CAE = 30 * 0.01 + 10 * 0.02 + 20 * 0.01 = 0.7 A s (a fixed 10 ms would give 0.6)
TEST(MetricsCurrentError, MeasuredNegativeByHand) {
  const ErrorStats st = current_error(regen_run(), CurrentSet::kMeasuredNegative);
  EXPECT_EQ(st.ticks, 3u);
  ASSERT_TRUE(st.mean_A.available && st.std_A.available && st.cae_As.available);
  EXPECT_NEAR(st.mean_A.value, -20.0, kTol);
  EXPECT_NEAR(st.std_A.value, std::sqrt(200.0 / 3.0), kTol);
  EXPECT_NEAR(st.cae_As.value, 0.7, kTol);
}

// Measured < 0 and predicted < 0 (Figures 23-24): tick 3 (predicted 0) drops out.
//   errors -30, -10: mean -20 A, population std 10 A (sample: 14.14), CAE 0.3 + 0.2 = 0.5 A s
TEST(MetricsCurrentError, BothNegativeByHand) {
  const ErrorStats st = current_error(regen_run(), CurrentSet::kBothNegative);
  EXPECT_EQ(st.ticks, 2u);
  ASSERT_TRUE(st.mean_A.available && st.std_A.available && st.cae_As.available);
  EXPECT_NEAR(st.mean_A.value, -20.0, kTol);
  EXPECT_NEAR(st.std_A.value, 10.0, kTol);
  EXPECT_NEAR(st.cae_As.value, 0.5, kTol);
}

// Traction, 10 ms ticks. measured 100 200 -50 300, predicted 80 200 -50 290.
// Measured > 0: ticks 0, 1, 3, errors 20, 0, 10 (the regen tick 2 is not counted).
//   mean 10 A, population std sqrt((100 + 100 + 0) / 3) = 8.1650 A, CAE (20 + 0 + 10) * 0.01 = 0.3 A s
TEST(MetricsCurrentError, MeasuredPositiveByHand) {
  const Samples run{tick(0.00, 100, 80), tick(0.01, 200, 200), tick(0.02, -50, -50), tick(0.03, 300, 290)};
  const ErrorStats st = current_error(run, CurrentSet::kMeasuredPositive);
  EXPECT_EQ(st.ticks, 3u);
  ASSERT_TRUE(st.mean_A.available && st.std_A.available && st.cae_As.available);
  EXPECT_NEAR(st.mean_A.value, 10.0, kTol);
  EXPECT_NEAR(st.std_A.value, std::sqrt(200.0 / 3.0), kTol);
  EXPECT_NEAR(st.cae_As.value, 0.3, kTol);
}

TEST(MetricsCurrentError, BeatsIsSmallerAbsoluteMean) {
  ErrorStats pbm, piml, none;
  pbm.mean_A = Metric::of(-40.0);   // under-predicts regen by 40 A
  piml.mean_A = Metric::of(25.0);   // over-predicts by less
  none.mean_A = Metric::absent("no ticks in the set");
  EXPECT_TRUE(beats(piml, pbm));
  EXPECT_FALSE(beats(pbm, piml));
  EXPECT_FALSE(beats(pbm, pbm));    // a tie is not a win
  EXPECT_FALSE(beats(none, pbm));   // nothing to compare: no winner either way
  EXPECT_FALSE(beats(pbm, none));
}

// No regen tick: the regen statistics are absent, not 0.
TEST(MetricsCurrentError, NoTicksInTheSetIsAbsent) {
  const Samples run{tick(0.00, 100, 90), tick(0.01, 120, 110)};
  for (CurrentSet set : {CurrentSet::kMeasuredNegative, CurrentSet::kBothNegative}) {
    const ErrorStats st = current_error(run, set);
    EXPECT_EQ(st.ticks, 0u);
    expect_absent(st.mean_A);
    expect_absent(st.std_A);
    expect_absent(st.cae_As);
  }
}

// Time that stands still has no hold: the integrals are absent, the per-tick statistics stay.
TEST(MetricsCurrentError, TimeNotIncreasingLeavesNoIntegral) {
  const Samples run{tick(0.00, -10, 0), tick(0.01, -20, 0), tick(0.01, -30, 0), tick(0.02, -40, 0)};
  const ErrorStats st = current_error(run, CurrentSet::kMeasuredNegative);
  EXPECT_NEAR(st.mean_A.value, -25.0, kTol);
  expect_absent(st.cae_As);
  expect_sane(energy(run));
  expect_absent(energy(run).consumed.measured.kWh);
  expect_absent(current_error(Samples{tick(0.0, -10, 0)}, CurrentSet::kMeasuredNegative).cae_As);  // one sample
}

// Times 0, 2, 3, 5 s: holds 2, 1, 2, 2. Speeds 20, 20, 10, 10 m/s: distance 40 + 20 + 20 + 20 = 100 m.
// Battery: 500 V x (100, -40, 60, -20) A = 50, -20, 30, -10 kW
//   consumed 50 * 2 + 30 * 2 = 160 kJ; regenerated 20 * 1 + 10 * 2 = 40 kJ
// Predicted: (100, -20, 60, -20) A, tick 3 at its own 400 V, the others at the measured 500 V
//   = 50, -10, 30, -8 kW: consumed 160 kJ; regenerated 10 * 1 + 8 * 2 = 26 kJ
//   regen error 40 - 26 = 14 kJ, 14 / 40 = 35 %
// Motor inverter: 480 V x (90, -50, 50, 0) A = 43.2, -24, 24, 0 kW: consumed 86.4 + 48 = 134.4 kJ, regen 24 kJ
TEST(MetricsEnergy, ByHand) {
  Samples run{tick(0, 100, 100), tick(2, -40, -20), tick(3, 60, 60), tick(5, -20, -20)};
  const double speed[] = {20, 20, 10, 10}, motor_A[] = {90, -50, 50, 0};
  for (std::size_t i = 0; i < run.size(); ++i) {
    run[i].speed_m_s = speed[i];
    run[i].battery_voltage_V = 500;
    run[i].motor_voltage_V = 480;
    run[i].motor_current_A = motor_A[i];
  }
  run[3].predicted_voltage_V = 400;
  const EnergyReport r = energy(run);
  expect_sane(r);
  const double km = 0.1, mi = 100.0 / 1609.344;
  ASSERT_TRUE(r.distance_km.available);
  EXPECT_NEAR(r.distance_km.value, km, kTol);

  EXPECT_NEAR(r.consumed.measured.kWh.value, 160e3 / 3.6e6, kTol);
  EXPECT_NEAR(r.consumed.measured.kWh_per_km.value, 160e3 / 3.6e6 / km, kTol);
  EXPECT_NEAR(r.consumed.measured.kWh_per_mi.value, 160e3 / 3.6e6 / mi, kTol);
  EXPECT_NEAR(r.consumed.error.kWh.value, 0.0, kTol);
  EXPECT_NEAR(r.consumed.error_pct.value, 0.0, kTol);

  EXPECT_NEAR(r.regenerated.measured.kWh.value, 40e3 / 3.6e6, kTol);  // reported positive
  EXPECT_NEAR(r.regenerated.predicted.kWh.value, 26e3 / 3.6e6, kTol);
  EXPECT_NEAR(r.regenerated.error.kWh.value, 14e3 / 3.6e6, kTol);
  EXPECT_NEAR(r.regenerated.error.kWh_per_km.value, 14e3 / 3.6e6 / km, kTol);
  EXPECT_NEAR(r.regenerated.error.kWh_per_mi.value, 14e3 / 3.6e6 / mi, kTol);
  EXPECT_NEAR(r.regenerated.error_pct.value, 35.0, kTol);

  EXPECT_NEAR(r.motor_consumed.kWh.value, 134.4e3 / 3.6e6, kTol);
  EXPECT_NEAR(r.motor_regenerated.kWh_per_km.value, 24e3 / 3.6e6 / km, kTol);
}

// Standing still on traction only: energies exist; per distance and the regen error in % do not.
TEST(MetricsEnergy, ZeroDistanceAndNoRegenAreAbsent) {
  Samples run{tick(0, 100, 90), tick(1, 100, 90)};
  for (RunSample& s : run) s.battery_voltage_V = 600;
  const EnergyReport r = energy(run);
  expect_sane(r);
  expect_absent_because(r.distance_km, "zero distance");
  EXPECT_NEAR(r.consumed.measured.kWh.value, 2 * 60e3 / 3.6e6, kTol);
  expect_absent(r.consumed.measured.kWh_per_km);
  expect_absent(r.consumed.error.kWh_per_mi);
  EXPECT_TRUE(r.regenerated.error.kWh.available);  // 0 - 0 is a value ...
  expect_absent_because(r.regenerated.error_pct, "measured energy is 0");  // ... 0 / 0 is not
}

// Truth 0.80, 0.65, 0.50; the model ends at 0.52.
//   error = 100 (0.50 - 0.52) = -2 pp; relative = -0.02 / 0.50 = -4 %
TEST(MetricsTerminalSoc, FromTruthByHand) {
  Samples run{tick(0, 100, 100), tick(1, 100, 100), tick(2, 100, 100)};
  const double truth[] = {0.80, 0.65, 0.50};
  for (std::size_t i = 0; i < run.size(); ++i) run[i].true_soc = truth[i];
  run.back().predicted_soc = 0.52;
  const SocError e = terminal_soc_error(run, CoulombReference{0.9, 3600});  // the truth wins
  EXPECT_TRUE(e.from_truth);
  ASSERT_TRUE(e.error_pp.available && e.relative_pct.available);
  EXPECT_NEAR(e.reference_soc.value, 0.50, kTol);
  EXPECT_NEAR(e.error_pp.value, -2.0, kTol);
  EXPECT_NEAR(e.relative_pct.value, -4.0, kTol);
}

// No truth: Coulomb SoC from 0.9 with 3600 A s. Times 0, 2, 3, 5 s (holds 2, 1, 2, 2),
// measured 360, 360, -360, 540 A: charge 720 + 360 - 720 + 1080 = 1440 A s -> 0.9 - 0.4 = 0.5.
// The model ends at 0.48: error 100 (0.50 - 0.48) = +2 pp, relative 0.02 / 0.50 = +4 %.
TEST(MetricsTerminalSoc, CoulombReferenceByHand) {
  Samples run{tick(0, 360, 0), tick(2, 360, 0), tick(3, -360, 0), tick(5, 540, 0)};
  run.back().predicted_soc = 0.48;
  const SocError e = terminal_soc_error(run, CoulombReference{0.9, 3600});
  EXPECT_FALSE(e.from_truth);
  ASSERT_TRUE(e.reference_soc.available && e.error_pp.available && e.relative_pct.available);
  EXPECT_NEAR(e.reference_soc.value, 0.5, kTol);
  EXPECT_NEAR(e.error_pp.value, 2.0, kTol);
  EXPECT_NEAR(e.relative_pct.value, 4.0, kTol);
}

TEST(MetricsTerminalSoc, NoReferenceIsAbsent) {
  Samples run{tick(0, 100, 100), tick(1, 100, 100)};
  // No truth and no capacity.
  SocError e = terminal_soc_error(run, CoulombReference{0.9, 0});
  expect_absent(e.reference_soc);
  expect_absent(e.error_pp);
  expect_absent(e.relative_pct);
  EXPECT_TRUE(e.predicted_soc.available);
  // Truth on some samples only: broken input, not a Coulomb run.
  run[0].true_soc = 0.9;
  e = terminal_soc_error(run, CoulombReference{0.9, 3600});
  expect_absent_because(e.reference_soc, "some samples only");
  expect_absent(e.error_pp);
  // A terminal reference of 0: the error in pp exists, the relative one does not.
  run[1].true_soc = 0.0;
  run[1].predicted_soc = 0.01;
  e = terminal_soc_error(run, CoulombReference{});
  EXPECT_NEAR(e.error_pp.value, -1.0, kTol);
  expect_absent_because(e.relative_pct, "reference SoC is 0");
  // No samples.
  e = terminal_soc_error(Samples{}, CoulombReference{0.9, 3600});
  expect_absent(e.predicted_soc);
  expect_absent(e.error_pp);
}

// True total range 100 km: counted from 10 km on.
//   at  5 km: 50 - 20 = 30 km (before 10 %: not counted)
//   at 10 km: 90 - 86 =  4 km
//   at 50 km: 50 - 44 =  6 km  <- max: 6 / 100 = 6 %
//   at 90 km: 10 - 12 = -2 km
TEST(MetricsRange, MaxFromTenPercentByHand) {
  const std::vector<RangeSample> s{{5, 20, 50}, {10, 86, 90}, {50, 44, 50}, {90, 12, 10}};
  const RangeError r = range_error(s, 100.0);
  ASSERT_TRUE(r.max_abs_error_pct.available && r.at_distance_km.available);
  EXPECT_NEAR(r.max_abs_error_pct.value, 6.0, kTol);
  EXPECT_NEAR(r.at_distance_km.value, 50.0, kTol);
}

// The same samples with a band: at 10 km [85, 95] holds 90, at 50 km [45, 55] holds 50, at
// 70 km [20, 28] misses 30 (above), at 90 km [11, 14] misses 10 (below): coverage 2 of 4. Mean
// of 4, 6, 5, -2 km over 100 km: 3.25 %.
TEST(MetricsRange, BandCoverageAndSignedMeanByHand) {
  const std::vector<RangeSample> s{{5, 20, 50, 0, 1},
                                   {10, 86, 90, 85, 95},
                                   {50, 44, 50, 45, 55},
                                   {70, 25, 30, 20, 28},
                                   {90, 12, 10, 11, 14}};
  const RangeError r = range_error(s, 100.0);
  EXPECT_EQ(r.points, 4u);
  ASSERT_TRUE(r.band_coverage_pct.available && r.mean_error_pct.available);
  EXPECT_NEAR(r.band_coverage_pct.value, 50.0, kTol);
  EXPECT_NEAR(r.mean_error_pct.value, 3.25, kTol);
  // No band: the coverage is absent, the errors are not.
  const RangeError no_band = range_error({{50, 44, 50}}, 100.0);
  expect_absent_because(no_band.band_coverage_pct, "no band");
  EXPECT_NEAR(no_band.mean_error_pct.value, 6.0, kTol);
}

// True end SoC 0.30; from 10 % of the route on:
//   at 0.05: 0.20 (not counted)    at 0.10: 0.28 -> +2 pp
//   at 0.50: 0.33 -> -3 pp (max)   at 0.90: 0.30 ->  0 pp      mean -1/3 pp
TEST(MetricsRoute, EndSocErrorByHand) {
  const std::vector<RouteSample> s{{0.05, 0.20}, {0.10, 0.28}, {0.50, 0.33}, {0.90, 0.30}};
  const RouteEndSocError r = route_end_soc_error(s, 0.30);
  EXPECT_EQ(r.points, 3u);
  ASSERT_TRUE(r.max_abs_error_pp.available && r.mean_error_pp.available && r.at_progress.available);
  EXPECT_NEAR(r.max_abs_error_pp.value, 3.0, kTol);
  EXPECT_NEAR(r.at_progress.value, 0.50, kTol);
  EXPECT_NEAR(r.mean_error_pp.value, -1.0 / 3.0, kTol);
  expect_absent_because(route_end_soc_error(s, std::numeric_limits<double>::quiet_NaN()).max_abs_error_pp,
                        "no true SoC");
  expect_absent(route_end_soc_error({{0.05, 0.2}}, 0.3).mean_error_pp);
  expect_absent(route_end_soc_error({{0.5, std::numeric_limits<double>::infinity()}}, 0.3).max_abs_error_pp);
}

// The same samples scored from 50 km of distance on (a trip that ends with charge left): only
// 50 and 90 km count; max 6 %.
TEST(MetricsRange, FromAGivenDistance) {
  const std::vector<RangeSample> s{{5, 20, 50}, {10, 86, 90}, {50, 44, 50}, {90, 12, 10}};
  const RangeError r = range_error(s, 100.0, 50.0);
  EXPECT_EQ(r.points, 2u);
  EXPECT_NEAR(r.mean_error_pct.value, 2.0, kTol);  // (6 - 2) / 2
  EXPECT_EQ(range_error(s, 100.0, 95.0).points, 0u);
}

TEST(MetricsRange, NoDataIsAbsent) {
  const std::vector<RangeSample> early{{1, 99, 99}, {5, 20, 50}};
  expect_absent(range_error(early, 100.0).max_abs_error_pct);  // nothing from 10 km on
  expect_absent(range_error(early, 100.0).at_distance_km);
  expect_absent_because(range_error({{50, 40, 50}}, 0.0).max_abs_error_pct, "not positive");  // no true total range
  expect_absent(range_error({{50, 40, 50}}, -100.0).max_abs_error_pct);
  expect_absent(range_error({}, 100.0).max_abs_error_pct);
}

// Nothing comes out NaN: an empty run, and NaN or infinite inputs, give absent metrics.
TEST(MetricsNeverNan, EmptyAndNonFiniteInputs) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(Metric::of(nan).available);
  EXPECT_FALSE(Metric::of(inf).available);

  expect_sane(energy(Samples{}));
  for (CurrentSet set : {CurrentSet::kMeasuredNegative, CurrentSet::kMeasuredPositive}) {
    const ErrorStats st = current_error(Samples{}, set);
    expect_absent(st.mean_A);
    expect_absent(st.cae_As);
  }

  Samples run{tick(0, -100, nan), tick(0.01, -50, -40), tick(0.02, 80, 80)};
  run[0].battery_voltage_V = inf;
  run[1].true_soc = 0.5;
  run[0].true_soc = nan;
  run[2].true_soc = 0.4;
  const ErrorStats st = current_error(run, CurrentSet::kMeasuredNegative);
  expect_absent(st.mean_A);
  expect_absent(st.std_A);
  expect_absent(st.cae_As);
  const EnergyReport r = energy(run);
  expect_sane(r);
  expect_absent(r.regenerated.measured.kWh);
  run[2].true_soc = nan;
  expect_absent(terminal_soc_error(run, CoulombReference{}).error_pp);
  expect_absent(range_error({{50, nan, 50}}, 100.0).max_abs_error_pct);
}
