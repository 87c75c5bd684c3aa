// The virtual bus's CAN side: rates, the sensor error statistics after DBC
// quantisation, drive-mode impairments, and determinism of whole scenarios.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "dbc/busrange_dbc_bus.hpp"
#include "sim/vbus/scenarios/scenarios.hpp"
#include "sim/vbus/sensors/sensor_bus.hpp"
#include "tests/unit/sim/vbus/vbus_test_util.hpp"

namespace busrange::sim {
namespace {
namespace bus = busrange::dbc::bus;

PlantState constant_truth() {
  PlantState s;
  s.battery_current_A = 120.0;
  s.motor_current_A = 105.0;
  s.aux_current_A = 15.0;
  s.dcdc_voltage_V = 540.0;
  s.battery_voltage_V = 540.0;
  s.speed_m_s = 10.0;
  s.pack_temp_C = 25.0;
  s.ambient_C = 20.0;
  s.key_on = true;
  return s;
}

std::vector<hal::CanFrame> run_sensors(const SensorParams& p, LogMode mode, std::uint64_t seed, int steps,
                                       PlantState s = constant_truth()) {
  SensorBus sb(p, mode, seed, 0.01, 0);
  std::vector<hal::CanFrame> frames;
  for (int k = 1; k <= steps; ++k) {
    s.time_s = k * 0.01;
    sb.sample(s, RouteInfo{});
    sb.drain(false, [&](const hal::CanFrame& f) { frames.push_back(f); });
  }
  sb.drain(true, [&](const hal::CanFrame& f) { frames.push_back(f); });
  return frames;
}

TEST(SensorBus, DynoSendsEveryMessageAtItsDbcRate) {
  const auto frames = run_sensors(SensorParams{}, LogMode::kDyno, 1, 10000);  // 100 s
  std::map<std::uint32_t, int> count;
  for (const auto& f : frames) ++count[f.id];
  // Every message goes out on the first tick, then once per period.
  EXPECT_EQ(count[bus::BMS_BattCurrent::kId], 10000);
  EXPECT_EQ(count[bus::TractionInverter_Current::kId], 10000);
  EXPECT_EQ(count[bus::AuxInverter_Current::kId], 10000);
  EXPECT_EQ(count[bus::DcDc_Voltage::kId], 10000);
  EXPECT_EQ(count[bus::VehicleSpeed::kId], 1001);
  EXPECT_EQ(count[bus::BMS_Limits::kId], 1001);
  EXPECT_EQ(count[bus::Body_Status::kId], 1001);
  EXPECT_EQ(count[bus::PackMeter_Measure::kId], 101);
  EXPECT_EQ(count[bus::BMS_Temperature::kId], 101);
  EXPECT_EQ(count[bus::Route_Command::kId], 101);
  // Synchronous: every battery-current frame exactly 10 ms after the previous one.
  std::int64_t last = -1;
  for (const auto& f : frames) {
    if (f.id != bus::BMS_BattCurrent::kId) continue;
    if (last >= 0) {
      EXPECT_EQ(f.timestamp_us - last, 10000);
    }
    last = f.timestamp_us;
  }
}

struct Stats {
  double mean = 0, std = 0;
  int n = 0;
};

template <typename Msg, typename Get>
Stats decoded_stats(const std::vector<hal::CanFrame>& frames, Get get) {
  std::vector<double> v;
  for (const auto& f : frames) {
    if (f.id != Msg::kId) continue;
    Msg m{};
    EXPECT_EQ(bus::decode(Span<const std::uint8_t>(f.data.data(), f.length), m), Status::kOk);
    v.push_back(get(m));
  }
  Stats s;
  s.n = static_cast<int>(v.size());
  for (double x : v) s.mean += x / s.n;
  for (double x : v) s.std += (x - s.mean) * (x - s.mean) / (s.n - 1);
  s.std = std::sqrt(s.std);
  return s;
}

// Mean within 5 standard errors, std within 5 of its standard errors (1/sqrt(2n)),
// quantisation (step^2/12) included.
void expect_channel(const Stats& s, const SensorChannelParams& c, double truth, double step) {
  const double expected_std = std::sqrt(c.noise_std * c.noise_std + step * step / 12.0);
  const double expected_mean = truth * (1 + c.gain_error) + c.offset;
  EXPECT_NEAR(s.mean, expected_mean, 5 * expected_std / std::sqrt(s.n) + step / 2);
  EXPECT_NEAR(s.std, expected_std, 5 * expected_std / std::sqrt(2.0 * s.n));
}

TEST(SensorBus, NoiseOffsetAndGainMatchTheConfiguration) {
  SensorParams p;
  p.battery_current = {0.2, 0.003, 0.4};
  p.motor_current = {-1.0, -0.01, 2.0};
  const auto frames = run_sensors(p, LogMode::kDyno, 7, 40000);
  expect_channel(decoded_stats<bus::BMS_BattCurrent>(frames, [](const auto& m) { return m.BattCurrent_A; }),
                 p.battery_current, 120.0, 0.05);
  expect_channel(decoded_stats<bus::TractionInverter_Current>(frames, [](const auto& m) { return m.MotorInverterCurrent_A; }),
                 p.motor_current, 105.0, 0.05);
  expect_channel(decoded_stats<bus::DcDc_Voltage>(frames, [](const auto& m) { return m.DcDcVoltage_V; }),
                 p.dcdc_voltage, 540.0, 0.02);
  // The gain error is visible: 0.3 % of 120 A is 0.36 A, far outside the standard error.
  const Stats b = decoded_stats<bus::BMS_BattCurrent>(frames, [](const auto& m) { return m.BattCurrent_A; });
  EXPECT_GT(b.mean - 120.0, 0.5);
}

TEST(SensorBus, NoiselessChannelIsQuantisedToTheDbcStep) {
  SensorParams p;
  p.battery_current = {0.0, 0.0, 0.0};
  PlantState truth = constant_truth();
  truth.battery_current_A = 120.013;  // rounds to the 0.05 A step: 120.0
  const auto frames = run_sensors(p, LogMode::kDyno, 1, 100, truth);
  const Stats s = decoded_stats<bus::BMS_BattCurrent>(frames, [](const auto& m) { return m.BattCurrent_A; });
  EXPECT_NEAR(s.mean, 120.0, 1e-9);
  EXPECT_NEAR(s.std, 0.0, 1e-9);
}

TEST(SensorBus, DriveModeJittersDropsAndLeavesGaps) {
  SensorParams p;
  p.drive.gaps_per_hour = 120;  // enough gaps in 10 minutes to see them
  const auto frames = run_sensors(p, LogMode::kDrive, 3, 60000);  // 600 s
  int batt = 0, off_grid = 0;
  std::int64_t last = -1, longest_gap = 0, prev_ts = -1;
  for (const auto& f : frames) {
    EXPECT_GE(f.timestamp_us, prev_ts);  // the log stays in time order
    prev_ts = f.timestamp_us;
    if (f.id != bus::BMS_BattCurrent::kId) continue;
    ++batt;
    if (last >= 0) {
      longest_gap = std::max(longest_gap, f.timestamp_us - last);
      if (std::llabs(f.timestamp_us - last - 10000) > 500) ++off_grid;
    }
    last = f.timestamp_us;
  }
  EXPECT_LT(batt, 60000 * 0.97);       // drops and gaps
  EXPECT_GT(batt, 60000 * 0.6);
  EXPECT_GT(off_grid, batt / 10);      // inconsistent intervals
  EXPECT_GT(longest_gap, 1000000);     // a gap of more than a second
}

TEST(SensorBus, SeedDeterminesTheFrames) {
  const auto a = run_sensors(SensorParams{}, LogMode::kDrive, 11, 3000);
  const auto b = run_sensors(SensorParams{}, LogMode::kDrive, 11, 3000);
  const auto c = run_sensors(SensorParams{}, LogMode::kDrive, 12, 3000);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].timestamp_us, b[i].timestamp_us);
    EXPECT_EQ(a[i].data, b[i].data);
  }
  bool differs = a.size() != c.size();
  for (std::size_t i = 0; !differs && i < a.size(); ++i) differs = a[i].data != c[i].data;
  EXPECT_TRUE(differs);
}

