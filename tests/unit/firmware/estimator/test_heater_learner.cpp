// HeaterLearner on its own: the heater's power from the aux power's steps at its switching,
// against HVAC and compressor steps; the bounds; the prior until learnt. Runs on the ECU too
// (tests/system/ecu): no <random>, no std::vector.
#include "firmware/estimator/heater_learner.hpp"

#include <gtest/gtest.h>

#include "firmware/estimator/nv_record.hpp"
#include "tests/unit/firmware/estimator/nv_fields.hpp"

#include <cmath>
#include <cstdint>

namespace busrange::estimator {
namespace {

constexpr double kPrior_W = 10000.0;

ThermalConfig config() {
  ThermalConfig c;
  c.heater_W = kPrior_W;  // the prior: the datasheet's, not this bus's
  c.heater_on_C = 3.0;
  c.heater_off_C = 8.0;
  c.pack_heat_capacity_J_K = 0.8e6;  // the cells only: below the pack's
  return c;
}

// Deterministic noise (LCG), uniform in [-1, 1).
struct Noise {
  std::uint64_t x = 7;
  double next() {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    return 2.0 * static_cast<double>(x >> 11) / 9007199254740992.0 - 1.0;
  }
};

// The pack, its heater on a BMS hysteresis (not the configured one), and an aux bus with a
// base load, HVAC cycling on its thermostat (3 kW, on and off 5-10 min each, not heating the
// pack), the compressor (6.5 kW for 40 s every 150 s) and noise; the bus drives 60 s, stops
// 30 s. Temperature
// sensor: 1 s, +-0.05 K noise, 1/32 K steps; the learner ticks every 0.5 s.
template <typename T>
struct Bench {
  double heater_W = 6000.0;
  double on_C = 5.0, off_C = 10.0;
  double heat_capacity_J_K = 1.0e6, ua_W_K = 120.0, ambient_C = -20.0;
  double hvac_W = 3000.0;
  double temp_C = 4.0;
  bool heater_on = false;
  bool hvac_on = true;
  double hvac_next_s = 400.0;  // its next switching
  double t_s = 0.0;
  int switched = 0;  // the heater's switchings so far
  Noise noise;
  SignalMonitor<T> temp{SignalLimits{1.0, -40.0, 85.0, 0.0}};
  HeaterLearner<T> learner{config()};

