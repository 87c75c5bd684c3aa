// dbc::FixedSignal: the bus's input signals decoded in integers into the fixed units of the
// fixed-point model (model/fixed_units.hpp), over every raw value of each signal, against the
// generated from_raw()'s validity and the DBC's scaling (its factor and offset written out here
// from dbc/busrange.dbc) in long double.
#include "dbc/fixed_decode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/model/fixed_units.hpp"

namespace {

using namespace busrange;
namespace bus = dbc::bus;
constexpr int kF = model::ModelFixed::kFractionBits;

// Every 16-bit raw value: the validity as from_raw() gives it, and the value within its rounding.
template <typename M, typename Meta, typename RawT>
void check_every_raw(const char* name, double factor, double offset, double unit, RawT M::Raw::*raw_field,
                     dbc::Validity M::Validity::*validity_field) {
  constexpr dbc::FixedSignal<Meta, kF> sig(1.0);  // a compile-time instance must build
  static_assert(sig.valid());
  const dbc::FixedSignal<Meta, kF> in_unit(unit);
  ASSERT_TRUE(in_unit.valid()) << name;
  int exact = 0, ties = 0;
  for (std::uint32_t r = 0; r <= 0xFFFFu; ++r) {
    typename M::Raw raw{};
    raw.*raw_field = static_cast<RawT>(r);
    M msg{};
    typename M::Validity v{};
    bus::from_raw(raw, msg, &v);
    ASSERT_EQ(in_unit.validity(static_cast<RawT>(r)), v.*validity_field) << name << " raw " << r;
    const long double want = (static_cast<long double>(r) * factor + offset) / unit * std::ldexp(1.0L, kF);
    const long double got = in_unit.value(static_cast<RawT>(r)).raw();
    const long double frac = want - std::floor(want);
    if (std::fabs(frac - 0.5L) < 1e-6L) {  // a tie in the exact value: the rule rounds away from 0
      ++ties;
      ASSERT_LE(std::fabs(got - want), 0.5L + 1e-6L) << name << " raw " << r;
    } else {
      ASSERT_EQ(got, std::llround(want)) << name << " raw " << r;
      ++exact;
    }
  }
  EXPECT_GT(exact, 60000) << name << " (ties " << ties << ")";
}

}  // namespace

TEST(FixedDecode, CurrentsInHectoamperes) {
  const double hA = model::FixedUnits::kCurrent_A;
  check_every_raw<bus::BMS_BattCurrent, bus::BMS_BattCurrent::Meta::BattCurrent_A>(
      "BattCurrent_A", 0.05, -1600.0, hA, &bus::BMS_BattCurrent::Raw::BattCurrent_A,
      &bus::BMS_BattCurrent::Validity::BattCurrent_A);
  check_every_raw<bus::TractionInverter_Current, bus::TractionInverter_Current::Meta::MotorInverterCurrent_A>(
      "MotorInverterCurrent_A", 0.05, -1600.0, hA, &bus::TractionInverter_Current::Raw::MotorInverterCurrent_A,
      &bus::TractionInverter_Current::Validity::MotorInverterCurrent_A);
  check_every_raw<bus::AuxInverter_Current, bus::AuxInverter_Current::Meta::AuxInverterCurrent_A>(
      "AuxInverterCurrent_A", 0.05, -1600.0, hA, &bus::AuxInverter_Current::Raw::AuxInverterCurrent_A,
      &bus::AuxInverter_Current::Validity::AuxInverterCurrent_A);
  check_every_raw<bus::BMS_Limits, bus::BMS_Limits::Meta::BattChargeLimit_A>(
      "BattChargeLimit_A", 0.05, 0.0, hA, &bus::BMS_Limits::Raw::BattChargeLimit_A,
      &bus::BMS_Limits::Validity::BattChargeLimit_A);
}

TEST(FixedDecode, VoltagesSpeedTemperatureAndDistance) {
  check_every_raw<bus::DcDc_Voltage, bus::DcDc_Voltage::Meta::DcDcVoltage_V>(
      "DcDcVoltage_V", 0.02, 0.0, model::FixedUnits::kVoltage_V, &bus::DcDc_Voltage::Raw::DcDcVoltage_V,
      &bus::DcDc_Voltage::Validity::DcDcVoltage_V);
  check_every_raw<bus::PackMeter_Measure, bus::PackMeter_Measure::Meta::PackVoltage_V>(
      "PackVoltage_V", 0.02, 0.0, model::FixedUnits::kVoltage_V, &bus::PackMeter_Measure::Raw::PackVoltage_V,
      &bus::PackMeter_Measure::Validity::PackVoltage_V);
  check_every_raw<bus::VehicleSpeed, bus::VehicleSpeed::Meta::VehicleSpeed_kph>(
      "VehicleSpeed_kph in m/s", 0.00390625, 0.0, 3.6, &bus::VehicleSpeed::Raw::VehicleSpeed_kph,
      &bus::VehicleSpeed::Validity::VehicleSpeed_kph);
  check_every_raw<bus::BMS_Temperature, bus::BMS_Temperature::Meta::BattTemp_degC>(
      "BattTemp_degC", 0.03125, -273.0, 1.0, &bus::BMS_Temperature::Raw::BattTemp_degC,
      &bus::BMS_Temperature::Validity::BattTemp_degC);
  check_every_raw<bus::Route_Command, bus::Route_Command::Meta::RouteDistanceToGo_km>(
      "RouteDistanceToGo_km", 0.01, 0.0, 1.0, &bus::Route_Command::Raw::RouteDistanceToGo_km,
      &bus::Route_Command::Validity::RouteDistanceToGo_km);
}

// A value beyond the Fixed range saturates (and counts): a temperature in milli-degrees would
// need 1.7e6 units of Q14.18's +-8192.
TEST(FixedDecode, BeyondTheFixedRangeSaturatesAndCounts) {
  using Meta = bus::BMS_Temperature::Meta::BattTemp_degC;
  const dbc::FixedSignal<Meta, kF> milli(1e-3);
  ASSERT_TRUE(milli.valid());
  numerics::reset_fixed_saturations();
  EXPECT_EQ(milli.value(64000).raw(), 2147483647);
  EXPECT_EQ(numerics::fixed_saturations(), 1u);
  numerics::reset_fixed_saturations();
}
