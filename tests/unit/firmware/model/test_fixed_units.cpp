// The model in the fixed units (fixed_units.hpp): the units are coherent (the double model
// in them is the SI model, scaled), Q14.18 holds the hand-worked traction chain, a
// saturation inside a step is counted, and a vehicle beyond the format is refused.
#include "firmware/model/fixed_units.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "firmware/model/bus_model.hpp"

using busrange::VehicleParams;
using namespace busrange::model;
using U = FixedUnits;

namespace {

// The bus of test_bus_model.cpp (the hand-checked regen table its numbers were worked with).
VehicleParams with_hand_table() {
  VehicleParams p{};
  p.regen_efficiency_vs_soc = {{0.0, 0.85, 0.90, 0.95, 1.0}, {0.88, 0.88, 0.80, 0.50, 0.0}, 5};
  return p;
}
const VehicleParams kBus = with_hand_table();

struct Point {
  double speed, accel, grade, wind, aux_W, charge_limit_A, soc;
};
// Traction, traction at the torque and the battery limits, regen, regen cut by the charge
// limit and by a full pack, coasting, standstill, hills, wind: every branch of the step.
const Point kPoints[] = {
    {10.0, 0.5, 0.0, 0.0, 5000.0, -1.0, 0.5},     {3.0, 2.5, 0.06, 0.0, 8000.0, -1.0, 0.5},
    {25.0, 1.5, 0.03, -5.0, 20000.0, -1.0, 0.005}, {10.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.5},
    {15.0, -2.5, -0.04, 3.0, 6000.0, 120.0, 0.6}, {12.0, -1.2, 0.0, 0.0, 5000.0, -1.0, 0.97},
    {8.0, 0.0, 0.0, 0.0, 5000.0, -1.0, 0.3},      {0.0, 0.0, 0.0, 0.0, 5000.0, -1.0, 0.8},
    {34.0, 0.3, 0.0, 0.0, 5000.0, -1.0, 0.8},     {6.0, -0.3, -0.08, 0.0, 5000.0, -1.0, 0.4},
};

template <typename T>
ModelInputs<T> fixed_inputs(const Point& p) {
  ModelInputs<T> in;
  in.speed_m_s = T(p.speed);
  in.accel_m_s2 = T(p.accel);
  in.grade = T(p.grade);
  in.wind_m_s = T(p.wind);
  in.aux_power_W = T(p.aux_W / U::kPower_W);
  in.charge_limit_A = p.charge_limit_A < 0 ? T(-1) : T(p.charge_limit_A / U::kCurrent_A);
  return in;
}

ModelInputs<double> si_inputs(const Point& p) {
  ModelInputs<double> in;
  in.speed_m_s = p.speed;
  in.accel_m_s2 = p.accel;
  in.grade = p.grade;
  in.wind_m_s = p.wind;
  in.aux_power_W = p.aux_W;
  in.charge_limit_A = p.charge_limit_A;
  return in;
}

void expect_scaled(double fixed_units_value, double reference_si, double unit, const char* what) {
  EXPECT_NEAR(fixed_units_value * unit, reference_si, 1e-9 * (1.0 + std::abs(reference_si))) << what;
}

}  // namespace

// Not an identity: in_fixed_units() rescales each parameter by hand, and a parameter left in
// SI (or scaled by the wrong unit) breaks eq. 1-17 in the other units.
TEST(FixedUnits, DoubleModelInFixedUnitsIsTheSiModelScaled) {
  const BusModel<double> si(kBus);
  const BusModel<double> scaled(in_fixed_units(kBus));
  std::uint16_t flags_seen = 0;
  for (const Point& p : kPoints) {
    const auto a = si.step(si_inputs(p), p.soc);
    const auto b = scaled.step(fixed_inputs<double>(p), p.soc);
    SCOPED_TRACE(p.speed);
    EXPECT_EQ(a.flags, b.flags);
    flags_seen |= a.flags;
    expect_scaled(b.accel_m_s2, a.accel_m_s2, 1.0, "accel");
    expect_scaled(b.wheel_force_N, a.wheel_force_N, U::kForce_N, "wheel force");
    expect_scaled(b.friction_force_N, a.friction_force_N, U::kForce_N, "friction");
    expect_scaled(b.motor_torque_Nm, a.motor_torque_Nm, U::kTorque_Nm, "motor torque");
    expect_scaled(b.motor_speed_rad_s, a.motor_speed_rad_s, 1.0, "motor speed");
    expect_scaled(b.em_power_W, a.em_power_W, U::kPower_W, "P_EM");
    expect_scaled(b.battery_power_W, a.battery_power_W, U::kPower_W, "battery power");
    expect_scaled(b.battery_current_A, a.battery_current_A, U::kCurrent_A, "battery current");
    expect_scaled(b.aux_current_A, a.aux_current_A, U::kCurrent_A, "aux current");
    expect_scaled(b.battery_voltage_V, a.battery_voltage_V, U::kVoltage_V, "battery voltage");
    expect_scaled(b.loss_resistive_W, a.loss_resistive_W, U::kPower_W, "I^2 R");
    expect_scaled(b.loss_friction_brake_W, a.loss_friction_brake_W, U::kPower_W, "friction loss");
  }
  // The points reach the limits they are meant to.
  EXPECT_TRUE(flags_seen & kTorqueLimited);
  EXPECT_TRUE(flags_seen & kDischargeLimited);
  EXPECT_TRUE(flags_seen & kChargeLimited);
  EXPECT_TRUE(flags_seen & kFrictionBraking);
}

