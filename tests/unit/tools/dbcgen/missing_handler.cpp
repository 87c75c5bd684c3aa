// Must NOT compile (ctest dbcgen_missing_handler_does_not_compile): this handler of the
// Estimator's messages lacks on_VehicleSpeed, so dispatch_to_Estimator cannot call it. The
// test passes when the compiler names the missing member.
#include <cstdint>

#include "dbc/busrange_dbc_bus.hpp"

namespace bus = busrange::dbc::bus;

namespace {

struct IncompleteHandler {
  template <typename M, typename V>
  void handle(const M&, const V&) {}
  void on_BMS_BattCurrent(const bus::BMS_BattCurrent& m, const bus::BMS_BattCurrent::Validity& v) { handle(m, v); }
  void on_TractionInverter_Current(const bus::TractionInverter_Current& m, const bus::TractionInverter_Current::Validity& v) { handle(m, v); }
  void on_AuxInverter_Current(const bus::AuxInverter_Current& m, const bus::AuxInverter_Current::Validity& v) { handle(m, v); }
  void on_DcDc_Voltage(const bus::DcDc_Voltage& m, const bus::DcDc_Voltage::Validity& v) { handle(m, v); }
  void on_PackMeter_Measure(const bus::PackMeter_Measure& m, const bus::PackMeter_Measure::Validity& v) { handle(m, v); }
  // on_VehicleSpeed: missing on purpose
  void on_BMS_Limits(const bus::BMS_Limits& m, const bus::BMS_Limits::Validity& v) { handle(m, v); }
  void on_BMS_Temperature(const bus::BMS_Temperature& m, const bus::BMS_Temperature::Validity& v) { handle(m, v); }
  void on_Body_Status(const bus::Body_Status& m, const bus::Body_Status::Validity& v) { handle(m, v); }
  void on_Route_Command(const bus::Route_Command& m, const bus::Route_Command::Validity& v) { handle(m, v); }
};

}  // namespace

busrange::Status dispatch_with_a_missing_handler(std::uint32_t id, const std::uint8_t* data, std::size_t len) {
  IncompleteHandler handler;
  return bus::dispatch_to_Estimator(id, true, data, len, handler);
}
