// Estimator unit tests on synthetic inputs, each checked against a hand computation.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/estimator/estimator.hpp"
#include "tests/unit/firmware/estimator/synthetic.hpp"

namespace busrange::estimator {
namespace {

using test::BusState;
using test::Driver;
using test::kDt;
using test::pack_ocv;
using test::record_for;

constexpr double kCapacityAs = 841.13 * 3600.0;

template <typename T>
Estimator<T> restored(double soc, const EstimatorConfig& c = {}, double capacity_As = kCapacityAs) {
  Estimator<T> est(kXcelsiorCharge40, c);
  const auto rec = record_for(soc, capacity_As);
  EXPECT_EQ(est.restore(Span<const std::uint8_t>(rec.data(), rec.size()), 0.0), Status::kOk);
  return est;
}

TEST(EstimatorSoc, CoulombCountingByHand) {
  auto est = restored<double>(0.8);
  BusState bus;
  bus[Signal::kBatteryCurrent] = 200.0;  // discharge, no rest
  bus[Signal::kBatteryVoltage] = 600.0;
  Driver<double> drv;
  const auto out = drv.run(est, bus, 360.0);
  // 200 A x 360 s = 72000 As out of 841.13 Ah.
  EXPECT_NEAR(out.soc, 0.8 - 72000.0 / kCapacityAs, 1e-9);
  EXPECT_EQ(out.current_source, CurrentSource::kBattery);
}

TEST(EstimatorSoc, ChargingIsCountedLikeAnyCurrent) {
  auto est = restored<float>(0.3);
  BusState bus;
  bus[Signal::kBatteryCurrent] = -300.0;  // depot charger
  bus[Signal::kBatteryVoltage] = 580.0;
  Driver<float> drv;
  const auto out = drv.run(est, bus, 600.0);
  EXPECT_NEAR(out.soc, 0.3 + 180000.0 / kCapacityAs, 2e-6);
  EXPECT_NEAR(out.regenerated_kWh, 580.0 * 300.0 * 600.0 / 3.6e6, 1e-3);
}

TEST(EstimatorSoc, RestCorrectionConvergesWithoutAJump) {
  EstimatorConfig c;
  auto est = restored<double>(0.8, c);
  BusState bus;
  bus[Signal::kBatteryCurrent] = 2.0;  // below the 5 A rest threshold
  bus[Signal::kBatteryVoltage] = pack_ocv(0.6) - 2.0 * 1.5e-3;  // true SoC 0.6 at 2 A
  Driver<double> drv;
  // Not yet rested: only Coulomb counting.
  auto out = drv.run(est, bus, c.rest.time_s - 1.0);
  EXPECT_FALSE(out.resting);
  EXPECT_NEAR(out.soc, 0.8 - 2.0 * (c.rest.time_s - 1.0) / kCapacityAs, 1e-9);
  double prev = out.soc;
  double max_step = 0;
  for (int k = 0; k < 30000; ++k) {  // 300 s = 10 time constants
    out = est.step(drv.inputs(bus), kDt);
    max_step = std::max(max_step, std::abs(out.soc - prev));
    prev = out.soc;
  }
  EXPECT_TRUE(out.resting);
  EXPECT_NEAR(out.soc, 0.6, 1e-4);
  // First-order blend: a tick moves at most dt / (tau + dt) of the 0.2 error.
  EXPECT_LE(max_step, 0.2 * kDt / (c.rest.ocv_blend_tau_s + kDt) + 1e-9);
  EXPECT_GT(max_step, 0.0);
}

TEST(EstimatorSoc, RestCorrectionInhibitedOutsideTheTableTemperature) {
  auto est = restored<double>(0.8);
  BusState bus;
  bus[Signal::kBatteryVoltage] = pack_ocv(0.6);
  bus[Signal::kBatteryTemperature] = -25.0;  // below rest.min_temp_C
  Driver<double> drv;
  const auto out = drv.run(est, bus, 900.0);
  EXPECT_TRUE(out.resting);
  EXPECT_FALSE(out.ocv_correcting);
  EXPECT_NEAR(out.soc, 0.8, 1e-9);
}

// Until a voltage (or a record) gives the SoC, it and the range are not valid.
TEST(EstimatorSoc, NoVoltageNoSoc) {
  Estimator<double> est(kXcelsiorCharge40, EstimatorConfig{});
  BusState bus;
  bus.present[index(Signal::kBatteryVoltage)] = false;
  bus.present[index(Signal::kPackVoltage)] = false;
  Driver<double> drv;
  const auto out = drv.run(est, bus, 2.0);
  EXPECT_FALSE(out.soc_valid);
  EXPECT_FALSE(out.range_valid);
  bus.present[index(Signal::kBatteryVoltage)] = true;
  const auto later = drv.run(est, bus, 0.1);
  EXPECT_TRUE(later.soc_valid);
  EXPECT_TRUE(later.range_valid);
}

TEST(EstimatorSoc, WithoutAStoredRecordTheFirstVoltageGivesTheSoc) {
  Estimator<double> est(kXcelsiorCharge40, EstimatorConfig{});
  BusState bus;
  bus[Signal::kBatteryVoltage] = pack_ocv(0.42);
  Driver<double> drv;
  EXPECT_NEAR(drv.run(est, bus, 0.1).soc, 0.42, 1e-6);
}

// A pack whose true capacity is 90 % of nominal: rest at 0.9, drive down to 0.5, rest,
// charge back to 0.9, rest, ... The voltage (link and pack meter) follows the true SoC.
TEST(EstimatorCapacity, RecoversAKnownCapacity) {
  EstimatorConfig c;
  c.rest.time_s = 60.0;  // short rests keep the test fast; the logic is the same
  const double true_As = 0.9 * kCapacityAs;
  auto est = restored<double>(0.9, c);
  const double dt = 0.1;  // coarser ticks keep the test fast; counting is exact anyway
  Driver<double> drv(c, dt);
  BusState bus;
  double true_soc = 0.9;
  const auto run = [&](double current, double seconds) {
    const auto n = static_cast<int>(seconds / dt + 0.5);
    for (int k = 0; k < n; ++k) {
      true_soc -= current * dt / true_As;
      bus[Signal::kBatteryCurrent] = current;
      bus[Signal::kBatteryVoltage] = pack_ocv(true_soc) - current * 1.5e-3;
      bus[Signal::kPackVoltage] = bus[Signal::kBatteryVoltage];
      est.step(drv.inputs(bus), dt);
    }
  };
  const double cycle_s = 0.4 * true_As / 800.0;  // 0.4 of SoC at 800 A
  for (int i = 0; i < 6; ++i) {
    run(0.0, 90.0);
    run(800.0, cycle_s);
    run(0.0, 90.0);
    run(-800.0, cycle_s);
  }
  run(0.0, 90.0);
  EXPECT_NEAR(est.outputs().soh, 0.9, 0.005);
  EXPECT_NEAR(est.outputs().soc, true_soc, 0.003);
}

// Issue 11: the ECU off while the bus charges, so no charge is counted and a day has no rest.
// A pack of 0.85 x nominal with twice the datasheet's R0 and an RC branch (1.6 mOhm, 80 s: a
// pack not the estimator's) drives laps of 25 min at 200 A with 5 min layovers at 15-25 A
// (the compressor switching) from SoC 0.95; the SoC starts from the key-on OCV. The layovers'
// OCV points hold the window from the key-on OCV open, and the end of the drive commits it:
// the capacity is learnt within 2 %. With layover points off (layover.current_A 0) nothing is.
TEST(EstimatorCapacity, LearntFromLayoversWithoutARestOrACountedCharge) {
  const auto day = [](const EstimatorConfig& c) {
    const double true_As = 0.85 * kCapacityAs;
    Estimator<float> est(kXcelsiorCharge40, c);
    const double dt = 0.1;
    Driver<float> drv(c, dt);
    BusState bus;
    double true_soc = 0.95, v_rc = 0.0;
    const auto run = [&](double current, double seconds) {
      const auto n = static_cast<int>(seconds / dt + 0.5);
      for (int k = 0; k < n; ++k) {
        const double i = current + ((k / 600) % 2 == 1 && current < 100.0 ? 10.0 : 0.0);  // a load step
        true_soc -= i * dt / true_As;
        v_rc += dt / 80.0 * (1.6e-3 * i - v_rc);
        bus[Signal::kBatteryCurrent] = i;
        bus[Signal::kBatteryVoltage] = pack_ocv(true_soc) - i * 3.0e-3 - v_rc;
        bus[Signal::kPackVoltage] = bus[Signal::kBatteryVoltage];
        est.step(drv.inputs(bus), static_cast<float>(dt));
      }
    };
    run(15.0, 10.0);  // key-on: the first voltage at rest is the window's anchor
    for (int lap = 0; lap < 6; ++lap) {
      run(200.0, 1500.0);
      run(15.0, 300.0);
    }
    EXPECT_FLOAT_EQ(est.outputs().soh, 1.0f);  // nothing before the end of the drive
    est.end_of_drive();
    EXPECT_LT(true_soc, 0.3);
    return static_cast<double>(est.capacity().soh());
  };
  EXPECT_NEAR(day(EstimatorConfig{}), 0.85, 0.02);
  EstimatorConfig off;
  off.layover.current_A = 0.0;
  EXPECT_DOUBLE_EQ(day(off), 1.0);
}

// Issue 11: R0 learnt from the pack meter's current steps (a pack at 2.5x the datasheet's R0,
// the current stepping 40 A <-> 290 A each second), then used by the model's battery: its
// power limit is the one of a battery with the learnt R0, no longer the datasheet's.
TEST(EstimatorResistance, LearntFromStepsFeedsTheModelsPowerLimit) {
  const EstimatorConfig c;
  auto est = restored<float>(0.6, c);
  Driver<float> drv(c);
  BusState bus;
  const double r_true = 2.5 * kXcelsiorCharge40.r_discharge_ohm;
  const float soc = 0.6f;
  const float datasheet_limit = model::Battery<float>(kXcelsiorCharge40).limits(soc).max_power_W;
  EXPECT_FLOAT_EQ(est.bus().battery().limits(soc).max_power_W, datasheet_limit);
  double true_soc = 0.6;
  for (int k = 0; k < 12000; ++k) {  // 120 s
    const double i = (k / 100) % 2 == 0 ? 40.0 : 290.0;
    true_soc -= i * kDt / kCapacityAs;
    bus[Signal::kBatteryCurrent] = i;
    bus[Signal::kBatteryVoltage] = pack_ocv(true_soc) - r_true * i;
    bus[Signal::kPackVoltage] = bus[Signal::kBatteryVoltage];
    EstimatorInputs<float> in = drv.inputs(bus);
    in.pack_abs_current_A = static_cast<float>(i);
    est.step(in, static_cast<float>(kDt));
  }
  ASSERT_TRUE(est.resistance().learnt());
  EXPECT_NEAR(est.resistance().r0_ohm(), r_true, 0.03 * r_true);
  VehicleParams learnt = kXcelsiorCharge40;
  learnt.r_discharge_ohm = static_cast<double>(est.resistance().r0_ohm());
  learnt.r_charge_ohm = learnt.r_discharge_ohm;
  const float expected = model::Battery<float>(learnt).limits(soc).max_power_W;
  EXPECT_FLOAT_EQ(est.bus().battery().limits(soc).max_power_W, expected);
  EXPECT_LT(expected, datasheet_limit - 1000.0f);  // the sag of 2.25 mOhm more at 700 A: 1.1 kW
}

TEST(EstimatorCapacity, SmallSocSwingsDoNotUpdateIt) {
  EstimatorConfig c;
  c.rest.time_s = 60.0;
  auto est = restored<double>(0.8, c);
  Driver<double> drv(c);
  BusState bus;
  bus[Signal::kBatteryVoltage] = pack_ocv(0.8);
  drv.run(est, bus, 90.0);
  bus[Signal::kBatteryCurrent] = 600.0;
  drv.run(est, bus, 0.05 * kCapacityAs / 600.0);  // only 5 % of SoC
  bus[Signal::kBatteryCurrent] = 0.0;
  bus[Signal::kBatteryVoltage] = pack_ocv(0.70);  // would say a much smaller pack
  const auto out = drv.run(est, bus, 90.0);
  EXPECT_DOUBLE_EQ(out.soh, 1.0);
}

// Independent: a fine midpoint sum of the pack OCV from the reserve to the SoC.
double usable_by_hand_J(double soc) {
  double e = 0;
  const int n = 100000;
  const double ds = (soc - 0.10) / n;
  for (int i = 0; i < n; ++i) e += pack_ocv(0.10 + (i + 0.5) * ds) * ds;
  return e * kCapacityAs;
}

TEST(EstimatorRange, UsableEnergyOverDefaultConsumptionBeforeAnyDistance) {
  EstimatorConfig c;
  auto est = restored<double>(0.8, c);
  BusState bus;
  bus[Signal::kBatteryCurrent] = 20.0;
  Driver<double> drv(c);
  const auto out = drv.run(est, bus, 0.01);
  const double usable = usable_by_hand_J(out.soc);
  EXPECT_NEAR(out.usable_kWh, usable / 3.6e6, 1e-3);
  EXPECT_NEAR(out.range_km, usable / c.window.default_consumption_J_m / 1000.0, 1e-3);
  EXPECT_NEAR(est.energy_between_J(0.1, 0.1), 0.0, 1e-9);
}

TEST(EstimatorRange, BlendOfMeasuredAndModelRate) {
  EstimatorConfig c;
  c.window.range_period_s = 0.0;  // predicted every tick: the last tick's state is checked
  auto est = restored<double>(0.9, c);
  BusState bus;
  bus[Signal::kVehicleSpeed] = 10.0;
  bus[Signal::kBatteryCurrent] = 100.0;
  bus[Signal::kBatteryVoltage] = 600.0;  // 60 kW at 10 m/s: 6000 J/m = 1.667 kWh/km
  Driver<double> drv(c);
  const auto out = drv.run(est, bus, 200.0);  // 2 km
  EXPECT_NEAR(out.distance_km, 2.0, 1e-3);
  EXPECT_NEAR(out.trip_kWh_per_km, 6000.0 / 3600.0, 1e-3);
  EXPECT_NEAR(out.window_kWh_per_km, 6000.0 / 3600.0, 1e-3);
  // The measured rate (trip and window agree here) takes over from the model over
  // measured_ramp_m of trip distance.
  const double w = c.window.measured_weight_max * 2000.0 / c.window.measured_ramp_m;
  const double expected_J_m = w * 6000.0 + (1 - w) * out.model_kWh_per_km * 3600.0;
  EXPECT_NEAR(out.expected_kWh_per_km * 3600.0, expected_J_m, 1.0);
  EXPECT_NEAR(out.range_km, usable_by_hand_J(out.soc) / expected_J_m / 1000.0, 0.05);
  EXPECT_LE(out.range_low_km, out.range_km);
  EXPECT_GE(out.range_high_km, out.range_km);
  EXPECT_LT(out.range_low_km, out.range_high_km);
}

// The range is predicted every window.range_period_s and held between: a drive at a steady
// 60 kW moves the trip every tick, the range only at the period.
TEST(EstimatorRange, PredictedAtItsPeriodAndHeldBetween) {
  EstimatorConfig c;
  c.window.range_period_s = 1.0;
  auto est = restored<double>(0.9, c);
  BusState bus;
  bus[Signal::kVehicleSpeed] = 10.0;
  bus[Signal::kBatteryCurrent] = 100.0;
  bus[Signal::kBatteryVoltage] = 600.0;
  Driver<double> drv(c);
  drv.run(est, bus, 60.0);
  int changes = 0, ticks = 0;
  double last = est.outputs().range_km, last_distance = est.outputs().distance_km;
  for (; ticks < 500; ++ticks) {  // 5 s
    const auto& o = drv.run(est, bus, kDt);
    EXPECT_GT(o.distance_km, last_distance);  // the trip moves every tick
    last_distance = o.distance_km;
    if (o.range_km != last) ++changes;
    last = o.range_km;
  }
  EXPECT_GE(changes, 4);
  EXPECT_LE(changes, 6);
  // Every tick with the period 0.
  EstimatorConfig every = c;
  every.window.range_period_s = 0.0;
  auto est0 = restored<double>(0.9, every);
  Driver<double> drv0(every);
  drv0.run(est0, bus, 60.0);
  changes = 0;
  last = est0.outputs().range_km;
  for (int k = 0; k < 100; ++k) {
    const auto& o = drv0.run(est0, bus, kDt);
    if (o.range_km != last) ++changes;
    last = o.range_km;
  }
  EXPECT_EQ(changes, 100);
}

// An SoC jump is predicted at once: a record of 0.9 after a long rest, the pack at the OCV of
// 0.6. The power-up OCV point waits for the pack meter (soc.init_refine_s); when its first
// frame comes, the SoC goes to 0.6 and the range follows in that tick, not at the next period.
TEST(EstimatorRange, PredictedAtOnceWhenTheSocJumps) {
  EstimatorConfig c;
  c.window.range_period_s = 10.0;
  Estimator<double> est(kXcelsiorCharge40, c);
  const auto rec = record_for(0.9);
  ASSERT_EQ(est.restore(Span<const std::uint8_t>(rec.data(), rec.size()), 8 * 3600.0), Status::kOk);
  BusState bus;
  bus[Signal::kVehicleSpeed] = 0.0;
  bus[Signal::kBatteryCurrent] = 0.0;
  bus[Signal::kBatteryVoltage] = pack_ocv(0.6);
  Driver<double> drv(c);
  const auto before = drv.run(est, bus, 0.5);
  ASSERT_GT(before.soc, 0.85);
  ASSERT_GT(before.range_km, 0.0);
  bus[Signal::kPackVoltage] = pack_ocv(0.6);
  EstimatorOutputs<double> o = before;
  for (int k = 0; k < 100 && !(o.soc < 0.65); ++k) o = drv.run(est, bus, kDt);
  ASSERT_LT(o.soc, 0.65) << "no power-up OCV point";
  EXPECT_NEAR(o.usable_kWh * 3.6e6, est.energy_between_J(kXcelsiorCharge40.reserve_soc, o.soc), 1e3);
  EXPECT_LT(o.range_km, 0.7 * before.range_km);
}

TEST(EstimatorRange, BandContainsThePointEstimateThroughAVaryingDrive) {
  auto est = restored<float>(0.9);
  Driver<float> drv;
  BusState bus;
  for (int k = 0; k < 200000; ++k) {  // 2000 s of a stop-and-go pattern
    const double phase = std::fmod(k * kDt, 60.0);
    bus[Signal::kVehicleSpeed] = phase < 40 ? 12.0 * std::sin(phase / 40.0 * 3.14159) : 0.0;
    bus[Signal::kBatteryCurrent] = phase < 20 ? 250.0 : (phase < 40 ? -120.0 : 12.0);
    bus[Signal::kBatteryVoltage] = 590.0 - 0.3 * bus[Signal::kBatteryCurrent];
    est.step(drv.inputs(bus), static_cast<float>(kDt));
    // Before sanitize (which would force the order): the estimator's own band.
    const auto& out = est.raw_outputs();
    ASSERT_LE(out.range_low_km, out.range_km) << k;
    ASSERT_GE(out.range_high_km, out.range_km) << k;
    ASSERT_TRUE(std::isfinite(out.range_km));
  }
}

// The heater settings the hand computations below use (not the defaults: docs/config.md).
EstimatorConfig heater_config() {
  EstimatorConfig c;
  c.thermal.heater_W = 6000.0;
  c.thermal.heater_on_C = 5.0;
  c.thermal.heater_off_C = 10.0;
  c.thermal.pack_heat_capacity_J_K = 2.6e6;
  return c;
}

// Battery heater (config: 6 kW, on below 5 degC, off above 10 degC). 60 kW at 10 m/s with
// 10 A x 600 V = 6 kW of aux, all of it the heater; the pack warms from 0 degC at 1 K per
// 300 s. At 2000 s: T = 6.667 degC, slope over the ring 1/300 K/s, so the heater has
// (10 - 6.667) x 300 = 1000 s left = 6 MJ. Base rate (no heater): 54 kW / 10 m/s =
// 5400 J/m. Range = (usable - 6 MJ) / 5400 J/m (it lasts longer than the heater's 10 km).
TEST(EstimatorRange, HeaterEnergyIsSpentFirstThenTheBaseRate) {
  EstimatorConfig c = heater_config();
  auto est = restored<double>(0.9, c);
  Driver<double> drv(c);
  BusState bus;
  bus[Signal::kVehicleSpeed] = 10.0;
  bus[Signal::kBatteryCurrent] = 100.0;
  bus[Signal::kBatteryVoltage] = 600.0;
  bus[Signal::kAuxInverterCurrent] = 10.0;
  EstimatorOutputs<double> out;
  const int n = static_cast<int>(2000.0 / kDt + 0.5);
  for (int k = 0; k < n; ++k) {
    bus[Signal::kBatteryTemperature] = (k * kDt) / 300.0;
    out = est.step(drv.inputs(bus), kDt);
  }
  ASSERT_TRUE(out.heater_on);
  EXPECT_NEAR(out.heater_remaining_kWh, 6.0e6 / 3.6e6, 0.01);
  EXPECT_NEAR(out.window_kWh_per_km, 6000.0 / 3600.0, 1e-3);  // the measured total, heater in it
  const double usable = usable_by_hand_J(out.soc);
  EXPECT_NEAR(out.range_km, (usable - 6.0e6) / 5400.0 / 1000.0, 0.05);
  EXPECT_LE(out.range_low_km, out.range_km);
  EXPECT_GE(out.range_high_km, out.range_km);
  // Warm: above heater_off_C the heater is off and nothing is booked to it any more.
  for (int k = n; k < n + static_cast<int>(1500.0 / kDt); ++k) {
    bus[Signal::kBatteryTemperature] = (k * kDt) / 300.0;
    out = est.step(drv.inputs(bus), kDt);
  }
  EXPECT_FALSE(out.heater_on);
  EXPECT_EQ(out.heater_remaining_kWh, 0.0);
}

// No heater below heater_on_C without a rise: a cold pack that does not warm is not heated.
TEST(EstimatorRange, ColdPackThatDoesNotWarmHasNoHeater) {
  EstimatorConfig c = heater_config();
  auto est = restored<float>(0.9, c);
  Driver<float> drv(c);
  BusState bus;
  bus[Signal::kVehicleSpeed] = 10.0;
  bus[Signal::kBatteryCurrent] = 100.0;
  bus[Signal::kBatteryVoltage] = 600.0;
  bus[Signal::kAuxInverterCurrent] = 10.0;
  bus[Signal::kBatteryTemperature] = -5.0;
  // Until the ring (30 min) is full the heater is taken as on; after 4000 s the 20 km
  // window (the last 2000 s) is all after that.
  const auto out = drv.run(est, bus, 4000.0);
  EXPECT_FALSE(out.heater_on);
  EXPECT_EQ(out.heater_remaining_kWh, 0.0f);
  // Base rate = total: 6000 J/m (the 6 kW aux is base aux now).
  EXPECT_NEAR(out.expected_kWh_per_km * 3600.0, 6000.0, 6.0);
}

// The heater cycles (on below heater_on_C, off above heater_off_C): its mean power ahead.
// 60 kW at 10 m/s, 6 kW of it the heater (10 A x 600 V of aux); the pack warms from 0 degC
// at 1 K per 600 s (6 K/h) up to 11 degC at 6600 s, then the heater is off (54 kW, no aux)
// and it cools at 1 K per 1200 s.
//  - At 3000 s (first phase, no cooling seen yet): T = 5 degC, the heater has
//    (10 - 5) x 600 = 3000 s = 18 MJ left; the cycles to come at the pack's heat loss
//    6000 - 2.6 MJ/K / 600 s = 1666.7 W, at 10 m/s = 166.67 J/m on the base 5400 J/m:
//    range = (usable - 18 MJ) / 5566.67 J/m.
//  - At 9600 s (off, ring and window all cooling): duty = (1/1200) / (1/600 + 1/1200) = 1/3,
//    2000 W = 200 J/m: range = usable / 5600 J/m.
TEST(EstimatorRange, CyclingHeaterMeanPowerFromItsSlopes) {
  EstimatorConfig c = heater_config();
  auto est = restored<double>(0.9, c);
  Driver<double> drv(c);
  BusState bus;
  bus[Signal::kVehicleSpeed] = 10.0;
  bus[Signal::kBatteryCurrent] = 100.0;
  bus[Signal::kBatteryVoltage] = 600.0;
  bus[Signal::kAuxInverterCurrent] = 10.0;
  EstimatorOutputs<double> out;
  const auto temp_at = [](double t) { return t <= 6600.0 ? t / 600.0 : 11.0 - (t - 6600.0) / 1200.0; };
  int k = 0;
  const auto run_to = [&](double t_end) {
    for (; k * kDt < t_end - 0.5 * kDt; ++k) {
      const double t = k * kDt;
      const bool on = t <= 6600.0;
      bus[Signal::kBatteryCurrent] = on ? 100.0 : 90.0;
      bus[Signal::kAuxInverterCurrent] = on ? 10.0 : 0.0;
      bus[Signal::kBatteryTemperature] = temp_at(t);
      out = est.step(drv.inputs(bus), kDt);
    }
  };
  run_to(3000.0);
  ASSERT_TRUE(out.heater_on);
  EXPECT_NEAR(out.heater_remaining_kWh, 18.0e6 / 3.6e6, 0.01);
  EXPECT_NEAR(out.heater_cycle_kW, 6.0 - 2.6e3 / 600.0, 1e-3);
  EXPECT_NEAR(out.range_km, (usable_by_hand_J(out.soc) - 18.0e6) / (5400.0 + 1666.667 / 10.0) / 1000.0, 0.05);
  run_to(9600.0);
  ASSERT_FALSE(out.heater_on);
  EXPECT_NEAR(out.heater_cycle_kW, 2.0, 1e-3);
  EXPECT_EQ(out.heater_remaining_kWh, 0.0);
  EXPECT_NEAR(out.range_km, usable_by_hand_J(out.soc) / 5600.0 / 1000.0, 0.05);
  EXPECT_LE(out.range_low_km, out.range_km);
  EXPECT_GE(out.range_high_km, out.range_km);
}

// The BMS acts on its own sensor: a reading up to heater_temp_tol_C above heater_on_C
// latches the rule, so a pack at 5.5 degC on our sensor that warms is heated.
TEST(EstimatorRange, HeaterSeenThroughAnOffsetSensor) {
  EstimatorConfig c = heater_config();
  auto est = restored<float>(0.9, c);
  Driver<float> drv(c);
  BusState bus;
  bus[Signal::kVehicleSpeed] = 10.0;
  bus[Signal::kBatteryCurrent] = 100.0;
  bus[Signal::kBatteryVoltage] = 600.0;
  bus[Signal::kAuxInverterCurrent] = 10.0;
  bus[Signal::kBatteryTemperature] = 5.5;
  const auto out = drv.run(est, bus, 10.0);
  EXPECT_TRUE(out.heater_on);  // ring not full: taken as rising
  c.thermal.heater_temp_tol_C = 0.0;
  auto est0 = restored<float>(0.9, c);
  Driver<float> drv0(c);
  EXPECT_FALSE(drv0.run(est0, bus, 10.0).heater_on);
}

// An estimator at SoC 0.5 on a flat 10 km route at 8 m/s, and the bus standing 6000 m before
// its end (the route tests below).
Estimator<double> on_flat_route(const EstimatorConfig& c) {
  auto est = restored<double>(0.5, c);
  RouteProfile route;
  EXPECT_EQ(route.add({0.0, 8.0, 0.0}), Status::kOk);
  EXPECT_EQ(route.add({10000.0, 8.0, 0.0}), Status::kOk);
  EXPECT_EQ(est.set_route(route), Status::kOk);
  return est;
}
BusState standing_6000_m_before_the_end() {
  BusState bus;
  bus[Signal::kVehicleSpeed] = 0.0;
  bus[Signal::kBatteryVoltage] = 550.0;
  bus[Signal::kRouteDistanceToGo] = 6000.0;
  return bus;
}

// The route's time slice: route.quota steps on one tick in route.every_ticks. 6000 m to go is
// 300 steps of 20 m: with 1 step every 3rd tick the pass ends on tick 900, not before.
TEST(EstimatorRoute, OneSliceEveryFewTicks) {
  for (const std::uint32_t every : {1u, 3u}) {
    EstimatorConfig c;
    c.route.quota = 1;
    c.route.every_ticks = every;
    auto est = on_flat_route(c);
    const BusState bus = standing_6000_m_before_the_end();
    Driver<double> drv(c);
    const int ticks = 300 * static_cast<int>(every);
    EXPECT_FALSE(drv.run(est, bus, (ticks - 1) * kDt).route_valid) << "every " << every;
    EXPECT_TRUE(drv.run(est, bus, kDt).route_valid) << "every " << every;
  }
}

TEST(EstimatorRoute, FlatConstantSpeedByHand) {
  EstimatorConfig c;
  auto est = on_flat_route(c);
  BusState bus = standing_6000_m_before_the_end();
  bus[Signal::kAuxInverterCurrent] = 10.0;  // aux: 10 A x 550 V = 5.5 kW
  Driver<double> drv(c);
  // 6000 m / 20 m = 300 steps, route.quota (1) every route.every_ticks (2): 600 ticks. Give it 8 s.
  const auto out = drv.run(est, bus, 8.0);
  ASSERT_TRUE(out.route_valid);
  // By hand: at constant speed the model draws one current I for 6000 m / 8 m/s = 750 s.
  model::ModelInputs<double> mi;
  mi.speed_m_s = 8.0;
  mi.aux_power_W = 5500.0;
  const double i = est.bus().step(mi, 0.5).battery_current_A;
  EXPECT_GT(i, 20.0);
  const double soc_now = out.soc;  // the pass started at (about) this SoC
  EXPECT_NEAR(out.route_end_soc, soc_now - i * 750.0 / kCapacityAs, 2e-4);  // SoC changes OCV a bit
  EXPECT_TRUE(out.route_can_complete);

  // A route far beyond the battery cannot be completed.
  RouteProfile long_route;
  ASSERT_EQ(long_route.add({0.0, 8.0, 0.04}), Status::kOk);  // 4 % uphill all the way
  ASSERT_EQ(long_route.add({190000.0, 8.0, 0.04}), Status::kOk);
  ASSERT_EQ(est.set_route(long_route), Status::kOk);
  bus[Signal::kRouteDistanceToGo] = 190000.0;
  const auto out2 = drv.run(est, bus, 200.0);  // 9500 steps, one every 2nd tick: 19000 ticks
  ASSERT_TRUE(out2.route_valid);
  EXPECT_FALSE(out2.route_can_complete);
  EXPECT_LT(out2.route_end_soc, 0.1);
}

// The model's step takes the grade of the route where the bus is: on a route rising 0.02 then
// 0.06 (linear between 1000 and 2000 m), 1500 m along (4500 m to go of 6000) the grade is 0.04:
// the modelled current at 8 m/s is the level model's at grade 0.04.
TEST(EstimatorRoute, TheModelTakesTheRoutesGradeWhereTheBusIs) {
  EstimatorConfig c;
  RouteProfile route;
  ASSERT_EQ(route.add({0.0, 8.0, 0.02}), Status::kOk);
  ASSERT_EQ(route.add({1000.0, 8.0, 0.02}), Status::kOk);
  ASSERT_EQ(route.add({2000.0, 8.0, 0.06}), Status::kOk);
  ASSERT_EQ(route.add({6000.0, 8.0, 0.06}), Status::kOk);
  BusState bus;
  bus[Signal::kVehicleSpeed] = 8.0;
  bus[Signal::kBatteryVoltage] = 550.0;
  bus[Signal::kAuxInverterCurrent] = 10.0;
  bus[Signal::kRouteDistanceToGo] = 4500.0;
  auto est = restored<double>(0.5, c);
  ASSERT_EQ(est.set_route(route), Status::kOk);
  Driver<double> drv(c);
  const auto out = drv.run(est, bus, 5.0);  // constant speed: the acceleration settles at 0
  model::ModelInputs<double> mi;
  mi.speed_m_s = 8.0;
  mi.aux_power_W = 5500.0;
  mi.grade = 0.04;
  EXPECT_NEAR(out.model_current_A, est.bus().step(mi, out.soc).battery_current_A, 0.05);
  mi.grade = 0.0;
  EXPECT_GT(out.model_current_A, est.bus().step(mi, out.soc).battery_current_A + 50.0);  // not level
  // Without a route (distance to go 0) the road is level.
  bus[Signal::kRouteDistanceToGo] = 0.0;
  const auto level = drv.run(est, bus, 1.0);
  EXPECT_NEAR(level.model_current_A, est.bus().step(mi, level.soc).battery_current_A, 0.05);
}

TEST(EstimatorRoute, ProfileRejectsBadPoints) {
  RouteProfile r;
  EXPECT_EQ(r.add({0.0, 5.0, 0.0}), Status::kOk);
  EXPECT_EQ(r.add({0.0, 5.0, 0.0}), Status::kInvalidArgument);
  EXPECT_EQ(r.add({10.0, -1.0, 0.0}), Status::kInvalidArgument);
  EXPECT_EQ(r.add({10.0, NAN, 0.0}), Status::kInvalidArgument);
  for (std::size_t i = 1; i < kRouteCapacity; ++i) EXPECT_EQ(r.add({10.0 * i, 5.0, 0.0}), Status::kOk);
  EXPECT_EQ(r.add({1e6, 5.0, 0.0}), Status::kFull);
}

TEST(EstimatorAccel, FilteredAtTheSpeedRateAndHeldBetweenSamples) {
  EstimatorConfig c;
  auto est = restored<double>(0.8, c);
  Driver<double> drv(c);
  BusState bus;
  bus[Signal::kBatteryCurrent] = 50.0;
  double prev_accel = 0;
  double speed = 0;
  for (int k = 0; k < 1000; ++k) {  // 1 m/s^2 ramp, sampled every 100 ms
    if (k % 10 == 0) speed = k * kDt;
    bus[Signal::kVehicleSpeed] = speed;
    const auto out = est.step(drv.inputs(bus), kDt);
    if (k % 10 != 0) {
      ASSERT_EQ(out.accel_m_s2, prev_accel) << k;  // held
    }
    prev_accel = out.accel_m_s2;
  }
  EXPECT_NEAR(prev_accel, 1.0, 1e-3);  // the low-pass has settled after 10 s (20 tau)
}

// Regen clipped by the BMS charge limit. Three estimators see the same stop-and-go drive
// (measured current: +200 A accelerating, -100 A braking): without a limit on the bus
// (plain), with a limit of 0 A (all the model's regen clipped) and with the vehicle's
// max_charge_current_A (nothing clipped). With 0 A: k = 1 (no model regen at the limit),
// clip = model regen at full efficiency per km (> 0), and the range is the split of the
// usable energy at clip_free_soc: above / (b - clip/2) + below / (b - clip), b = the
// plain estimator's rate. With the free limit the range is the plain one.
TEST(EstimatorRange, ClippedRegenComesBackBelowTheFreeSoc) {
  const EstimatorConfig c = [] {
    EstimatorConfig e;
    e.window.range_period_s = 0.0;  // predicted every tick: the last tick's state is checked
    return e;
  }();
  Estimator<double> plain(kXcelsiorCharge40, c), zero(kXcelsiorCharge40, c), free_limit(kXcelsiorCharge40, c);
  for (auto* e : {&plain, &zero, &free_limit}) {
    const auto rec = record_for(0.9);
    ASSERT_EQ(e->restore(Span<const std::uint8_t>(rec.data(), rec.size()), 0.0), Status::kOk);
  }
  Driver<double> drv;
  BusState bus;
  bus[Signal::kBatteryVoltage] = pack_ocv(0.9);
  EstimatorOutputs<double> o_plain{}, o_zero{}, o_free{};
  int tick = 0;
  for (int cycle = 0; cycle < 20; ++cycle) {
    for (int k = 0; k < 4000; ++k, ++tick) {
      const double t = k * kDt;  // 0-20 s: 0 -> 15 m/s; 20-30 s: 15; 30-40 s: 15 -> 0
      const double v = t < 20 ? 0.75 * t : (t < 30 ? 15.0 : 15.0 - 1.5 * (t - 30));
      bus[Signal::kVehicleSpeed] = v;
      bus[Signal::kBatteryCurrent] = t < 20 ? 200.0 : (t < 30 ? 80.0 : -100.0);
      bus[Signal::kMotorInverterCurrent] = bus[Signal::kBatteryCurrent] - 10.0;
      bus[Signal::kAuxInverterCurrent] = 10.0;
      EstimatorInputs<double> in = drv.inputs(bus);
      o_plain = plain.step(in, kDt);
      in.charge_limit_A = SignalSample<double>{0.0, tick % 10 == 0, true, 0.0};
      o_zero = zero.step(in, kDt);
      in.charge_limit_A.value = kXcelsiorCharge40.max_charge_current_A;
      o_free = free_limit.step(in, kDt);
    }
  }
  ASSERT_GT(o_plain.distance_km, 6.0);
  EXPECT_EQ(o_plain.regen_clipped_kWh_per_km, 0.0);
  EXPECT_EQ(o_free.regen_clipped_kWh_per_km, 0.0);
  EXPECT_NEAR(o_free.range_km, o_plain.range_km, 1e-9);
  EXPECT_DOUBLE_EQ(o_zero.regen_clip_ratio, 1.0);
  ASSERT_GT(o_zero.regen_clipped_kWh_per_km, 0.01);
  const double b = o_plain.expected_kWh_per_km * 3600.0;  // J/m
  const double clip = o_zero.regen_clipped_kWh_per_km * 3600.0;
  ASSERT_LT(clip, 0.5 * b + 1e-9);
  const double soc = o_zero.soc;
  ASSERT_GT(soc, c.regen_clip.free_soc);
  const double above = zero.energy_between_J(c.regen_clip.free_soc, soc);
  const double below = zero.energy_between_J(kXcelsiorCharge40.reserve_soc, c.regen_clip.free_soc);
  const double expect_m = above / (b - 0.5 * clip) + below / (b - clip);
  EXPECT_NEAR(o_zero.range_km * 1000.0, expect_m, 1e-6 * expect_m);
  EXPECT_GT(o_zero.range_km, o_plain.range_km);
  EXPECT_NEAR(o_zero.expected_kWh_per_km * 3600.0, (above + below) / expect_m, 1e-6 * b);
  // The band also covers half of the correction.
  EXPECT_GE(o_zero.range_km - o_zero.range_low_km, 0.0);
}

}  // namespace
}  // namespace busrange::estimator
