// RangePredictor: the pure function, by hand, on its own inputs (no estimator around it and
// no sanitize after it: the band order and finiteness here are the predictor's own).
#include "firmware/estimator/range_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace busrange::estimator {
namespace {

const double kCapacityAs = kXcelsiorCharge40.capacity_As();

// Usable energy from the OCV table, by trapezoids on a fine grid (independent of PackEnergy).
double by_hand_J(double soc_low, double soc_high) {
  double e = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double a = soc_low + (soc_high - soc_low) * i / n, b = soc_low + (soc_high - soc_low) * (i + 1) / n;
    e += 0.5 * (kXcelsiorCharge40.pack_ocv_V(a) + kXcelsiorCharge40.pack_ocv_V(b)) * (b - a);
  }
  return e * kCapacityAs;
}

// A drive of `trip_m` at `rate_J_m`, all in the window, at 10 m/s; the model's rate `model_J_m`.
RangeInputs<double> drive(double trip_m, double rate_J_m, double model_J_m, double soc = 0.8) {
  RangeInputs<double> in;
  in.trip_m = trip_m;
  in.trip_J = trip_m * rate_J_m;
  in.trip_s = trip_m / 10.0;
  in.window.distance_um = static_cast<std::int64_t>(trip_m * 1e6);
  in.window.energy_mJ = static_cast<std::int64_t>(trip_m * rate_J_m * 1e3);
  in.window.model_energy_mJ = static_cast<std::int64_t>(trip_m * model_J_m * 1e3);
  in.window.time_ms = static_cast<std::int64_t>(trip_m / 10.0 * 1e3);
  in.soc = soc;
  in.soc_uncertainty = 0.01;
  in.capacity_As = kCapacityAs;
  return in;
}

// PackEnergy's running-sum integral against the fine trapezoids: inside one segment, across
// many, from and to the ends (held outside the table), reversed (0), in double and float.
TEST(PackEnergy, BetweenAnySocsAsTheFineSum) {
  const PackEnergy<double> d(kXcelsiorCharge40);
  const PackEnergy<float> f(kXcelsiorCharge40);
  const double pairs[][2] = {{0.1, 0.8}, {0.31, 0.32}, {0.0, 1.0}, {0.05, 0.95}, {0.5, 0.5001}, {0.2, 0.9}};
  for (const auto& ab : pairs) {
    const double want = by_hand_J(ab[0], ab[1]);
    EXPECT_NEAR(d.between_J(ab[0], ab[1], kCapacityAs), want, 1e-6 * want + 1e-3) << ab[0] << ".." << ab[1];
    const float got = f.between_J(static_cast<float>(ab[0]), static_cast<float>(ab[1]), static_cast<float>(kCapacityAs));
    EXPECT_NEAR(static_cast<double>(got), want, 2e-5 * by_hand_J(0.0, 1.0)) << ab[0] << ".." << ab[1];
    EXPECT_EQ(d.between_J(ab[1], ab[0], kCapacityAs), 0.0);
  }
  // Outside 0..1 the SoC is clamped: nothing beyond a full or an empty pack.
  EXPECT_NEAR(d.between_J(-0.5, 1.5, kCapacityAs), by_hand_J(0.0, 1.0), 1e-6 * by_hand_J(0.0, 1.0));
}

// A table from 0.1 to 0.9 (a vehicle file may give fewer points): its end values held outside.
TEST(PackEnergy, EndValuesHeldOutsideAShortTable) {
  VehicleParams p = kXcelsiorCharge40;
  auto& t = p.cell_ocv_vs_soc;
  for (std::size_t i = 0; i + 2 < t.size; ++i) {
    t.x[i] = t.x[i + 2];
    t.y[i] = t.y[i + 2];
  }
  t.size -= 4;  // 0.10 .. 0.90
  ASSERT_DOUBLE_EQ(t.x[0], 0.10);
  ASSERT_DOUBLE_EQ(t.x[t.size - 1], 0.90);
  const PackEnergy<double> e(p);
  const double n = static_cast<double>(p.cells_series);
  EXPECT_NEAR(e.between_J(0.0, 0.1, 1.0), 0.1 * t.y[0] * n, 1e-9);
  EXPECT_NEAR(e.between_J(0.9, 1.0, 1.0), 0.1 * t.y[t.size - 1] * n, 1e-9);
  double inside = 0;  // the fine sum over the short table
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) {
    const double a = 0.1 + 0.8 * i / steps, b = 0.1 + 0.8 * (i + 1) / steps;
    inside += 0.5 * (t(a) + t(b)) * n * (b - a);
  }
  EXPECT_NEAR(e.between_J(0.0, 1.0, 1.0), 0.1 * (t.y[0] + t.y[t.size - 1]) * n + inside, 1e-6 * inside);
}