TEST(Pcg32, MatchesTheReferenceStreamAndIrwinHallMoments) {
  // pcg32-global demo, seed 42 stream 54: first outputs 0xa15c02b7 0x7b47f409.
  Pcg32 r(42, 54);
  EXPECT_EQ(r.next(), 0xa15c02b7u);
  EXPECT_EQ(r.next(), 0x7b47f409u);
  Pcg32 g(1);
  double m = 0, v = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = g.normal();
    m += x / n;
    v += x * x / n;
  }
  EXPECT_NEAR(m, 0.0, 5 / std::sqrt(double(n)));
  EXPECT_NEAR(v, 1.0, 5 * std::sqrt(2.0 / n));
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string drive_log(std::uint64_t seed, const std::string& stem) {
  ScenarioConfig c;
  c.seed = seed;
  c.log_path = testing::TempDir() + stem + ".log.gz";
  c.truth_path = testing::TempDir() + stem + "_truth.csv";
  run_drive(c, test::load_cycle("CYC_ARTERIAL"), 1, 0);
  return slurp(c.log_path) + slurp(c.truth_path);
}

TEST(Scenario, SameSeedSameBytesOtherSeedOtherBytes) {
  const std::string a = drive_log(5, "vbus_a"), b = drive_log(5, "vbus_b"), c = drive_log(6, "vbus_c");
  EXPECT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
}

