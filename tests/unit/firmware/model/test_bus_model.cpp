// The whole model step: hand-computed chain, limits, sign conventions, bad inputs.
#include "firmware/model/bus_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

using busrange::VehicleParams;
using namespace busrange::model;

namespace {
// The bundled bus with the hand-checked regen table these numbers were worked with (the
// bundled table is fitted to data: tools/train-regen.sh).
VehicleParams with_hand_table() {
  VehicleParams p{};
  p.regen_efficiency_vs_soc = {{0.0, 0.85, 0.90, 0.95, 1.0}, {0.88, 0.88, 0.80, 0.50, 0.0}, 5};
  return p;
}
const VehicleParams kBus = with_hand_table();

// Everything that enters must leave: V_OC I = F_w v + losses + aux, in one step.
template <typename T>
double balance_residual(const ModelOutputs<T>& o, double speed) {
  const double chemical = double(o.ocv_V) * double(o.battery_current_A);
  const double out = double(o.wheel_force_N) * speed + o.loss_wheel_radius_W + o.loss_final_drive_W +
                     o.loss_machine_W + o.loss_inverter_W + o.loss_resistive_W +
                     o.loss_friction_brake_W + o.aux_power_W;
  return chemical - out;
}
}  // namespace

TEST(BusModel, TractionChainByHand) {
  const BusModel<double> model(kBus);
  const auto o = model.step({10.0, 0.5, 0.0, 0.0, 5000.0}, 0.5);
  // F_w = 8531.2911 N (see test_road_load) -> T_w = 4120.9719 Nm -> T_m = 747.7227 Nm
  // omega_m = 121.34026 rad/s; P_mech = 90728.869 W; P_EM = (747.7227 + 8) omega / 0.95
  // = 96525.885 W; P_inv = P_EM / 0.95 = 101606.195 W; P_batt = + 5000 = 106606.195 W
  // I = 201.78322 A (test_battery).
  EXPECT_NEAR(o.wheel_force_N, 8531.2910752, 1e-6);
  EXPECT_NEAR(o.motor_torque_Nm, 747.722737138381, 1e-9);
  EXPECT_NEAR(o.mech_power_W, 90728.86873245798, 1e-6);
  EXPECT_NEAR(o.em_power_W, 96525.88503646533, 1e-6);
  EXPECT_NEAR(o.inverter_power_W, 101606.19477522667, 1e-6);
  EXPECT_NEAR(o.battery_current_A, 201.78321657711322, 1e-9);
  EXPECT_NEAR(o.battery_voltage_V, 528.3204251751343, 1e-9);
  // Eq. 17: the currents add up, the aux share is P_aux / V.
  EXPECT_NEAR(o.aux_current_A, 5000.0 / 528.3204251751343, 1e-9);
  EXPECT_NEAR(o.motor_current_A + o.aux_current_A, o.battery_current_A, 1e-12);
  EXPECT_DOUBLE_EQ(o.accel_m_s2, 0.5);
  EXPECT_EQ(o.flags, 0);
  EXPECT_NEAR(balance_residual(o, 10.0), 0.0, 1e-6);
}

TEST(BusModel, RegenChainAndSignConvention) {
  const BusModel<double> model(kBus);
  const auto o = model.step({10.0, -1.0, 0.0, 0.0, 0.0}, 0.5);
  // F_w = -14394.6 + 307.3525 + 1026.6386 = -13060.6089 N
  // T_w = -6308.7734 Nm; T_m = T_w x 0.176 x 0.97 = -1077.0337 Nm (inside 1318.6 Nm)
  // P_mech = T_m x 121.34026 = -130687.5 W; P_EM = 0.88 P_mech; P_inv = 0.95 P_EM.
  const double fw = -14394.6 + 307.3525 + 1026.6385752;
  const double tm = fw * 0.483042 * 0.176 * 0.97;
  const double pm = tm * 121.34025652300953;
  EXPECT_NEAR(o.motor_torque_Nm, tm, 1e-6);
  EXPECT_NEAR(o.em_power_W, 0.88 * pm, 1e-5);
  EXPECT_NEAR(o.inverter_power_W, 0.95 * 0.88 * pm, 1e-5);
  EXPECT_LT(o.battery_current_A, 0.0);  // regen charges: negative current
  EXPECT_NEAR(o.regen_efficiency, 0.88, 1e-12);
  EXPECT_EQ(o.flags, 0);
  EXPECT_NEAR(balance_residual(o, 10.0), 0.0, 1e-6);
}

TEST(BusModel, StandstillDrawsOnlyAux) {
  const BusModel<double> model(kBus);
  for (double a : {0.0, -1.0}) {
    const auto o = model.step({0.0, a, 0.02, 0.0, 5000.0}, 0.5);  // on a 2 % grade, brakes on
    EXPECT_DOUBLE_EQ(o.wheel_force_N, 0.0);
    EXPECT_DOUBLE_EQ(o.motor_torque_Nm, 0.0);
    EXPECT_DOUBLE_EQ(o.accel_m_s2, 0.0);
    EXPECT_NEAR(o.battery_power_W, 5000.0, 1e-9);
    EXPECT_NEAR(o.motor_current_A, 0.0, 1e-12);
  }
  // Pulling away: torque at zero speed, no electric power yet (omega = 0).
  const auto launch = model.step({0.0, 1.0, 0.0, 0.0, 0.0}, 0.5);
  EXPECT_GT(launch.motor_torque_Nm, 0.0);
  EXPECT_DOUBLE_EQ(launch.em_power_W, 0.0);
}