TEST(RangePredictor, MeasuredRateAfterTheRampByHand) {
  const EstimatorConfig c;
  const RangePredictor<double> predict(kXcelsiorCharge40, c);
  const RangePrediction<double> r = predict(drive(20000.0, 5000.0, 4000.0));
  const double usable = by_hand_J(0.1, 0.8);
  EXPECT_NEAR(r.usable_kWh, usable / 3.6e6, 1e-3);
  EXPECT_NEAR(r.expected_kWh_per_km * 3600.0, 5000.0, 1e-3);  // integer mJ and um in the window
  EXPECT_NEAR(r.range_km, usable / 5000.0 / 1000.0, 1e-3);
  // Band: u = 3 % (trip and window agree, the model has no weight), SoC +- 1 %.
  EXPECT_NEAR(r.range_low_km, by_hand_J(0.1, 0.79) / (5000.0 * 1.03) / 1000.0, 1e-3);
  EXPECT_NEAR(r.range_high_km, by_hand_J(0.1, 0.81) / (5000.0 * 0.97) / 1000.0, 1e-3);
}

// 2 km of trip: w = 2 / 5 = 0.4 of the measured 6000 J/m, 0.6 of the model's 4000 J/m.
TEST(RangePredictor, BlendsTheModelOverTheRamp) {
  const EstimatorConfig c;
  const RangePredictor<double> predict(kXcelsiorCharge40, c);
  const RangePrediction<double> r = predict(drive(2000.0, 6000.0, 4000.0));
  const double expected = 0.4 * 6000.0 + 0.6 * 4000.0;
  EXPECT_NEAR(r.expected_kWh_per_km * 3600.0, expected, 1e-3);
  EXPECT_NEAR(r.model_kWh_per_km * 3600.0, 4000.0, 1e-3);
  EXPECT_NEAR(r.range_km, by_hand_J(0.1, 0.8) / expected / 1000.0, 1e-3);
  // u = (1 - w) |model - measured| / expected = 0.6 x 2000 / 4800 = 0.25
  EXPECT_NEAR(r.range_low_km, by_hand_J(0.1, 0.79) / (expected * 1.25) / 1000.0, 1e-3);
}

TEST(RangePredictor, BeforeAnyDistanceTheDefaultRateAndAWideBand) {
  const EstimatorConfig c;
  const RangePredictor<double> predict(kXcelsiorCharge40, c);
  const RangePrediction<double> r = predict(drive(0.0, 0.0, 0.0));
  EXPECT_NEAR(r.expected_kWh_per_km * 3600.0, c.window.default_consumption_J_m, 1e-9);
  EXPECT_NEAR(r.range_low_km, by_hand_J(0.1, 0.79) / (4320.0 * 1.3) / 1000.0, 1e-3);
}

// All of the model's regen clipped (limit 0: k = 1): clip = its regen per metre, half of it
// above the free SoC (the learnt knee given in the inputs) and all of it below come back.
TEST(RangePredictor, ClippedRegenComesBackBelowTheFreeSoc) {
  const EstimatorConfig c;
  const RangePredictor<double> predict(kXcelsiorCharge40, c);
  for (const double f : {0.8, 0.6, 0.45}) {
    RangeInputs<double> in = drive(20000.0, 5000.0, 4000.0, 0.9);
    in.window.model_regen_free_mJ = static_cast<std::int64_t>(20000.0 * 600.0 * 1e3);  // 600 J/m
    in.free_soc = f;
    const RangePrediction<double> r = predict(in);
    EXPECT_NEAR(r.regen_clipped_kWh_per_km * 3600.0, 600.0, 1e-3);
    const double range_m = by_hand_J(f, 0.9) / (5000.0 - 300.0) + by_hand_J(0.1, f) / (5000.0 - 600.0);
    EXPECT_NEAR(r.range_km, range_m / 1000.0, 1e-3) << "free SoC " << f;
  }
}