// test_bus_model.cpp's traction chain, worked by hand: I = 201.78321657711322 A,
// V = 528.3204251751343 V, T_m = 747.722737138381 Nm at 10 m/s, 0.5 m/s2, 5 kW, SoC 0.5.
TEST(FixedUnits, FixedModelHoldsTheHandWorkedTractionChain) {
  busrange::numerics::reset_fixed_saturations();
  const BusModel<ModelFixed> model(in_fixed_units(kBus));
  const auto o = model.step(fixed_inputs<ModelFixed>(kPoints[0]), ModelFixed(0.5));
  EXPECT_NEAR(o.battery_current_A.to_double() * U::kCurrent_A, 201.78321657711322, 0.005);
  EXPECT_NEAR(o.battery_voltage_V.to_double() * U::kVoltage_V, 528.3204251751343, 0.005);
  EXPECT_NEAR(o.motor_torque_Nm.to_double() * U::kTorque_Nm, 747.722737138381, 0.01);
  EXPECT_EQ(o.flags, 0);
  EXPECT_EQ(busrange::numerics::fixed_saturations(), 0u);
}

TEST(FixedUnits, FixedModelFollowsDoubleOnEveryBranch) {
  busrange::numerics::reset_fixed_saturations();
  const BusModel<double> ref(kBus);
  const BusModel<ModelFixed> model(in_fixed_units(kBus));
  for (const Point& p : kPoints) {
    const auto a = ref.step(si_inputs(p), p.soc);
    const auto b = model.step(fixed_inputs<ModelFixed>(p), ModelFixed(p.soc));
    SCOPED_TRACE(p.speed);
    EXPECT_EQ(a.flags, b.flags);
    EXPECT_NEAR(b.battery_current_A.to_double() * U::kCurrent_A, a.battery_current_A, 0.02);
    EXPECT_NEAR(b.battery_voltage_V.to_double() * U::kVoltage_V, a.battery_voltage_V, 0.01);
  }
  EXPECT_EQ(busrange::numerics::fixed_saturations(), 0u);
}

// 1000 m/s2 on 19.4 t is 19,400 kN: beyond Q14.18's 8,192. The step saturates and says so.
TEST(FixedUnits, ASaturationInsideAStepIsCounted) {
  const BusModel<ModelFixed> model(in_fixed_units(kBus));
  busrange::numerics::reset_fixed_saturations();
  Point p = kPoints[0];
  p.accel = 1000.0;
  const auto o = model.step(fixed_inputs<ModelFixed>(p), ModelFixed(0.5));
  EXPECT_GT(busrange::numerics::fixed_saturations(), 0u);
  EXPECT_TRUE(o.flags & kTorqueLimited);  // and the model still limits what follows
  EXPECT_LE(o.battery_current_A.to_double() * U::kCurrent_A, kBus.max_discharge_current_A + 0.01);
}

TEST(FixedUnits, AVehicleBeyondTheFormatIsRefused) {
  EXPECT_TRUE(fits_fixed_units(in_fixed_units(kBus)));
  VehicleParams high_voltage = kBus;
  high_voltage.cells_series = 240;  // 1,008 V: 100.8^2 = 10,161 daV^2 > 4,096
  EXPECT_FALSE(fits_fixed_units(in_fixed_units(high_voltage)));
  VehicleParams stiff = kBus;
  stiff.r_charge_ohm = 0.5e-3;  // 592 V / 0.5 mOhm = 11,840 hA > 4,096
  EXPECT_FALSE(fits_fixed_units(in_fixed_units(stiff)));
  EXPECT_FALSE(fits_fixed_units(kBus));  // SI parameters are not the fixed units
}

// The OCV table both ways (eq. 13, and the rest correction's inverse) in Q14.18 against double.
// Bounds from the format: a cell value rounds by up to half a raw step (19 uV), 2.7 mV for 141
// cells; the SoC input by 1.9e-6, 3.4 mV on the steepest segment (0.62 V a cell over 0.05):
// 8 mV. The inverse: the pack table's 2.7 mV over the flattest segment's slope (0.015 V a cell
// over 0.05, 42 V per unit of SoC) is 6.4e-5: 1e-4 (0.01 pp).
TEST(FixedUnits, OcvTableAndItsInverseFollowDouble) {
  busrange::numerics::reset_fixed_saturations();
  const Battery<double> ref(kBus);
  const Battery<ModelFixed> fixed(in_fixed_units(kBus));
  double worst_ocv_V = 0.0;
  double worst_soc = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    const double soc = i / 1000.0;
    const double ocv = ref.ocv_V(soc);
    worst_ocv_V = std::max(worst_ocv_V, std::abs(fixed.ocv_V(ModelFixed(soc)).to_double() * U::kVoltage_V - ocv));
    worst_soc = std::max(worst_soc, std::abs(fixed.soc_at_ocv(ModelFixed(ocv / U::kVoltage_V)).to_double() - soc));
  }
  EXPECT_LT(worst_ocv_V, 0.008);
  EXPECT_LT(worst_soc, 1e-4);
  EXPECT_GT(worst_ocv_V, 0.0);  // Q14.18 is not double: the comparison sees its rounding
  EXPECT_EQ(busrange::numerics::fixed_saturations(), 0u);
}
