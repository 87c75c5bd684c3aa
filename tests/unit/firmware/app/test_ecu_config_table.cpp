// The ECU's constant table (generated/config/ecu_config.hpp, tools/configgen) holds what the
// host loaders read from the same two files (BUSRANGE_ECU_VEHICLE, BUSRANGE_ECU_CONFIG): the
// same loaded_hash and the same value in every field; EcuApp(bus, nv) runs it and says so; the
// estimator the compiler builds from it (table_estimator) is the one built at run time.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config/ecu_config.hpp"
#include "config/ecu_config_fixture.hpp"
#include "firmware/app/ecu_app.hpp"
#include "firmware/app/ecu_table.hpp"
#include "hal/loopback/loopback_can_bus.hpp"
#include "hal/nv_storage.hpp"
#include "sim/config/estimator_config_toml.hpp"
#include "sim/config/vehicle_toml.hpp"

namespace busrange::app {
namespace {

// Every field as numbers, named, in visit order (both visitors).
struct Flatten {
  std::vector<std::pair<std::string, std::vector<double>>> f;
  void operator()(const char* g, const char* k, const double& v) { f.push_back({std::string(g) + "." + k, {v}}); }
  void operator()(const char* g, const char* k, const int& v) { f.push_back({std::string(g) + "." + k, {double(v)}}); }
  void operator()(const char* g, const char* k, const std::uint32_t& v) { f.push_back({std::string(g) + "." + k, {double(v)}}); }
  void operator()(const char* g, const char* k, const bool& v) { f.push_back({std::string(g) + "." + k, {v ? 1.0 : 0.0}}); }
  void operator()(const char* g, const char* k, const double& v, estimator::NotInFile) { (*this)(g, k, v); }
  template <std::size_t N>
  void operator()(const char* g, const char* k, const numerics::Table1D<double, N>& t, const char*, const char*) {
    std::vector<double> v{double(t.size)};
    for (std::size_t i = 0; i < t.size; ++i) v.push_back(t.x[i]);
    for (std::size_t i = 0; i < t.size; ++i) v.push_back(t.y[i]);
    f.push_back({std::string(g) + "." + k, v});
  }
};

void expect_table_equals_files(const VehicleParams& table_vehicle, const estimator::EstimatorConfig& table_config,
                               const char* vehicle_file, const char* config_file) {
  VehicleParams vehicle;
  estimator::EstimatorConfig config;
  std::string error;
  ASSERT_EQ(sim::load_vehicle_file(vehicle_file, vehicle, error), Status::kOk) << error;
  ASSERT_EQ(sim::load_estimator_config_file(config_file, config, error), Status::kOk) << error;
  EXPECT_EQ(param_hash(table_vehicle), param_hash(vehicle));
  EXPECT_EQ(estimator::config_hash(table_config), estimator::config_hash(config));
  EXPECT_EQ(estimator::loaded_hash(table_vehicle, table_config), estimator::loaded_hash(vehicle, config));
  Flatten table, loaded;
  visit_vehicle_params(table_vehicle, table);
  visit_estimator_config(table_config, table);
  visit_vehicle_params(vehicle, loaded);
  visit_estimator_config(config, loaded);
  ASSERT_EQ(table.f.size(), loaded.f.size());
  for (std::size_t i = 0; i < table.f.size(); ++i) EXPECT_EQ(table.f[i].second, loaded.f[i].second) << table.f[i].first;
}

TEST(EcuConfigTable, EqualsWhatTheHostLoadersReadFromTheSameFiles) {
  expect_table_equals_files(generated::kEcuVehicle, generated::kEcuConfig, BUSRANGE_ECU_VEHICLE, BUSRANGE_ECU_CONFIG);
}

// Fixtures that differ from the defaults in every group (and the vehicle's capacity and R0).
TEST(EcuConfigTable, ATableFromOtherFilesEqualsThemToo) {
  expect_table_equals_files(generated::fixture::kEcuVehicle, generated::fixture::kEcuConfig, BUSRANGE_FIXTURE_VEHICLE,
                            BUSRANGE_FIXTURE_CONFIG);
  EXPECT_NE(estimator::loaded_hash(generated::fixture::kEcuVehicle, generated::fixture::kEcuConfig),
            estimator::loaded_hash(generated::kEcuVehicle, generated::kEcuConfig));
}

// The ECU's constructor runs the table, and Est_Version carries its hash.
TEST(EcuConfigTable, TheEcuAppRunsItAndSendsItsHash) {
  hal::LoopbackCanBus<64> bus;
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  const EcuApp app(bus, nv);
  EXPECT_EQ(app.config_source(), ConfigSource::kGeneratedTable);
  EXPECT_EQ(app.param_hash(),
            estimator::loaded_hash(generated::kEcuVehicle, dbc_estimator_config(generated::kEcuConfig)));
}

// The compile-time estimator (the ECU's, ecu_table.hpp) against the run-time one from the same
// table: an hour of driving (with sensor gaps) and charging, every output equal bit for bit at
// every tick.
TEST(EcuConfigTable, TheCompileTimeEstimatorIsTheRunTimeOne) {
  static constexpr AppEstimator kBuilt = table_estimator();
  AppEstimator compiled = kBuilt;
  AppEstimator run_time(generated::kEcuVehicle, dbc_estimator_config(generated::kEcuConfig));
  EXPECT_EQ(kTableParamHash, estimator::loaded_hash(generated::kEcuVehicle, dbc_estimator_config(generated::kEcuConfig)));
  using estimator::Signal;
  estimator::EstimatorInputs<float> in{};
  const auto put = [&in](Signal s, float v) { in[s] = {v, true, true, 0.0f}; };
  for (int i = 0; i < 360000; ++i) {
    for (auto& x : in.signals) x.fresh = false;
    // Every 200 s, 0.5 s without the fast frames: the signals go stale by their cycle times.
    if (i % 2 == 0 && i % 20000 >= 50) {
      const float current = static_cast<float>(i % 7000 - 2000) * 0.05f;  // regen to 250 A, in 0.05 A steps
      put(Signal::kBatteryCurrent, current);
      put(Signal::kBatteryVoltage, 650.0f - current * 0.1f);
      put(Signal::kPackVoltage, 650.0f - current * 0.1f);
      put(Signal::kVehicleSpeed, static_cast<float>(i % 3000) * 0.005f);
      put(Signal::kAuxInverterCurrent, 10.0f);
      put(Signal::kMotorInverterCurrent, current - 10.0f);
    }
    if (i % 100 == 0) put(Signal::kBatteryTemperature, 20.0f + static_cast<float>(i % 1000) * 0.01f);
    in.charging = i >= 300000;
    const auto& a = compiled.step(in, 0.01f);
    const auto& b = run_time.step(in, 0.01f);
    ASSERT_TRUE(a.soc == b.soc && a.soc_uncertainty == b.soc_uncertainty && a.capacity_Ah == b.capacity_Ah &&
                a.model_current_A == b.model_current_A && a.battery_voltage_V == b.battery_voltage_V &&
                a.consumed_kWh == b.consumed_kWh && a.regenerated_kWh == b.regenerated_kWh &&
                a.distance_km == b.distance_km && a.range_km == b.range_km && a.range_low_km == b.range_low_km &&
                a.range_high_km == b.range_high_km && a.model_kWh_per_km == b.model_kWh_per_km &&
                a.faults == b.faults)
        << "tick " << i << ": soc " << a.soc << " / " << b.soc << ", range " << a.range_km << " / " << b.range_km;
  }
  EXPECT_GT(compiled.outputs().distance_km, 1.0f);
}

}  // namespace
}  // namespace busrange::app