// The heater's power is the input's (HeaterLearner's), not the configuration's: on at 5 degC,
// rising 1 K / 600 s to heater_off_C (8 degC): 1800 s left, 6 kW x 1800 s = 10.8 MJ (the
// configured 10 kW would be 18 MJ); half the power, half the energy.
TEST(RangePredictor, HeaterEnergyAtThePowerGiven) {
  const EstimatorConfig c;
  const RangePredictor<double> predict(kXcelsiorCharge40, c);
  RangeInputs<double> in = drive(20000.0, 4000.0, 4000.0);
  in.heater.on = true;
  in.heater.temp_C = c.thermal.heater_off_C - 3.0;
  in.heater.slope_C_s = 1.0 / 600.0;
  in.heater_W = 6000.0;
  EXPECT_NEAR(predict(in).heater_remaining_kWh, 6000.0 * 1800.0 / 3.6e6, 1e-6);
  in.heater_W = 3000.0;
  EXPECT_NEAR(predict(in).heater_remaining_kWh, 3000.0 * 1800.0 / 3.6e6, 1e-6);
}

// Whatever the inputs, the predictor's own band holds its range and everything is finite:
// 20,000 pseudo-random input sets (PCG-style LCG, fixed seed), float.
TEST(RangePredictor, BandHoldsTheRangeBeforeAnySanitize) {
  const RangePredictor<float> predict(kXcelsiorCharge40, EstimatorConfig{});
  std::uint64_t x = 12345;
  const auto uniform = [&x](double lo, double hi) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(x >> 11) / 9007199254740992.0;
  };
  for (int k = 0; k < 20000; ++k) {
    RangeInputs<float> in;
    in.trip_m = static_cast<float>(uniform(0, 3e5));
    in.trip_J = static_cast<float>(in.trip_m * uniform(-2000, 20000));
    in.trip_heater_J = static_cast<float>(uniform(0, 0.2) * std::fabs(in.trip_J));
    in.trip_s = static_cast<float>(uniform(0, 4e4));
    const double wm = uniform(0, 2.1e4);
    in.window.distance_um = static_cast<std::int64_t>(wm * 1e6);
    in.window.energy_mJ = static_cast<std::int64_t>(wm * uniform(-2000, 20000) * 1e3);
    in.window.model_energy_mJ = static_cast<std::int64_t>(wm * uniform(0, 8000) * 1e3);
    in.window.aux_mJ = static_cast<std::int64_t>(wm * uniform(0, 3000) * 1e3);
    in.window.heater_mJ = static_cast<std::int64_t>(wm * uniform(0, 500) * 1e3);
    in.window.regen_mJ = static_cast<std::int64_t>(wm * uniform(0, 1000) * 1e3);
    in.window.model_regen_limit_mJ = static_cast<std::int64_t>(wm * uniform(0, 1000) * 1e3);
    in.window.model_regen_free_mJ = in.window.model_regen_limit_mJ + static_cast<std::int64_t>(wm * uniform(0, 1000) * 1e3);
    in.window.time_ms = static_cast<std::int64_t>(uniform(0, 4e3) * 1e3);
    in.route_valid = uniform(0, 1) < 0.3;
    in.route_distance_m = static_cast<float>(uniform(0, 3e4));
    in.route_consumption_J_m = static_cast<float>(uniform(-1000, 9000));
    in.soc = static_cast<float>(uniform(-0.05, 1.05));
    in.soc_uncertainty = static_cast<float>(uniform(0, 0.05));
    in.capacity_As = static_cast<float>(kCapacityAs * uniform(0.7, 1.05));
    in.heater.on = uniform(0, 1) < 0.3;
    in.heater.temp_C = static_cast<float>(uniform(-20, 15));
    in.heater.slope_C_s = static_cast<float>(uniform(-2e-3, 3e-3));
    in.heater.rise_C_s = static_cast<float>(uniform(0, 3e-3));
    in.heater.rise_prev_C_s = uniform(0, 1) < 0.5 ? 0.0f : static_cast<float>(uniform(0, 3e-3));
    in.heater.fall_C_s = uniform(0, 1) < 0.5 ? 0.0f : static_cast<float>(uniform(0, 1e-3));
    in.heater_W = static_cast<float>(uniform(0, 30000));
    const RangePrediction<float> r = predict(in);
    ASSERT_TRUE(std::isfinite(r.range_km) && std::isfinite(r.range_low_km) && std::isfinite(r.range_high_km)) << k;
    ASSERT_TRUE(std::isfinite(r.expected_kWh_per_km) && std::isfinite(r.usable_kWh)) << k;
    ASSERT_LE(r.range_low_km, r.range_km * (1 + 1e-6f)) << k;
    ASSERT_GE(r.range_high_km, r.range_km * (1 - 1e-6f)) << k;
    ASSERT_GE(r.range_km, 0.0f) << k;
  }
}

}  // namespace
}  // namespace busrange::estimator