TEST(BusModel, TorqueEnvelopeLimitsAccelerationAndSaysSo) {
  const BusModel<double> model(kBus);
  // 2.8 m/s^2 at 5 m/s needs ~40 kN at the road, ~3650 Nm at the motor: over 1400.
  const auto o = model.step({5.0, 2.8, 0.0, 0.0, 0.0}, 0.5);
  EXPECT_TRUE(o.flags & kTorqueLimited);
  EXPECT_DOUBLE_EQ(o.motor_torque_Nm, 1400.0);
  // Achieved: F = 1400 / 0.176 x 0.97 / 0.483042 = 15973.1 N, minus resistance, / M_eff
  const double f = 1400.0 / 0.176 * 0.97 / 0.483042;
  const double resist = 3.073525 * 25.0 + 1026.6385752;
  EXPECT_NEAR(o.wheel_force_N, f, 1e-6);
  EXPECT_NEAR(o.accel_m_s2, (f - resist) / 14394.6, 1e-9);  // ~1.04 m/s^2
  EXPECT_NEAR(balance_residual(o, 5.0), 0.0, 1e-6);
}

TEST(BusModel, HardBrakingGoesToFrictionBeyondTheChargeLimit) {
  const BusModel<double> model(kBus);
  const auto o = model.step({15.0, -2.5, 0.0, 0.0, 0.0}, 0.5);
  EXPECT_TRUE(o.flags & kFrictionBraking);
  EXPECT_LT(o.friction_force_N, 0.0);
  EXPECT_DOUBLE_EQ(o.accel_m_s2, -2.5);  // the deceleration is still met
  EXPECT_GE(o.battery_current_A, -450.0 - 1e-9);
  EXPECT_GT(o.loss_friction_brake_W, 0.0);
  EXPECT_NEAR(balance_residual(o, 15.0), 0.0, 1e-6);
}

TEST(BusModel, DischargeLimitCutsTraction) {
  VehicleParams p = kBus;
  p.max_discharge_current_A = 100.0;
  const BusModel<double> model(p);
  const auto o = model.step({10.0, 0.5, 0.0, 0.0, 5000.0}, 0.5);  // needs 201.8 A
  EXPECT_TRUE(o.flags & kDischargeLimited);
  EXPECT_NEAR(o.battery_current_A, 100.0, 1e-6);
  EXPECT_LT(o.accel_m_s2, 0.5);
  EXPECT_NEAR(balance_residual(o, 10.0), 0.0, 1e-6);
}

TEST(BusModel, NoRegenIntoAFullPack) {
  const BusModel<double> model(kBus);
  const auto o = model.step({10.0, -1.0, 0.0, 0.0, 0.0}, 1.0);  // eta_regen(1.0) = 0
  EXPECT_DOUBLE_EQ(o.em_power_W, 0.0);
  EXPECT_GE(o.battery_current_A, 0.0);
}

TEST(BusModel, BadInputsAreReplacedAndFlagged) {
  const BusModel<double> model(kBus);
  const double nan = std::nan("");
  const auto o = model.step({nan, nan, nan, nan, nan}, nan);
  EXPECT_TRUE(o.flags & kInputInvalid);
  EXPECT_TRUE(std::isfinite(o.battery_current_A));
  EXPECT_TRUE(std::isfinite(o.battery_voltage_V));
  const auto neg = model.step({-3.0, 0.0, 0.0, 0.0, 0.0}, 0.5);
  EXPECT_TRUE(neg.flags & kInputInvalid);
}

TEST(BusModel, FloatAgreesWithDouble) {
  const BusModel<double> d(kBus);
  const BusModel<float> f(kBus);
  for (double v : {0.0, 3.0, 10.0, 20.0}) {
    for (double a : {-2.0, -0.5, 0.0, 0.3, 1.5}) {
      const auto od = d.step({v, a, 0.01, 1.0, 6000.0}, 0.63);
      const auto of = f.step({float(v), float(a), 0.01f, 1.0f, 6000.0f}, 0.63f);
      EXPECT_NEAR(of.battery_current_A, od.battery_current_A, 1e-4 * std::abs(od.battery_current_A) + 1e-3)
          << v << " " << a;
      EXPECT_EQ(of.flags, od.flags);
    }
  }
}

TEST(BusModel, TheBmsChargeLimitCutsRegen) {
  const BusModel<double> model(kBus);
  ModelInputs<double> in{10.0, -1.5, 0.0, 0.0, 3000.0};
  const auto free = model.step(in, 0.5);
  ASSERT_LT(free.battery_current_A, -100.0);  // hard braking: well over 100 A of charge
  in.charge_limit_A = 60.0;                   // the BMS takes 60 A (a cold pack)
  const auto cut = model.step(in, 0.5);
  EXPECT_NEAR(cut.battery_current_A, -60.0, 1e-6);
  EXPECT_TRUE(cut.flags & kChargeLimited);
  EXPECT_TRUE(cut.flags & kFrictionBraking);
  EXPECT_DOUBLE_EQ(cut.accel_m_s2, -1.5);  // the deceleration is still met, by the brakes
  in.charge_limit_A = 5000.0;               // a limit above the datasheet's changes nothing
  EXPECT_DOUBLE_EQ(model.step(in, 0.5).battery_current_A, free.battery_current_A);
}
