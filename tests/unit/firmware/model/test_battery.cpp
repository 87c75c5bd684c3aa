// Eq. 13-16 and the battery limits against hand-computed values.
#include "firmware/model/battery.hpp"

#include <gtest/gtest.h>

#include <cmath>

using busrange::VehicleParams;
using namespace busrange::model;

namespace {
const VehicleParams kBus{};
}

TEST(Battery, PackOcvIsSeriesCellsTimesCellOcv) {
  const Battery<double> b(kBus);
  EXPECT_NEAR(b.ocv_V(0.5), 3.7491 * 141, 1e-9);            // 528.6231 V
  EXPECT_NEAR(b.ocv_V(0.525), (3.7491 + 3.7932) / 2 * 141, 1e-9);
  EXPECT_NEAR(b.soc_at_ocv(b.ocv_V(0.37)), 0.37, 1e-12);     // rest correction inverse
}

TEST(Battery, StableFormOfEquation14) {
  const Battery<double> b(kBus);
  // P = 106606.195 W at V_OC = 528.6231 V, R0 = 1.5 mOhm:
  // I = 2P / (V + sqrt(V^2 - 4 P R0)) = 213212.39 / (528.6231 + 528.05542) = 201.7832166 A
  const auto op = b.solve(106606.19477522667, 0.5);
  EXPECT_NEAR(op.current_A, 201.78321657711322, 1e-9);
  EXPECT_NEAR(op.voltage_V, 528.6231 - 1.5e-3 * 201.78321657711322, 1e-9);  // eq. 15
  EXPECT_NEAR(op.resistive_loss_W, 201.78321657711322 * 201.78321657711322 * 1.5e-3, 1e-9);
  // The textbook form agrees here, where it is well conditioned.
  const double v = 528.6231, p = 106606.19477522667, r = 1.5e-3;
  EXPECT_NEAR(op.current_A, (v - std::sqrt(v * v - 4 * p * r)) / (2 * r), 1e-8);
  // Power balance: V I = P
  EXPECT_NEAR(op.voltage_V * op.current_A, p, 1e-6);
  EXPECT_EQ(op.flags, 0);
}

TEST(Battery, SmallPowerAndZeroResistanceStayExact) {
  const Battery<double> b(kBus);
  EXPECT_DOUBLE_EQ(b.solve(0.0, 0.5).current_A, 0.0);
  // 1 W: I = P/V (1 + P R / V^2 + ...) = (1/528.6231)(1 + 5.37e-9), to full precision.
  const double v = 528.6231;
  EXPECT_NEAR(b.solve(1.0, 0.5).current_A, (1.0 / v) * (1.0 + 1.5e-3 / (v * v)), 1e-18);
  VehicleParams ideal = kBus;
  ideal.r_discharge_ohm = 0.0;
  ideal.r_charge_ohm = 0.0;
  const Battery<double> lossless(ideal);
  EXPECT_NEAR(lossless.solve(50000.0, 0.5).current_A, 50000.0 / 528.6231, 1e-9);  // P / V_OC
  EXPECT_NEAR(lossless.solve(-50000.0, 0.5).current_A, -50000.0 / 528.6231, 1e-9);
}

TEST(Battery, CellLevelEquationsGiveThePackCurrent) {
  // Eq. 13-14 at cell level: P_cell = P / (N_s N_p), R_cell = R0 N_p / N_s,
  // I_cell from the cell OCV; the pack current is N_p I_cell.
  const Battery<double> b(kBus);
  const double p = 150e3, ns = 141, np = 168;
  const double p_cell = p / (ns * np), r_cell = 1.5e-3 * np / ns, v_cell = 3.7491;
  const double i_cell = (v_cell - std::sqrt(v_cell * v_cell - 4 * p_cell * r_cell)) / (2 * r_cell);
  EXPECT_NEAR(b.solve(p, 0.5).current_A, np * i_cell, 1e-6);
}

TEST(Battery, DischargeCurrentLimitClampsPower) {
  const Battery<double> b(kBus);
  // 700 A at 528.6231 V: P_max = 700 x (528.6231 - 1.05) = 369301.17 W
  const auto lim = b.limits(0.5);
  EXPECT_NEAR(lim.max_power_W, 700.0 * (528.6231 - 0.0015 * 700.0), 1e-6);
  const auto op = b.solve(500e3, 0.5);
  EXPECT_NEAR(op.current_A, 700.0, 1e-9);
  EXPECT_TRUE(op.flags & kDischargeLimited);
  EXPECT_FALSE(op.flags & kVoltageLimited);
}

TEST(Battery, ChargeCurrentLimitClampsRegen) {
  const Battery<double> b(kBus);
  // -450 A at 528.6231 V: P_min = -450 x (528.6231 + 0.675) = -238184.4 W
  EXPECT_NEAR(b.limits(0.5).min_power_W, -450.0 * (528.6231 + 0.0015 * 450.0), 1e-6);
  const auto op = b.solve(-400e3, 0.5);
  EXPECT_NEAR(op.current_A, -450.0, 1e-9);
  EXPECT_TRUE(op.flags & kChargeLimited);
}

TEST(Battery, VoltageLimitsBindNearEmptyAndFull) {
  VehicleParams p = kBus;
  p.max_cell_voltage_V = 4.19;  // V_max = 590.79 V; at SoC 1 V_OC = 590.3247 V
  const Battery<double> b(p);
  // Charge current allowed: (590.79 - 590.3247) / 1.5 mOhm = 310.2 A < 450 A
  const auto op = b.solve(-400e3, 1.0);
  EXPECT_NEAR(op.current_A, -(590.79 - 4.1867 * 141) / 1.5e-3, 1e-6);
  EXPECT_NEAR(op.voltage_V, 590.79, 1e-9);
  EXPECT_TRUE(op.flags & kVoltageLimited);
  // Near empty: V_OC(0) = 352.5 V is below V_min = 394.8 V: nothing can be drawn.
  const auto empty = b.solve(10e3, 0.0);
  EXPECT_DOUBLE_EQ(empty.current_A, 0.0);
  EXPECT_TRUE(empty.flags & kVoltageLimited);
}

TEST(Battery, DiscriminantIsTheLastGuard) {
  VehicleParams p = kBus;
  p.r_discharge_ohm = 1.0;            // V^2 / 4R = 528.6231^2 / 4 = 69859.6 W
  p.max_discharge_current_A = 1e6;
  p.min_cell_voltage_V = 0.1;
  const Battery<double> b(p);
  const auto op = b.solve(100e3, 0.5);
  EXPECT_NEAR(op.power_W, 528.6231 * 528.6231 / 4.0, 1e-6);
  EXPECT_NEAR(op.current_A, 528.6231 / 2.0, 1e-6);  // I at the vertex: V_OC / 2R
  EXPECT_TRUE(op.flags & kDiscriminantLimited);
  EXPECT_TRUE(std::isfinite(op.voltage_V));
}