namespace busrange::estimator {
namespace {

// The block ahead (issue 11), by hand: 8 km of the last pass's 10 km still to go (f = 0.8);
// its traction 25 MJ x the road behind's ratio 1.2 x f, plus the measured aux (10 kW over the
// window's 2000 s) over 8 km at the trip's mean speed (10 m/s, the trip > 5 km: all measured):
// 24 + 8 = 32 MJ. Its SoC: the model's own 3 pp for its 35 MJ, scaled. The range: the 8 km, then
// the rest of the usable energy at the look-back's rate (the same inputs without the block).
TEST(RangePredictorBlock, EnergyToTheBlocksEndCorrectedByWhatTheTripMeasured) {
  const RangePredictor<double> p(kXcelsiorCharge40, EstimatorConfig{});
  RangeInputs<double> in = drive(20000.0, 4000.0, 3800.0);
  in.window.aux_mJ = static_cast<std::int64_t>(10000.0 * 2000.0 * 1e3);
  const RangePrediction<double> look_back = p(in);
  in.block.valid = true;
  in.block.distance_m = 10000.0;
  in.block.traction_J = 25e6;
  in.block.energy_J = 35e6;
  in.block.time_s = 1000.0;
  in.block.ratio = 1.2;
  in.block.ratio_measured = true;
  in.block.start_soc = 0.8;
  in.block.end_soc = 0.77;
  in.block_to_go_m = 8000.0;
  const RangePrediction<double> r = p(in);
  ASSERT_TRUE(r.block_valid);
  EXPECT_EQ(r.basis, RangeBasis::kBlock);
  EXPECT_NEAR(r.block_energy_J, 32e6, 1.0);
  EXPECT_NEAR(r.block_end_soc, 0.8 - 0.03 * 32.0 / 35.0, 1e-9);
  const double usable_J = r.usable_kWh * 3.6e6;
  const double lb_rate = usable_J / (look_back.range_km * 1e3);
  EXPECT_NEAR(r.range_km, 8.0 + (usable_J - 32e6) / lb_rate * 1e-3, 1e-6);
  EXPECT_LE(r.range_low_km, r.range_km);
  EXPECT_GE(r.range_high_km, r.range_km);

  // The look-ahead found wrong: the block's 8 km at the rate measured behind (3500 J/m) + aux.
  in.block.lookahead_wrong = true;
  in.block.back_rate_J_m = 3500.0;
  const RangePrediction<double> w = p(in);
  EXPECT_EQ(w.basis, RangeBasis::kBlockLookBack);
  EXPECT_TRUE(w.block_lookback);
  EXPECT_NEAR(w.block_energy_J, 3500.0 * 8000.0 + 8e6, 1.0);

  // More than the pack holds: the range ends inside the block, at its rate.
  in.block.lookahead_wrong = false;
  in.soc = 0.12;
  const RangePrediction<double> low = p(in);
  const double usable_low_J = low.usable_kWh * 3.6e6;
  ASSERT_LT(usable_low_J, 32e6);
  EXPECT_NEAR(low.range_km, 8.0 * usable_low_J / 32e6, 1e-6);

  // The route's ratio not measured yet: the block at the look-back's rate.
  in.block.ratio_measured = false;
  const RangePrediction<double> unconfirmed = p(in);
  EXPECT_EQ(unconfirmed.basis, RangeBasis::kBlockLookBack);
  EXPECT_NEAR(unconfirmed.block_energy_J, 8000.0 * lb_rate, 1e-6 * 8000.0 * lb_rate);
  in.block.ratio_measured = true;

  // No pass yet: the look-back alone.
  in.block.valid = false;
  in.soc = 0.8;
  const RangePrediction<double> none = p(in);
  EXPECT_FALSE(none.block_valid);
  EXPECT_NEAR(none.range_km, look_back.range_km, 1e-9);
}

}  // namespace
}  // namespace busrange::estimator
