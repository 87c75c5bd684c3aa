// Eq. 4-12 against hand-computed values.
#include <gtest/gtest.h>

#include "firmware/model/driveline.hpp"
#include "firmware/model/electric_machine.hpp"
#include "firmware/model/regen.hpp"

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
}

TEST(Driveline, WheelRadiiAndSpeeds) {
  const Driveline<double> d(kBus);
  // R_loaded = 0.98 x 0.4929 = 0.483042 m; T_w = 1000 N x 0.483042 = 483.042 Nm
  EXPECT_NEAR(d.wheel_torque_Nm(1000.0), 483.042, 1e-9);
  // R_eff = 0.95 x 0.4929 = 0.468255 m; omega_w = 10 / 0.468255 = 21.3558851 rad/s
  EXPECT_NEAR(d.wheel_speed_rad_s(10.0), 21.35588514805, 1e-9);
  // omega_m = omega_w / 0.176 = 121.340256523 rad/s (1158.7 rpm)
  EXPECT_NEAR(d.motor_speed_rad_s(d.wheel_speed_rad_s(10.0)), 121.340256523, 1e-8);
}

TEST(Driveline, FinalDriveLossesGoTheRightWay) {
  const Driveline<double> d(kBus);
  // Traction: T_m = 4120.9719 x 0.176 / 0.97 = 747.7227 Nm (motor supplies the loss)
  EXPECT_NEAR(d.motor_torque_Nm(4120.971903546759), 747.722737138381, 1e-9);
  // Regen: T_m = -1000 x 0.176 x 0.97 = -170.72 Nm (the loss is taken from the wheel)
  EXPECT_NEAR(d.motor_torque_Nm(-1000.0), -170.72, 1e-9);
  // The inverse undoes both.
  EXPECT_NEAR(d.wheel_torque_from_motor_Nm(d.motor_torque_Nm(1234.0)), 1234.0, 1e-9);
  EXPECT_NEAR(d.wheel_torque_from_motor_Nm(d.motor_torque_Nm(-1234.0)), -1234.0, 1e-9);
}

TEST(ElectricMachine, TorqueEnvelopeOfFigure5) {
  const ElectricMachine<double> m(kBus);
  // Base speed = 160 kW / 1400 Nm = 114.2857 rad/s (1091 rpm)
  EXPECT_NEAR(m.base_speed_rad_s(), 114.285714285714, 1e-9);
  EXPECT_DOUBLE_EQ(m.max_torque_Nm(50.0), 1400.0);
  EXPECT_NEAR(m.max_torque_Nm(200.0), 800.0, 1e-12);   // 160000 / 200
  EXPECT_DOUBLE_EQ(m.max_torque_Nm(441.0), 0.0);       // beyond 440 rad/s
  EXPECT_TRUE(m.over_speed(441.0));
}

TEST(ElectricMachine, WillansLine) {
  const ElectricMachine<double> m(kBus);
  // P_el = (747.7227 + 8) x 121.34026 / 0.95 = 96525.885 W
  EXPECT_NEAR(m.traction_power_W(747.722737138381, 121.34025652300953), 96525.88503646533, 1e-6);
  // Zero torque while turning still draws the spinning loss: 8 x 100 / 0.95 = 842.105 W
  EXPECT_NEAR(m.traction_power_W(0.0, 100.0), 842.105263157895, 1e-9);
  // Inverse
  EXPECT_NEAR(m.torque_for_traction_power_Nm(m.traction_power_W(500.0, 150.0), 150.0), 500.0, 1e-9);
  // Efficiency at 800 Nm: 0.95 x 800 / 808 = 0.940594
  EXPECT_NEAR(m.willans_efficiency(800.0, 100.0), 0.95 * 800.0 / 808.0, 1e-12);
}

TEST(RegenTable, InterpolatesTheEfficiencyVsSoc) {
  const RegenEfficiencyTable<double> r(kBus);
  EXPECT_DOUBLE_EQ(r.efficiency(0.5), 0.88);
  EXPECT_NEAR(r.efficiency(0.925), 0.65, 1e-12);  // halfway from 0.80 (0.90) to 0.50 (0.95)
  EXPECT_DOUBLE_EQ(r.efficiency(1.0), 0.0);
  // P_EM = 0.88 x (-200 Nm) x 100 rad/s = -17600 W
  EXPECT_NEAR(r.electric_power_W({-200.0, 100.0, 0.9, 0.5}), -17600.0, 1e-9);
}
