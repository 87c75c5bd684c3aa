// dispatch_to_<node>: the generated receive dispatcher calls the named handler on_<Message> of
// each message the node receives, with the caller's context, and nothing for other ids. (That a
// missing handler does not compile is ctest dbcgen_missing_handler_does_not_compile.)
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>

#include "dbc/busrange_dbc_bus.hpp"
#include "dbc/dbcfx_features.hpp"

namespace {

using busrange::Status;
namespace fx = fx::features;
namespace bus = busrange::dbc::bus;

// Node B of features.dbc receives every message of the file.
struct NodeB {
  int mixed = 0, ext_float = 0, std_same_id = 0, other = 0;
  int last_context = 0;
  double temp = 0;
  void on_Mixed(const fx::Mixed&, const fx::Mixed::Validity&, int context) {
    ++mixed;
    last_context = context;
  }
  void on_ExtFloat(const fx::ExtFloat& m, const fx::ExtFloat::Validity&, int context) {
    ++ext_float;
    temp = m.Temp;
    last_context = context;
  }
  void on_StdSameId(const fx::StdSameId&, const fx::StdSameId::Validity&, int context) {
    ++std_same_id;
    last_context = context;
  }
  void on_DoubleMsg(const fx::DoubleMsg&, const fx::DoubleMsg::Validity&, int) { ++other; }
  void on_SimpleMux(const fx::SimpleMux&, const fx::SimpleMux::Validity&, int) { ++other; }
  void on_ExtMux(const fx::ExtMux&, const fx::ExtMux::Validity&, int) { ++other; }
  void on_FdLong(const fx::FdLong&, const fx::FdLong::Validity&, int) { ++other; }
};

TEST(NodeDispatch, CallsTheNamedHandlerWithTheContext) {
  NodeB b;
  std::array<std::uint8_t, 8> data{};
  const float temp = 21.5f;  // ExtFloat.Temp: float32 in bytes 0..3 (the host is little-endian, as @1)
  std::memcpy(data.data(), &temp, sizeof temp);
  EXPECT_EQ(fx::dispatch_to_B(0x200, true, data.data(), 8, b, 7), Status::kOk);
  EXPECT_EQ(b.ext_float, 1);
  EXPECT_DOUBLE_EQ(b.temp, 21.5);
  EXPECT_EQ(b.last_context, 7);
  // Same number, standard frame: the other message.
  EXPECT_EQ(fx::dispatch_to_B(0x200, false, data.data(), 2, b, 8), Status::kOk);
  EXPECT_EQ(b.std_same_id, 1);
  EXPECT_EQ(b.last_context, 8);
  EXPECT_EQ(fx::dispatch_to_B(0x100, false, data.data(), 8, b, 9), Status::kOk);
  EXPECT_EQ(b.mixed, 1);
  EXPECT_EQ(b.other, 0);
}

TEST(NodeDispatch, WrongLengthAndUnknownIdsCallNothing) {
  NodeB b;
  const std::array<std::uint8_t, 8> data{};
  EXPECT_EQ(fx::dispatch_to_B(0x100, false, data.data(), 7, b, 0), Status::kWrongLength);
  EXPECT_EQ(fx::dispatch_to_B(0x123, false, data.data(), 8, b, 0), Status::kUnknownId);
  EXPECT_EQ(fx::dispatch_to_B(0x100, true, data.data(), 8, b, 0), Status::kUnknownId);
  EXPECT_EQ(fx::dispatch_to_B(0x800, false, data.data(), 8, b, 0), Status::kUnknownId);  // > 11 bits
  EXPECT_EQ(b.mixed + b.ext_float + b.std_same_id + b.other, 0);
}

// The bus DBC: the Estimator receives the inputs, not its own Est_* outputs; no context here.
struct Estimator {
  int batt = 0, others = 0;
  float current_A = 0;
  void on_BMS_BattCurrent(const bus::BMS_BattCurrent& m, const bus::BMS_BattCurrent::Validity& v) {
    ++batt;
    current_A = m.BattCurrent_A;
    EXPECT_EQ(v.BattCurrent_A, busrange::dbc::Validity::kValid);
  }
  void on_TractionInverter_Current(const bus::TractionInverter_Current&, const bus::TractionInverter_Current::Validity&) { ++others; }
  void on_AuxInverter_Current(const bus::AuxInverter_Current&, const bus::AuxInverter_Current::Validity&) { ++others; }
  void on_DcDc_Voltage(const bus::DcDc_Voltage&, const bus::DcDc_Voltage::Validity&) { ++others; }
  void on_PackMeter_Measure(const bus::PackMeter_Measure&, const bus::PackMeter_Measure::Validity&) { ++others; }
  void on_VehicleSpeed(const bus::VehicleSpeed&, const bus::VehicleSpeed::Validity&) { ++others; }
  void on_BMS_Limits(const bus::BMS_Limits&, const bus::BMS_Limits::Validity&) { ++others; }
  void on_BMS_Temperature(const bus::BMS_Temperature&, const bus::BMS_Temperature::Validity&) { ++others; }
  void on_Body_Status(const bus::Body_Status&, const bus::Body_Status::Validity&) { ++others; }
  void on_Route_Command(const bus::Route_Command&, const bus::Route_Command::Validity&) { ++others; }
};

TEST(NodeDispatch, EstimatorReceivesInputsOnly) {
  Estimator e;
  const std::array<std::uint8_t, 8> batt{0xD0, 0x84, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};  // 34000: 100 A
  EXPECT_EQ(bus::dispatch_to_Estimator(bus::BMS_BattCurrent::kId, true, batt.data(), 8, e), Status::kOk);
  EXPECT_EQ(e.batt, 1);
  EXPECT_FLOAT_EQ(e.current_A, 100.0f);
  EXPECT_EQ(bus::dispatch_to_Estimator(bus::Est_Soc::kId, true, batt.data(), 8, e), Status::kUnknownId);
  EXPECT_EQ(e.others, 0);
}

// dispatch_raw_to_<node>: the same handler names, called with the raw values (a node without
// floating point); the same results for lengths and ids.
struct RawEstimator {
  int batt = 0, speed = 0, others = 0;
  std::uint16_t current_raw = 0;
  int last_context = 0;
  void on_BMS_BattCurrent(const bus::BMS_BattCurrent::Raw& r, int context) {
    ++batt;
    current_raw = r.BattCurrent_A;
    last_context = context;
  }
  void on_VehicleSpeed(const bus::VehicleSpeed::Raw&, int) { ++speed; }
  void on_TractionInverter_Current(const bus::TractionInverter_Current::Raw&, int) { ++others; }
  void on_AuxInverter_Current(const bus::AuxInverter_Current::Raw&, int) { ++others; }
  void on_DcDc_Voltage(const bus::DcDc_Voltage::Raw&, int) { ++others; }
  void on_PackMeter_Measure(const bus::PackMeter_Measure::Raw&, int) { ++others; }
  void on_BMS_Limits(const bus::BMS_Limits::Raw&, int) { ++others; }
  void on_BMS_Temperature(const bus::BMS_Temperature::Raw&, int) { ++others; }
  void on_Body_Status(const bus::Body_Status::Raw&, int) { ++others; }
  void on_Route_Command(const bus::Route_Command::Raw&, int) { ++others; }
};

TEST(NodeDispatch, RawDispatchCallsTheSameHandlerWithRawValues) {
  RawEstimator e;
  const std::array<std::uint8_t, 8> batt{0xD0, 0x84, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};  // 34000: 100 A
  EXPECT_EQ(bus::dispatch_raw_to_Estimator(bus::BMS_BattCurrent::kId, true, batt.data(), 8, e, 5), Status::kOk);
  EXPECT_EQ(e.batt, 1);
  EXPECT_EQ(e.current_raw, 34000u);
  EXPECT_EQ(e.last_context, 5);
  EXPECT_EQ(bus::dispatch_raw_to_Estimator(bus::BMS_BattCurrent::kId, true, batt.data(), 7, e, 5), Status::kWrongLength);
  EXPECT_EQ(bus::dispatch_raw_to_Estimator(bus::BMS_BattCurrent::kId, false, batt.data(), 8, e, 5), Status::kUnknownId);
  EXPECT_EQ(bus::dispatch_raw_to_Estimator(bus::Est_Soc::kId, true, batt.data(), 8, e, 5), Status::kUnknownId);
  EXPECT_EQ(bus::dispatch_raw_to_Estimator(bus::VehicleSpeed::kId, bus::VehicleSpeed::kExtended, batt.data(),
                                           bus::VehicleSpeed::kLength, e, 5),
            Status::kOk);
  EXPECT_EQ(e.batt, 1);
  EXPECT_EQ(e.speed, 1);
  EXPECT_EQ(e.others, 0);
}

}  // namespace
