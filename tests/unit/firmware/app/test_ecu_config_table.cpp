// The ECU's constant table (generated/config/ecu_config.hpp, tools/configgen) holds what the
// host loaders read from the same two files (BUSRANGE_ECU_VEHICLE, BUSRANGE_ECU_CONFIG): the
// same loaded_hash and the same value in every field; EcuApp(bus, nv) runs it and says so.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "config/ecu_config.hpp"
#include "config/ecu_config_fixture.hpp"
#include "firmware/app/ecu_app.hpp"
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

}  // namespace
}  // namespace busrange::app
