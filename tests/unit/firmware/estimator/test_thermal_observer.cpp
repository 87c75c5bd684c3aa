// ThermalObserver on its own: the BMS rule's latch, the rise it needs, the cycle's slopes.
#include "firmware/estimator/thermal_observer.hpp"

#include <gtest/gtest.h>

namespace busrange::estimator {
namespace {

// A temperature monitor fed one accepted sample per call (1 s cycle).
struct Temperature {
  SignalMonitor<double> monitor{SignalLimits{1.0, -40.0, 85.0, 0.0}};
  void set(double t_C, double dt) { monitor.update(SignalSample<double>{t_C, true, true, 0.0}, dt); }
};

ThermalConfig config() {
  ThermalConfig c;
  c.heater_W = 6000.0;
  c.heater_on_C = 5.0;
  c.heater_off_C = 10.0;
  c.heater_temp_tol_C = 1.0;
  return c;
}

// Warming at 1 K / 300 s from 0 degC: on while latched and rising, off above 10 degC; the
// ring's slope is the rise (12 K/h) once the ring is full (30 min).
TEST(ThermalObserver, OnWhileLatchedAndRisingOffWhenWarm) {
  ThermalObserver<double> o(config());
  Temperature t;
  for (int s = 0; s <= 2000; ++s) {
    t.set(s / 300.0, 1.0);
    o.update(t.monitor, 1.0);
  }
  EXPECT_TRUE(o.heater_on());
  EXPECT_NEAR(o.state().slope_C_s, 1.0 / 300.0, 1e-9);
  EXPECT_NEAR(o.state().rise_C_s, 1.0 / 300.0, 1e-9);
  for (int s = 2001; s <= 3200; ++s) {
    t.set(s / 300.0, 1.0);
    o.update(t.monitor, 1.0);
  }
  EXPECT_FALSE(o.heater_on());  // above heater_off_C
}

// A cold pack that does not warm is not heated (once the ring is full), and a pack read
// within heater_temp_tol_C above heater_on_C that warms is.
TEST(ThermalObserver, NeedsARiseAndLatchesWithinTheSensorTolerance) {
  ThermalObserver<double> cold(config());
  Temperature t;
  for (int s = 0; s < 2000; ++s) {
    t.set(-5.0, 1.0);
    cold.update(t.monitor, 1.0);
  }
  EXPECT_FALSE(cold.heater_on());
  ThermalConfig strict = config();
  strict.heater_temp_tol_C = 0.0;
  ThermalObserver<double> tol(config()), none(strict);
  Temperature u;
  u.set(5.5, 1.0);
  tol.update(u.monitor, 1.0);
  none.update(u.monitor, 1.0);
  EXPECT_TRUE(tol.heater_on());  // ring not full: taken as rising
  EXPECT_FALSE(none.heater_on());
}

// After a heater phase the pack cools below heater_off_C: the cooling slope is kept.
TEST(ThermalObserver, KeepsTheCoolingSlopeAfterAPhase) {
  ThermalObserver<double> o(config());
  Temperature t;
  int s = 0;
  for (; s <= 3300; ++s) {  // 0 -> 11 degC at 1 K / 300 s
    t.set(s / 300.0, 1.0);
    o.update(t.monitor, 1.0);
  }
  for (; s <= 3300 + 4000; ++s) {  // then cooling at 1 K / 1200 s
    t.set(11.0 - (s - 3300) / 1200.0, 1.0);
    o.update(t.monitor, 1.0);
  }
  EXPECT_FALSE(o.heater_on());
  EXPECT_NEAR(o.state().fall_C_s, 1.0 / 1200.0, 1e-9);
  EXPECT_NEAR(o.state().rise_C_s, 1.0 / 300.0, 1e-9);
}

TEST(ThermalObserver, NoHeaterConfiguredIsNeverOn) {
  ThermalConfig c = config();
  c.heater_W = 0.0;
  ThermalObserver<double> o(c);
  Temperature t;
  for (int s = 0; s < 100; ++s) {
    t.set(0.0 + s * 0.01, 1.0);
    o.update(t.monitor, 1.0);
  }
  EXPECT_FALSE(o.heater_on());
}

}  // namespace
}  // namespace busrange::estimator