  void run(double seconds) {
    constexpr double dt = 0.5;
    for (const double end = t_s + seconds; t_s < end; t_s += dt) {
      const bool was = heater_on;
      if (temp_C < on_C) heater_on = true;
      if (temp_C > off_C) heater_on = false;
      if (heater_on != was) ++switched;
      const double heater = heater_on ? heater_W : 0.0;
      temp_C += (heater - ua_W_K * (temp_C - ambient_C)) / heat_capacity_J_K * dt;
      if (t_s >= hvac_next_s) {
        hvac_on = !hvac_on;
        hvac_next_s = t_s + 450.0 + 150.0 * noise.next();
      }
      const double hvac = hvac_on ? hvac_W : 0.0;
      const double compressor = std::fmod(t_s + 55.0, 150.0) < 40.0 ? 6500.0 : 0.0;
      const double aux = 3000.0 + hvac + compressor + heater + 300.0 * noise.next();
      const bool moving = std::fmod(t_s, 90.0) < 60.0;
      if (std::fmod(t_s, 1.0) < 0.25) {
        const double reading = std::round((temp_C + 0.05 * noise.next()) * 32.0) / 32.0;
        temp.update(SignalSample<T>{static_cast<T>(reading), true, true, T(0)}, static_cast<T>(dt));
      } else {
        temp.update(SignalSample<T>{}, static_cast<T>(dt));
      }
      learner.update(true, static_cast<T>(aux), temp, moving, static_cast<T>(dt));
    }
  }
};

// The heater (6 kW, the prior 10 kW) cycles on its BMS's hysteresis under HVAC cycling and
// compressor bursts: the prior until its first switching, then within 5 % of 6 kW.
TEST(HeaterLearner, HeaterStepsLearntThroughHvacAndCompressorNoise) {
  Bench<float> b;
  while (b.switched == 0 && b.t_s < 3600.0) b.run(1.0);
  ASSERT_EQ(b.switched, 1);  // on at 5 degC
  EXPECT_FALSE(b.learner.learnt());
  EXPECT_EQ(b.learner.power_W(), static_cast<float>(kPrior_W));
  b.run(5.0 * 3600.0);
  ASSERT_GE(b.switched, 8);
  EXPECT_GE(b.learner.steps(), 5u);
  EXPECT_LE(b.learner.steps(), static_cast<unsigned>(b.switched));  // no HVAC or compressor step taken
  EXPECT_NEAR(b.learner.power_W(), 6000.0f, 300.0f);
}

// Without a heater the HVAC's and the compressor's steps (which do not heat the pack) are
// never taken: the prior holds.
TEST(HeaterLearner, HvacAndCompressorStepsAloneAreNotTaken) {
  Bench<float> b;
  b.heater_W = 0.0;
  b.run(6.0 * 3600.0);
  EXPECT_FALSE(b.learner.learnt());
  EXPECT_EQ(b.learner.power_W(), static_cast<float>(kPrior_W));
}

// Steps outside 1..30 kW are refused (a 40 kW heater, a 600 W one), although they heat the pack.
TEST(HeaterLearner, StepsOutsideTheBoundsAreRefused) {
  for (const double w : {40000.0, 600.0}) {
    Bench<double> b;
    b.heater_W = w;
    // Phases of minutes (not seconds or days); the slope change the thermal check asks for.
    b.heat_capacity_J_K = w > 1000.0 ? 3.0e6 : 0.15e6;
    b.ua_W_K = w > 1000.0 ? 120.0 : 10.0;
    b.hvac_W = 0.0;
    b.run(6.0 * 3600.0);
    EXPECT_GE(b.switched, 3) << w;
    EXPECT_FALSE(b.learner.learnt()) << w;
    EXPECT_EQ(b.learner.power_W(), kPrior_W) << w;
  }
}

// A step at a layover (the bus stops: HVAC to low mode) with the pack's slope changing by
// chance is not taken: the bus moved before and not after (all the time, or a quarter of it),
// or half as much after.
TEST(HeaterLearner, StepWithTheBusStoppingIsNotTaken) {
  HeaterLearner<double> l(config());
  SignalMonitor<double> temp{SignalLimits{1.0, -40.0, 85.0, 0.0}};
  double t_C = 5.0;
  // moving: the share of each minute the bus moves.
  const auto feed = [&](double seconds, double aux_W, double slope_C_s, double moving) {
    for (double s = 0; s < seconds; s += 1.0) {
      t_C += slope_C_s;
      temp.update(SignalSample<double>{t_C, true, true, 0.0}, 1.0);
      l.update(true, aux_W, temp, std::fmod(s, 60.0) < 60.0 * moving, 1.0);
    }
  };
  feed(300.0, 9000.0, -1e-3, 1.0);
  feed(300.0, 3000.0, -7e-3, 0.0);  // 6 kW off, the pack's slope down by 6 kW / 1 MJ/K
  EXPECT_FALSE(l.learnt());
  feed(300.0, 9000.0, -1e-3, 0.25);
  feed(300.0, 3000.0, -7e-3, 0.0);
  EXPECT_FALSE(l.learnt());
  feed(300.0, 9000.0, -1e-3, 1.0);  // from driving to stop-and-go: half the moving time
  feed(300.0, 3000.0, -7e-3, 0.5);
  EXPECT_FALSE(l.learnt());
  feed(300.0, 3000.0, -7e-3, 0.0);
  feed(300.0, 9000.0, -1e-3, 0.0);  // the same while standing: taken
  ASSERT_TRUE(l.learnt());
  EXPECT_NEAR(l.power_W(), 6000.0, 1.0);
  feed(300.0, 3000.0, -7e-3, 0.0);  // two steps: their median
  EXPECT_EQ(l.steps(), 2u);
  EXPECT_NEAR(l.power_W(), 6000.0, 1.0);
}

// The cabin HVAC (3 kW) switching on 60 s after the heater (6 kW): the step centred is 9 kW,
// 30 s earlier 6 kW; a side that is not level is not taken (not learnt as 9 kW).
TEST(HeaterLearner, AnotherLoadSwitchingInsideASideIsNotTaken) {
  HeaterLearner<double> l(config());
  SignalMonitor<double> temp{SignalLimits{1.0, -40.0, 85.0, 0.0}};
  double t_C = 5.0;
  const auto feed = [&](double seconds, double aux_W, double slope_C_s) {
    for (double s = 0; s < seconds; s += 1.0) {
      t_C += slope_C_s;
      temp.update(SignalSample<double>{t_C, true, true, 0.0}, 1.0);
      l.update(true, aux_W, temp, true, 1.0);
    }
  };
  feed(300.0, 3000.0, -1e-3);
  feed(60.0, 9000.0, 5e-3);    // the heater on
  feed(300.0, 12000.0, 5e-3);  // and the HVAC
  EXPECT_FALSE(l.learnt());
  EXPECT_EQ(l.power_W(), kPrior_W);
}

// A warm pack (above heater_off_C + 10 K) has no heater on: a step there is not taken (the
// same step at 5 degC is).
TEST(HeaterLearner, StepInAWarmPackIsNotTaken) {
  for (const double start_C : {25.0, 5.0}) {
    HeaterLearner<double> l(config());
    SignalMonitor<double> temp{SignalLimits{1.0, -40.0, 85.0, 0.0}};
    double t_C = start_C;
    for (int s = 0; s < 600; ++s) {
      t_C += s < 300 ? -1e-3 : 5e-3;
      temp.update(SignalSample<double>{t_C, true, true, 0.0}, 1.0);
      l.update(true, s < 300 ? 3000.0 : 9000.0, temp, true, 1.0);
    }
    EXPECT_EQ(l.learnt(), start_C < 10.0) << start_C;
  }
}

// A 1.5 kW aux step while the pack's slope rises 1.6 K/h (more I^2 R as the drive changes, or
// the slopes' noise) is not taken: a heater changes it by 2 K/h at least.
TEST(HeaterLearner, SmallSlopeChangeIsNoHeater) {
  for (const double rise_C_s : {0.45e-3, 1.2e-3}) {
    HeaterLearner<double> l(config());
    SignalMonitor<double> temp{SignalLimits{1.0, -40.0, 85.0, 0.0}};
    double t_C = 5.0;
    for (int s = 0; s < 600; ++s) {
      t_C += s < 300 ? 0.0 : rise_C_s;
      temp.update(SignalSample<double>{t_C, true, true, 0.0}, 1.0);
      l.update(true, s < 300 ? 3000.0 : 4500.0, temp, true, 1.0);
    }
    EXPECT_EQ(l.learnt(), rise_C_s > 1e-3) << rise_C_s;  // 4.3 K/h: taken
  }
}

// No heater configured (heater_W = 0): nothing is learnt, the power stays 0.
TEST(HeaterLearner, NoHeaterNoPower) {
  ThermalConfig c = config();
  c.heater_W = 0.0;
  HeaterLearner<double> l(c);
  SignalMonitor<double> temp{SignalLimits{1.0, -40.0, 85.0, 0.0}};
  for (int s = 0; s < 1200; ++s) {
    temp.update(SignalSample<double>{5.0 + s * 3e-3, true, true, 0.0}, 1.0);
    l.update(true, s < 600 ? 3000.0 : 9000.0, temp, true, 1.0);
  }
  EXPECT_FALSE(l.learnt());
  EXPECT_EQ(l.power_W(), 0.0);
}

// The learnt power survives a power-up in the NV record's byte 111 (250 W units), as one step:
// the next day's steps go on from it; nothing learnt stores 0, and 0 or an implausible byte
// leaves the prior.
TEST(HeaterLearner, TheLearntPowerSurvivesThePowerCycleInOneByte) {
  HeaterLearner<double> fresh(config());
  EXPECT_EQ(fresh.stored_power(), 0u);
  HeaterLearner<double> next(config());
  next.restore_power(26);  // 6.5 kW
  EXPECT_TRUE(next.learnt());
  EXPECT_DOUBLE_EQ(next.power_W(), 6500.0);
  EXPECT_EQ(next.stored_power(), 26u);
  for (const std::uint8_t bad : {std::uint8_t{0}, std::uint8_t{2}, std::uint8_t{200}}) {  // 0, 500 W, 50 kW
    HeaterLearner<double> l(config());
    l.restore_power(bad);
    EXPECT_FALSE(l.learnt()) << int{bad};
    EXPECT_DOUBLE_EQ(l.power_W(), kPrior_W);
  }
  NvFields f;
  f.heater_250W = 26;
  const auto rec = test::encoded_record(f);
  EXPECT_EQ(rec[111], 26u);
  const Result<NvFields> back = test::decoded(rec);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back.value().heater_250W, 26u);
}

}  // namespace
}  // namespace busrange::estimator
