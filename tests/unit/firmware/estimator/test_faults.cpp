// Faults (faults.hpp and the estimator's use of it): each flagged within 4 cycle times of the
// last good frame, with its own counter; outputs finite before sanitize; a non-finite value
// sanitize catches is counted and marks the range invalid; the current source falls back in
// the stated order.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware/estimator/estimator.hpp"
#include "tests/unit/firmware/estimator/synthetic.hpp"

namespace busrange::estimator {
namespace {

using test::BusState;
using test::Driver;
using test::kDt;
using test::record_for;

Estimator<double> restored(double soc, const EstimatorConfig& c = {}) {
  Estimator<double> est(kXcelsiorCharge40, c);
  const auto rec = record_for(soc);
  EXPECT_EQ(est.restore(Span<const std::uint8_t>(rec.data(), rec.size()), 0.0), Status::kOk);
  return est;
}

void expect_finite(const EstimatorOutputs<double>& o) {
  for (double v : {o.soc, o.soc_model, o.capacity_Ah, o.soh, o.battery_current_A, o.model_current_A,
                   o.battery_voltage_V, o.accel_m_s2, o.consumed_kWh, o.regenerated_kWh, o.distance_km,
                   o.trip_kWh_per_km, o.window_kWh_per_km, o.model_kWh_per_km, o.expected_kWh_per_km,
                   o.usable_kWh, o.range_km, o.range_low_km, o.range_high_km, o.route_end_soc}) {
    ASSERT_TRUE(std::isfinite(v));
  }
  EXPECT_GE(o.soc, 0.0);
  EXPECT_LE(o.soc, 1.0);
  EXPECT_LE(o.range_km, 5000.0);
}

class StaleSignal : public ::testing::TestWithParam<Signal> {};

TEST_P(StaleSignal, FlaggedAfterThreeAndWithinFourCycles) {
  const Signal s = GetParam();
  const EstimatorConfig c;
  const double cycle = c.faults.signals[index(s)].cycle_s;
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  bus[Signal::kVehicleSpeed] = 5.0;
  bus[Signal::kBatteryCurrent] = 50.0;
  bus[Signal::kMotorInverterCurrent] = 40.0;
  bus[Signal::kAuxInverterCurrent] = 10.0;
  bus[Signal::kRouteDistanceToGo] = 1000.0;
  // Ticks 0..200: the last one (200) is a multiple of every cycle, so all signals are sent.
  auto out = drv.run(est, bus, 2.0 + kDt);
  EXPECT_EQ(out.faults & fault_bit(s, SignalFault::kStale), 0u);
  bus.present[index(s)] = false;
  double flagged_after = -1;
  for (int k = 1; k <= static_cast<int>(5 * cycle / kDt); ++k) {
    out = drv.run(est, bus, kDt);
    if (flagged_after < 0 && (out.faults & fault_bit(s, SignalFault::kStale)) != 0) flagged_after = k * kDt;
    expect_finite(out);
  }
  EXPECT_GT(flagged_after, 3 * cycle - 1e-9) << to_string(s);
  EXPECT_LE(flagged_after, 4 * cycle + 1e-9) << to_string(s);
  EXPECT_EQ(est.counters().signal[index(s)][0], 1u);
  // Another signal is unaffected.
  const Signal other = s == Signal::kBatteryVoltage ? Signal::kVehicleSpeed : Signal::kBatteryVoltage;
  EXPECT_EQ(out.faults & fault_bit(other, SignalFault::kStale), 0u);
}

INSTANTIATE_TEST_SUITE_P(EverySignal, StaleSignal,
                         ::testing::Values(Signal::kVehicleSpeed, Signal::kBatteryCurrent, Signal::kBatteryVoltage,
                                           Signal::kBatteryTemperature, Signal::kMotorInverterCurrent,
                                           Signal::kAuxInverterCurrent, Signal::kRouteDistanceToGo));

// The age starts at the frame's own timestamp: a 100 ms signal whose frame was 0.255 s
// old when the tick took it is stale (age > 3 x 0.1 s) on the 5th 10 ms tick after
// (0.255 + 0.05 = 0.305), not on the 4th (0.295); counted from the tick it would be the
// 30th-31st. A negative or NaN age counts as 0.
TEST(SignalMonitorAge, StaleCountedFromTheFrameTimestamp) {
  SignalMonitor<double> m(SignalLimits{0.1, 0.0, 40.0, 0.0});
  SignalSample<double> s{5.0, true, true, 0.255};
  m.update(s, 0.01);
  ASSERT_TRUE(m.accepted());
  EXPECT_DOUBLE_EQ(m.age_s(), 0.255);
  s.fresh = false;
  for (int k = 1; k <= 4; ++k) {
    m.update(s, 0.01);
    EXPECT_FALSE(m.stale()) << k;
  }
  m.update(s, 0.01);
  EXPECT_TRUE(m.stale());
  EXPECT_EQ(m.count(SignalFault::kStale), 1u);
  for (double bad : {-0.5, std::nan("")}) {
    SignalMonitor<double> n(SignalLimits{0.1, 0.0, 40.0, 0.0});
    n.update(SignalSample<double>{5.0, true, true, bad}, 0.01);
    EXPECT_EQ(n.age_s(), 0.0);
  }
}

TEST(EstimatorFaults, MissingFromPowerUpGoesStale) {
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  bus.present[index(Signal::kVehicleSpeed)] = false;
  const auto out = drv.run(est, bus, 0.4);
  EXPECT_NE(out.faults & fault_bit(Signal::kVehicleSpeed, SignalFault::kStale), 0u);
}

TEST(EstimatorFaults, OutOfRangeIsRejectedAndCounted) {
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  bus[Signal::kVehicleSpeed] = 5.0;
  drv.run(est, bus, 1.0);
  bus[Signal::kVehicleSpeed] = 55.0;  // DBC range 0..40
  const auto out = drv.run(est, bus, 0.1);
  EXPECT_NE(out.faults & fault_bit(Signal::kVehicleSpeed, SignalFault::kRange), 0u);
  EXPECT_EQ(est.counters().signal[index(Signal::kVehicleSpeed)][1], 1u);
  EXPECT_EQ(est.monitor(Signal::kVehicleSpeed).value(), 5.0);
  // The decoder's own verdict counts too.
  EstimatorInputs<double> in = drv.inputs(bus);
  in[Signal::kBatteryCurrent] = {10.0, true, false};
  EXPECT_NE(est.step(in, kDt).faults & fault_bit(Signal::kBatteryCurrent, SignalFault::kRange), 0u);
}

TEST(EstimatorFaults, ImplausibleJumpIsRejectedThenANewLevelAccepted) {
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  bus[Signal::kVehicleSpeed] = 5.0;
  drv.run(est, bus, 1.0);
  bus[Signal::kVehicleSpeed] = 15.0;  // +10 m/s in 100 ms
  auto out = drv.run(est, bus, 0.1);
  EXPECT_NE(out.faults & fault_bit(Signal::kVehicleSpeed, SignalFault::kJump), 0u);
  EXPECT_EQ(est.monitor(Signal::kVehicleSpeed).value(), 5.0);
  out = drv.run(est, bus, 0.2);  // the third sample in a row at the new level is taken
  EXPECT_EQ(out.faults & fault_bit(Signal::kVehicleSpeed, SignalFault::kJump), 0u);
  EXPECT_EQ(est.monitor(Signal::kVehicleSpeed).value(), 15.0);
  EXPECT_EQ(est.counters().signal[index(Signal::kVehicleSpeed)][2], 2u);
}

TEST(EstimatorFaults, ATimeGapIsCountedAndFlaggedAndIntegratedAsOneSecondAtMost) {
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  bus[Signal::kBatteryCurrent] = 300.0;
  auto out = drv.run(est, bus, 1.0);
  out = est.step(drv.inputs(bus), FaultHandler<double>::kMaxTimeGap_s);  // at the limit: no gap
  EXPECT_EQ(out.faults & kFaultTimeBackwards, 0u);
  EXPECT_EQ(est.counters().time_gaps, 0u);
  const double consumed = out.consumed_kWh;
  out = est.step(drv.inputs(bus), 86400.0);  // a day
  EXPECT_NE(out.faults & kFaultTimeBackwards, 0u);
  EXPECT_EQ(est.counters().time_gaps, 1u);
  EXPECT_EQ(est.counters().time_backwards, 0u);
  // 300 A at about 600 V for 1 s (kMaxDt_s) is 0.05 kWh; for a day it would be 4300 kWh.
  EXPECT_LT(out.consumed_kWh - consumed, 0.1);
  out = est.step(drv.inputs(bus), kDt);
  EXPECT_EQ(out.faults & kFaultTimeBackwards, 0u);
  EXPECT_EQ(est.counters().time_gaps, 1u);
}

TEST(EstimatorFaults, TimeGoingBackwardsIntegratesNothing) {
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  bus[Signal::kBatteryCurrent] = 300.0;
  auto out = drv.run(est, bus, 1.0);
  const double soc = out.soc;
  out = est.step(drv.inputs(bus), -0.5);
  EXPECT_NE(out.faults & kFaultTimeBackwards, 0u);
  EXPECT_EQ(out.soc, soc);
  EXPECT_EQ(est.counters().time_backwards, 1u);
  out = est.step(drv.inputs(bus), NAN);
  EXPECT_EQ(est.counters().time_backwards, 2u);
  out = est.step(drv.inputs(bus), kDt);
  EXPECT_EQ(out.faults & kFaultTimeBackwards, 0u);
}

TEST(EstimatorFaults, OverrunIsFlaggedOnceAndCounted) {
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  est.note_overrun();
  EXPECT_NE(est.step(drv.inputs(bus), kDt).faults & kFaultOverrun, 0u);
  EXPECT_EQ(est.step(drv.inputs(bus), kDt).faults & kFaultOverrun, 0u);
  EXPECT_EQ(est.counters().overrun, 1u);
}

TEST(EstimatorFaults, GarbageInputsGiveFiniteBoundedOutputs) {
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  for (int k = 0; k < 2000; ++k) {
    EstimatorInputs<double> in = drv.inputs(bus);
    for (auto& s : in.signals) {
      s.fresh = true;
      s.value = k % 3 == 0 ? NAN : (k % 3 == 1 ? 1e30 : -1e30);
    }
    const double dt = k % 7 == 0 ? 1e9 : kDt;
    expect_finite(est.step(in, dt));
    // Finite before sanitize too: the checks upstream held, sanitize caught nothing.
    expect_finite(est.raw_outputs());
  }
  EXPECT_EQ(est.counters().non_finite, 0u);
}

// A configuration with no consumption floor (min_consumption_J_m 0, default rate 0: no
// file may say so, first_invalid_config_field() refuses it) divides by zero: the range is
// inf before sanitize. sanitize() catches it: counted, flagged, the range marked invalid
// (Est_Range NotAvailable), not sent as a valid 0 km.
TEST(EstimatorFaults, ANonFiniteRangeIsCaughtCountedAndInvalid) {
  EstimatorConfig c;
  c.window.min_consumption_J_m = 0.0;
  c.window.default_consumption_J_m = 0.0;
  ASSERT_STREQ(first_invalid_config_field(c), "window.min_consumption_J_m");
  auto est = restored(0.8, c);
  Driver<double> drv(c);
  BusState bus;
  bus[Signal::kBatteryCurrent] = 20.0;
  const auto out = drv.run(est, bus, 0.05);  // 5 ticks
  EXPECT_FALSE(std::isfinite(est.raw_outputs().range_km));
  EXPECT_FALSE(out.range_valid);
  EXPECT_NE(out.faults & kFaultNonFinite, 0u);
  // The range, low and high, caught once: the range is predicted on the first tick and held
  // for window.range_period_s (1 s); the flag stays up while the caught range is held.
  EXPECT_EQ(est.counters().non_finite, 3u);
  expect_finite(out);
  // Predicted again once a period: caught again each time.
  const auto later = drv.run(est, bus, 1.0);
  EXPECT_FALSE(later.range_valid);
  EXPECT_NE(later.faults & kFaultNonFinite, 0u);
  EXPECT_EQ(est.counters().non_finite, 6u);
  // A sound configuration: nothing caught, the range valid.
  auto good = restored(0.8);
  Driver<double> drv2;
  const auto ok = drv2.run(good, bus, 0.05);
  EXPECT_TRUE(ok.range_valid);
  EXPECT_EQ(ok.faults & kFaultNonFinite, 0u);
  EXPECT_EQ(good.counters().non_finite, 0u);
}

TEST(Sanitize, CountsEachNonFiniteValueAndClampsTheRest) {
  EstimatorOutputs<float> o;
  o.soc = 1.5f;  // finite: clamped, not counted
  o.range_km = 100.0f;
  o.range_low_km = std::numeric_limits<float>::infinity();
  o.range_high_km = 120.0f;
  o.usable_kWh = std::nanf("");
  EXPECT_EQ(sanitize(o), 2u);
  EXPECT_EQ(o.soc, 1.0f);
  EXPECT_EQ(o.usable_kWh, 0.0f);
  EXPECT_EQ(o.range_low_km, 0.0f);
  EXPECT_FALSE(o.range_valid);  // a part of the range was not finite
  EstimatorOutputs<float> fine;
  fine.range_km = 100.0f;
  fine.range_low_km = 110.0f;  // out of order: clamped to the range, not counted
  fine.range_high_km = 120.0f;
  EXPECT_EQ(sanitize(fine), 0u);
  EXPECT_TRUE(fine.range_valid);
  EXPECT_EQ(fine.range_low_km, 100.0f);
}

TEST(EstimatorFaults, CurrentFallsBackToInvertersThenModel) {
  auto est = restored(0.8);
  Driver<double> drv;
  BusState bus;
  bus[Signal::kVehicleSpeed] = 10.0;
  bus[Signal::kBatteryCurrent] = 150.0;
  bus[Signal::kMotorInverterCurrent] = 120.0;
  bus[Signal::kAuxInverterCurrent] = 12.0;
  auto out = drv.run(est, bus, 1.0);
  EXPECT_EQ(out.current_source, CurrentSource::kBattery);
  EXPECT_EQ(out.battery_current_A, 150.0);
  EXPECT_EQ(out.faults & kFaultCurrentFallback, 0u);

  bus.present[index(Signal::kBatteryCurrent)] = false;
  out = drv.run(est, bus, 0.05);
  EXPECT_EQ(out.current_source, CurrentSource::kInverters);
  EXPECT_EQ(out.battery_current_A, 132.0);  // eq. 17: I_M-Inv + I_aux-Inv
  EXPECT_NE(out.faults & kFaultCurrentFallback, 0u);

  bus.present[index(Signal::kMotorInverterCurrent)] = false;
  out = drv.run(est, bus, 0.05);
  EXPECT_EQ(out.current_source, CurrentSource::kModel);
  EXPECT_EQ(out.battery_current_A, out.model_current_A);
  EXPECT_GT(out.model_current_A, 10.0);  // 10 m/s cruise draws traction current
  EXPECT_EQ(est.counters().current_fallback, 1u);

  bus.present.fill(true);
  out = drv.run(est, bus, 0.05);
  EXPECT_EQ(out.current_source, CurrentSource::kBattery);
}

// OutputGuard: the tick's values pass through checked every tick; the range group only when
// the range was predicted again, else the values checked at its prediction stay out.
TEST(OutputGuard, HeldRangeStaysOutAsCheckedAndTheTicksValuesPass) {
  OutputGuard<float> guard;
  EstimatorOutputs<float> raw;
  raw.soc = 0.5f;
  raw.range_km = 80.0f;
  raw.range_low_km = 70.0f;
  raw.range_high_km = 90.0f;
  raw.usable_kWh = 300.0f;
  EstimatorOutputs<float> out;
  EXPECT_EQ(guard.pass(raw, out, true), 0u);
  EXPECT_EQ(out.range_km, 80.0f);
  // Held: a NaN the parts now show in the range group is not looked at (it was not predicted).
  raw.soc = 0.4f;
  raw.range_km = std::nanf("");
  raw.usable_kWh = 1.0f;
  EXPECT_EQ(guard.pass(raw, out, false), 0u);
  EXPECT_EQ(out.soc, 0.4f);
  EXPECT_EQ(out.range_km, 80.0f);
  EXPECT_EQ(out.usable_kWh, 300.0f);
  EXPECT_TRUE(out.range_valid);
  EXPECT_FALSE(guard.holding_caught());
  // Predicted again: caught, and invalid until the next prediction, while held.
  EXPECT_EQ(guard.pass(raw, out, true), 1u);
  EXPECT_FALSE(out.range_valid);
  EXPECT_EQ(guard.pass(raw, out, false), 0u);
  EXPECT_FALSE(out.range_valid);
  EXPECT_TRUE(guard.holding_caught());
  raw.range_km = 85.0f;
  EXPECT_EQ(guard.pass(raw, out, true), 0u);
  EXPECT_TRUE(out.range_valid);
  EXPECT_FALSE(guard.holding_caught());
}

// Every output reaches `out`: each field set to an in-range value unlike its default.
TEST(OutputGuard, EveryFieldPassesThrough) {
  EstimatorOutputs<float> raw;
  float v = 0.01f;
  for (float* f : {&raw.soc, &raw.soc_model, &raw.capacity_Ah, &raw.soh, &raw.soc_uncertainty, &raw.battery_current_A,
                   &raw.model_current_A, &raw.battery_voltage_V, &raw.accel_m_s2, &raw.consumed_kWh,
                   &raw.regenerated_kWh, &raw.distance_km, &raw.trip_kWh_per_km, &raw.window_kWh_per_km,
                   &raw.model_kWh_per_km, &raw.expected_kWh_per_km, &raw.regen_clipped_kWh_per_km,
                   &raw.regen_clip_ratio, &raw.heater_remaining_kWh, &raw.heater_cycle_kW, &raw.usable_kWh,
                   &raw.route_end_soc, &raw.route_energy_kWh, &raw.route_ratio}) {
    *f = v;
    v += 0.01f;
  }
  raw.range_km = 50.0f;
  raw.range_low_km = 40.0f;
  raw.range_high_km = 60.0f;
  raw.soc_valid = false;
  raw.resting = true;
  raw.ocv_correcting = true;
  raw.current_source = CurrentSource::kInverters;
  raw.heater_on = true;
  raw.range_valid = false;
  raw.range_basis = 3;
  raw.route_valid = true;
  raw.route_can_complete = true;
  raw.route_lookback = true;
  raw.faults = 0x12345u;
  EstimatorOutputs<float> out;
  OutputGuard<float> guard;
  EXPECT_EQ(guard.pass(raw, out, true), 0u);
  for (float EstimatorOutputs<float>::*f :
       {&EstimatorOutputs<float>::soc, &EstimatorOutputs<float>::soc_model, &EstimatorOutputs<float>::capacity_Ah,
        &EstimatorOutputs<float>::soh, &EstimatorOutputs<float>::soc_uncertainty,
        &EstimatorOutputs<float>::battery_current_A, &EstimatorOutputs<float>::model_current_A,
        &EstimatorOutputs<float>::battery_voltage_V, &EstimatorOutputs<float>::accel_m_s2,
        &EstimatorOutputs<float>::consumed_kWh, &EstimatorOutputs<float>::regenerated_kWh,
        &EstimatorOutputs<float>::distance_km, &EstimatorOutputs<float>::trip_kWh_per_km,
        &EstimatorOutputs<float>::window_kWh_per_km, &EstimatorOutputs<float>::model_kWh_per_km,
        &EstimatorOutputs<float>::expected_kWh_per_km, &EstimatorOutputs<float>::regen_clipped_kWh_per_km,
        &EstimatorOutputs<float>::regen_clip_ratio, &EstimatorOutputs<float>::heater_remaining_kWh,
        &EstimatorOutputs<float>::heater_cycle_kW, &EstimatorOutputs<float>::usable_kWh,
        &EstimatorOutputs<float>::range_km, &EstimatorOutputs<float>::range_low_km,
        &EstimatorOutputs<float>::range_high_km, &EstimatorOutputs<float>::route_end_soc,
        &EstimatorOutputs<float>::route_energy_kWh, &EstimatorOutputs<float>::route_ratio}) {
    EXPECT_EQ(out.*f, raw.*f);
  }
  EXPECT_EQ(out.soc_valid, raw.soc_valid);
  EXPECT_EQ(out.resting, raw.resting);
  EXPECT_EQ(out.ocv_correcting, raw.ocv_correcting);
  EXPECT_EQ(out.current_source, raw.current_source);
  EXPECT_EQ(out.heater_on, raw.heater_on);
  EXPECT_EQ(out.range_valid, raw.range_valid);
  EXPECT_EQ(out.range_basis, raw.range_basis);
  EXPECT_EQ(out.route_valid, raw.route_valid);
  EXPECT_EQ(out.route_can_complete, raw.route_can_complete);
  EXPECT_EQ(out.route_lookback, raw.route_lookback);
  EXPECT_EQ(out.faults, raw.faults);
}

}  // namespace
}  // namespace busrange::estimator