TEST(Scenario, RangeReachesTheReserveAndCountsDown) {
  ScenarioConfig c;
  c.initial_soc = c.plant.vehicle.reserve_soc + 0.03;  // a short run
  c.truth_path = testing::TempDir() + "vbus_range_truth.csv";
  c.truth_every = 100;
  const ScenarioResult r = run_range(c, test::load_cycle("CYC_ARTERIAL"), 60);
  EXPECT_LE(r.final_soc, c.plant.vehicle.reserve_soc);
  EXPECT_NEAR(r.true_range_km, r.distance_m * 1e-3, 1e-9);
  // ~13 kWh over ~1.5 kWh/km: 5 to 15 km.
  EXPECT_GT(r.true_range_km, 5);
  EXPECT_LT(r.true_range_km, 15);
  std::ifstream in(c.truth_path);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  const double remaining = std::stod(first.substr(first.rfind(',') + 1));
  EXPECT_NEAR(remaining, r.true_range_km, 0.01);
}

TEST(Scenario, ChargeRaisesSocWithTheKeyOff) {
  ScenarioConfig c;
  c.initial_soc = 0.3;
  c.mode = LogMode::kDyno;  // every frame: the counts are exact
  c.log_path = testing::TempDir() + "vbus_charge.log";
  const ScenarioResult r = run_charge(c, 600, 150);
  EXPECT_GT(r.final_soc, 0.34);
  EXPECT_GT(r.energy.charger, 0);
  // With the key off the traction inverter is silent: fewer of its frames than BMS ones.
  std::ifstream in(c.log_path);
  std::string line;
  int inverter = 0, battery = 0;
  while (std::getline(in, line)) {
    inverter += line.find(" 0CFF11EF#") != std::string::npos;
    battery += line.find(" 0CFF10F3#") != std::string::npos;
  }
  EXPECT_EQ(inverter, 12000);  // the two key-on minutes
  EXPECT_EQ(battery, 72000);   // key on + charging
}

}  // namespace
}  // namespace busrange::sim
