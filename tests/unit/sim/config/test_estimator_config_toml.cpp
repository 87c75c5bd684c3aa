// Estimator configuration files: the default file states the defaults, overrides, the
// writer's round trip, the hash sees every field, and each error names file, line and key.
#include "sim/config/estimator_config_toml.hpp"

#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>

#include "firmware/estimator/config.hpp"

namespace busrange::sim {
namespace {

using estimator::EstimatorConfig;

const std::string kDataDir = BUSRANGE_DATA_DIR;

// Every field as a number, by "group.key", for field-by-field checks.
struct Flatten {
  std::vector<std::pair<std::string, double>> fields;
  void operator()(const char* g, const char* k, const double& v) { fields.push_back({std::string(g) + "." + k, v}); }
  void operator()(const char* g, const char* k, const std::uint32_t& v) { fields.push_back({std::string(g) + "." + k, double(v)}); }
  void operator()(const char* g, const char* k, const bool& v) { fields.push_back({std::string(g) + "." + k, v ? 1.0 : 0.0}); }
  void operator()(const char* g, const char* k, const double& v, estimator::NotInFile) { (*this)(g, k, v); }
};

void expect_same(const EstimatorConfig& a, const EstimatorConfig& b) {
  Flatten fa, fb;
  visit_estimator_config(a, fa);
  visit_estimator_config(b, fb);
  ASSERT_EQ(fa.fields.size(), fb.fields.size());
  for (std::size_t i = 0; i < fa.fields.size(); ++i) EXPECT_EQ(fa.fields[i].second, fb.fields[i].second) << fa.fields[i].first;
}

std::string parse_error(const std::string& text) {
  EstimatorConfig c;
  std::string error;
  EXPECT_FALSE(parse_estimator_config_toml(text, "f.toml", c, error)) << text;
  return error;
}

// The default file writes out every default: loaded over a configuration that differs in
// every field, it gives the built-in defaults (the cycle times aside: not in files).
TEST(EstimatorConfigToml, TheDefaultFileStatesEveryDefault) {
  EstimatorConfig shifted;
  struct Shift {
    void operator()(const char*, const char*, double& v) { v = v * 1.5 + 1.0; }
    void operator()(const char*, const char*, std::uint32_t& v) { v += 3; }
    void operator()(const char*, const char*, bool& v) { v = !v; }
    void operator()(const char*, const char*, double&, estimator::NotInFile) {}
  } shift;
  visit_estimator_config(shifted, shift);
  std::string error;
  ASSERT_EQ(load_estimator_config_file(kDataDir + "/config/estimator_default.toml", shifted, error), Status::kOk)
      << error;
  expect_same(shifted, EstimatorConfig{});
  EXPECT_EQ(estimator::config_hash(shifted), estimator::config_hash(EstimatorConfig{}));
}

TEST(EstimatorConfigToml, AFileOverridesOnlyWhatItNames) {
  EstimatorConfig c;
  std::string error;
  ASSERT_TRUE(parse_estimator_config_toml("[thermal]\nheater_W = 4000\n[faults.vehicle_speed]\nmax_jump = 3.5\n"
                                          "optional = true\n[route]\nquota = 8\n",
                                          "f.toml", c, error))
      << error;
  EXPECT_EQ(c.thermal.heater_W, 4000.0);  // an integer is taken as a number
  EXPECT_EQ(c.faults.signals[estimator::index(estimator::Signal::kVehicleSpeed)].max_jump, 3.5);
  EXPECT_TRUE(c.faults.signals[estimator::index(estimator::Signal::kVehicleSpeed)].optional);
  EXPECT_EQ(c.route.quota, 8u);
  EstimatorConfig expected;
  expected.thermal.heater_W = 4000.0;
  expected.faults.signals[estimator::index(estimator::Signal::kVehicleSpeed)].max_jump = 3.5;
  expected.faults.signals[estimator::index(estimator::Signal::kVehicleSpeed)].optional = true;
  expected.route.quota = 8;
  expect_same(c, expected);
}

TEST(EstimatorConfigToml, WriterRoundTrips) {
  EstimatorConfig c;
  c.rest.time_s = 0.1 + 0.2;  // not a short decimal
  c.band.min_rate = 1.0 / 3.0;
  c.faults.signals[2].optional = true;
  std::ostringstream os;
  write_estimator_config_toml(c, os);
  EstimatorConfig back;
  back.rest.time_s = 1.0;
  std::string error;
  ASSERT_TRUE(parse_estimator_config_toml(os.str(), "written", back, error)) << error << "\n" << os.str();
  expect_same(back, c);
}

// Every field reaches the hash, and the vehicle's fields too (loaded_hash).
TEST(EstimatorConfigToml, HashSeesEveryFieldAndTheVehicle) {
  std::set<std::uint32_t> hashes{estimator::config_hash(EstimatorConfig{})};
  Flatten all;
  const EstimatorConfig defaults;
  visit_estimator_config(defaults, all);
  for (std::size_t n = 0; n < all.fields.size(); ++n) {
    EstimatorConfig c;
    struct Nth {
      std::size_t n, i = 0;
      void operator()(const char*, const char*, double& v) { if (i++ == n) v += 0.25; }
      void operator()(const char*, const char*, std::uint32_t& v) { if (i++ == n) v += 1; }
      void operator()(const char*, const char*, bool& v) { if (i++ == n) v = !v; }
      void operator()(const char*, const char*, double& v, estimator::NotInFile) { if (i++ == n) v += 0.25; }
    } nth{n};
    visit_estimator_config(c, nth);
    EXPECT_TRUE(hashes.insert(estimator::config_hash(c)).second) << all.fields[n].first;
  }
  VehicleParams p = kXcelsiorCharge40;
  const std::uint32_t h = estimator::loaded_hash(p, EstimatorConfig{});
  p.capacity_Ah *= 0.92;
  EXPECT_NE(estimator::loaded_hash(p, EstimatorConfig{}), h);
  EXPECT_NE(h, estimator::config_hash(EstimatorConfig{}));
}

TEST(EstimatorConfigToml, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(parse_error("[thermal]\nheater = 1.0\n"), "f.toml:2:1: unknown key \"heater\" in [thermal]");
  EXPECT_EQ(parse_error("[rest]\n[heater]\nx = 1\n").rfind("f.toml:2:2: unknown group [heater] (groups: ", 0), 0u);
  EXPECT_EQ(parse_error("[faults.wheel_speed]\nmin = 0\n").rfind("f.toml:1:9: unknown signal [faults.wheel_speed]", 0),
            0u);
  EXPECT_EQ(parse_error("\n[thermal]\nheater_W = \"ten\"\n"),
            "f.toml:3:12: thermal.heater_W: expected a number, got a string");
  EXPECT_EQ(parse_error("[route]\nquota = 1.5\n"), "f.toml:2:9: route.quota: expected an integer, got a float");
  EXPECT_EQ(parse_error("[route]\nquota = -1\n"), "f.toml:2:9: route.quota: -1 is not a 32-bit unsigned integer");
  EXPECT_EQ(parse_error("[faults.pack_voltage]\noptional = 1\n"),
            "f.toml:2:12: faults.pack_voltage.optional: expected true or false, got an integer");
  EXPECT_EQ(parse_error("[faults.vehicle_speed]\ncycle_s = 0.1\n"),
            "f.toml:2:1: faults.vehicle_speed.cycle_s: a signal's cycle time is the DBC's (dbc/busrange.dbc), not a "
            "setting");
  EXPECT_EQ(parse_error("thermal = 3\n"), "f.toml:1:11: thermal must be a table ([thermal]), got an integer");
  // A value out of its range is located at its key.
  EXPECT_EQ(parse_error("[window]\n\nlength_m = -5.0\n").rfind("f.toml:3:12: window.length_m: invalid value", 0), 0u);
  // Invalid through another key: at the key the check names, if the file sets it.
  EXPECT_EQ(parse_error("[thermal]\nheater_on_C = 12.0\n").rfind("f.toml: thermal.heater_off_C: invalid value", 0), 0u);
  // TOML syntax.
  EXPECT_EQ(parse_error("[rest\n").rfind("f.toml:1:", 0), 0u);
}

TEST(EstimatorConfigToml, AFailedLoadLeavesTheConfigurationAlone) {
  EstimatorConfig c;
  c.thermal.heater_W = 1234.0;
  std::string error;
  EXPECT_FALSE(parse_estimator_config_toml("[thermal]\nheater_W = 5.0\nheater_on_C = 99.0\n", "f.toml", c, error));
  EXPECT_EQ(c.thermal.heater_W, 1234.0);
  EXPECT_EQ(load_estimator_config_file(kDataDir + "/config/no_such_file.toml", c, error), Status::kNotFound);
  EXPECT_NE(error.find("no_such_file.toml: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace busrange::sim
