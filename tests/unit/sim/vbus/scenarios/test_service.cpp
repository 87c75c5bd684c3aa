// busrange vbus service (issue 11): the day's sequence and its timing, what the CAN bus
// carries in each phase (KeyState Charging, the BMS on the charger, Body_Status at 100 ms
// through the coarse night steps), the energy balance with the charger, route changes, the
// reserve day, the truth columns and the options it refuses.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "dbc/busrange_dbc_bus.hpp"
#include "sim/vbus/scenarios/service.hpp"
#include "tests/unit/sim/vbus/vbus_test_util.hpp"

namespace busrange::sim {
namespace {
namespace bus = busrange::dbc::bus;

constexpr double kDay_s = 3600;      // a short day: the night is what is left of an hour
constexpr double kLayover_s = 60;
constexpr double kDepotRest_s = 300;

const DriveCycle& cbd() {
  static const DriveCycle c = test::load_cycle("CYC_CBDBUS");  // 574 s
  return c;
}

ServiceOptions short_service(int days) {
  ServiceOptions o;
  o.days = days;
  o.day_legs = {{RouteLeg{&cbd(), 1, 42}}};
  o.layover_s = kLayover_s;
  o.depot_rest_before_charge_s = kDepotRest_s;
  o.charge_to_soc = 0.52;  // a few minutes on the charger
  o.day_length_s = kDay_s;
  return o;
}

ScenarioConfig short_config() {
  ScenarioConfig c;
  c.initial_soc = 0.5;
  c.mode = LogMode::kDyno;  // every frame on time: the counts are exact
  return c;
}

struct Step {
  double t_s, dt_s;
  int day;
  ServicePhase phase;
  bool ecu_powered, key_on;
  std::uint16_t route_id;
};

TEST(ServiceScenario, DaysFollowDutyKeyOffRestChargeAndNightAtTheirTimes) {
  ScenarioConfig c = short_config();
  std::vector<Step> steps;
  c.on_step = [&steps](const PlantState& s, const MissionContext& m, double remaining) {
    EXPECT_EQ(remaining, -1);
    const double dt = steps.empty() ? s.time_s : s.time_s - steps.back().t_s;
    steps.push_back({s.time_s, dt, m.day, m.phase, m.ecu_powered, s.key_on, m.route_id});
  };
  const ServiceOptions o = short_service(3);
  const ScenarioResult r = run_service(c, o);

  // The phases in order, each day.
  std::vector<std::pair<int, ServicePhase>> seq;
  for (const Step& s : steps) {
    if (seq.empty() || seq.back() != std::pair{s.day, s.phase}) seq.emplace_back(s.day, s.phase);
  }
  using P = ServicePhase;
  const std::vector<std::pair<int, ServicePhase>> expected = {
      {0, P::kDuty}, {0, P::kLayover}, {0, P::kDepotRest}, {0, P::kCharging}, {0, P::kNightRest},
      {1, P::kDuty}, {1, P::kLayover}, {1, P::kDepotRest}, {1, P::kCharging}, {1, P::kNightRest},
      {2, P::kDuty}, {2, P::kLayover}};
  ASSERT_EQ(seq.size(), expected.size());
  for (std::size_t i = 0; i < seq.size(); ++i) {
    EXPECT_EQ(seq[i].first, expected[i].first) << i;
    EXPECT_STREQ(to_string(seq[i].second), to_string(expected[i].second)) << i;
  }

  // Timing: key-on at d x day_length_s, a lap and its layover, the depot rest, the last day
  // ending after its duty.
  const double lap_s = cbd().duration_s() + kLayover_s;
  ASSERT_EQ(r.days.size(), 3u);
  for (int d = 0; d < 3; ++d) {
    const ServiceDay& day = r.days[static_cast<std::size_t>(d)];
    EXPECT_NEAR(day.key_on_s, d * kDay_s, 1e-6) << d;
    EXPECT_NEAR(day.key_off_s - day.key_on_s, lap_s, 1e-6) << d;
    EXPECT_EQ(day.laps, 1);
    EXPECT_GT(day.distance_m, 0.95 * cbd().distance_m());
    EXPECT_LT(day.soc_at_key_off, day.soc_at_key_on);
    if (d < 2) {
      EXPECT_NEAR(day.charge_start_s - day.key_off_s, kDepotRest_s, 1e-6) << d;
      EXPECT_EQ(day.charge_end, "soc");
      EXPECT_GE(day.soc_after_charge, o.charge_to_soc);
      EXPECT_LT(day.soc_after_charge, o.charge_to_soc + 1e-4);  // stopped at once
      EXPECT_GT(day.charger_kWh, 3) << d;  // >= 1 % of a 450 kWh pack
      EXPECT_LT(day.charge_end_s, (d + 1) * kDay_s);
    } else {
      EXPECT_EQ(day.charge_end, "");
      EXPECT_EQ(day.charge_start_s, -1);
      EXPECT_EQ(day.soc_after_charge, -1);
    }
  }
  EXPECT_NEAR(r.duration_s, 2 * kDay_s + lap_s, 1e-6);
  EXPECT_EQ(r.laps, 3);
  EXPECT_NEAR(steps.back().t_s, r.duration_s, 1e-9);

  // Each phase's step, key and ECU power; the first step of day d ends 10 ms after d x day_length_s.
  std::map<int, double> first_of_day;
  for (const Step& s : steps) {
    first_of_day.emplace(s.day, s.t_s);
    const bool driving = s.phase == P::kDuty || s.phase == P::kLayover;
    EXPECT_EQ(s.key_on, driving);
    EXPECT_EQ(s.ecu_powered, driving || s.phase == P::kCharging);
    EXPECT_EQ(s.route_id, driving ? 42 : 0);
    if (driving || s.phase == P::kCharging) {
      EXPECT_NEAR(s.dt_s, 0.01, 1e-6) << to_string(s.phase) << " at " << s.t_s;
    } else {
      EXPECT_LE(s.dt_s, 1.0 + 1e-6) << to_string(s.phase) << " at " << s.t_s;
    }
  }
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(first_of_day[d], d * kDay_s + 0.01, 1e-6) << d;
  // The rests are stepped coarsely: their steps are ~1 s (a remainder may be shorter).
  std::size_t rest_steps = 0;
  for (const Step& s : steps) rest_steps += s.phase == P::kDepotRest || s.phase == P::kNightRest;
  const double rest_s = 2 * kDay_s + lap_s - 3 * lap_s - (r.days[0].charge_end_s - r.days[0].charge_start_s) -
                        (r.days[1].charge_end_s - r.days[1].charge_start_s);
  EXPECT_NEAR(static_cast<double>(rest_steps), rest_s, 4.0);
}

// What the bus carries: Body_Status every 100 ms (also through the coarse night steps), KeyState
// Run / Charging / Off, the BMS and pack meter on the charger, the inverters with the key on only.
struct FrameCounts {
  std::uint64_t body = 0, inverter = 0, battery = 0, pack_meter = 0;
  std::map<int, std::uint64_t> key_state;
  std::int64_t max_body_gap_us = 0;
};

FrameCounts count_frames(bool awake) {
  ScenarioConfig c = short_config();
  FrameCounts n;
  std::int64_t last_body = -1;
  c.on_frame = [&](const hal::CanFrame& f) {
    if (f.id == bus::Body_Status::kId) {
      ++n.body;
      ++n.key_state[f.data[0] & 0x0F];
      if (last_body >= 0) n.max_body_gap_us = std::max(n.max_body_gap_us, f.timestamp_us - last_body);
      last_body = f.timestamp_us;
    }
    n.inverter += f.id == bus::TractionInverter_Current::kId;
    n.battery += f.id == bus::BMS_BattCurrent::kId;
    n.pack_meter += f.id == bus::PackMeter_Measure::kId;
  };
  ServiceOptions o = short_service(2);
  o.ecu_awake_while_charging = awake;
  const ScenarioResult r = run_service(c, o);
  const double key_on_s = r.days[0].key_off_s - r.days[0].key_on_s + r.days[1].key_off_s - r.days[1].key_on_s;
  const double charge_s = r.days[0].charge_end_s - r.days[0].charge_start_s;
  EXPECT_NEAR(static_cast<double>(n.body), r.duration_s / 0.1, 1.5);
  EXPECT_NEAR(static_cast<double>(n.inverter), key_on_s / 0.01, 1.5);
  EXPECT_NEAR(static_cast<double>(n.battery), (key_on_s + charge_s) / 0.01, 2.5);
  EXPECT_NEAR(static_cast<double>(n.key_state[2]), key_on_s / 0.1, 1.5);
  EXPECT_NEAR(static_cast<double>(n.pack_meter), key_on_s + charge_s, 2.5);
  // 100 ms; within a tick frames follow 250 us apart, so Body_Status moves by its place in the tick.
  EXPECT_LE(n.max_body_gap_us, 100000 + 10 * 250);
  if (awake) {
    EXPECT_NEAR(static_cast<double>(n.key_state[4]), charge_s / 0.1, 1.5);
  }
  return n;
}

TEST(ServiceScenario, BusCarriesKeyStateChargingAndTheBmsWhileCharging) {
  FrameCounts n = count_frames(true);
  EXPECT_GT(n.key_state[4], 1000u);  // minutes on the charger
  EXPECT_GT(n.key_state[0], 10000u);
  EXPECT_EQ(n.key_state.size(), 3u);  // Off, Run, Charging: nothing else
}

TEST(ServiceScenario, EcuOffWhileChargingSendsNoKeyStateCharging) {
  FrameCounts n = count_frames(false);
  EXPECT_EQ(n.key_state.count(4), 0u);
  EXPECT_EQ(n.key_state.size(), 2u);  // Off, Run
}

TEST(ServiceScenario, EnergyBalanceClosesWithTheCharger) {
  ScenarioConfig c = short_config();
  c.mode = LogMode::kDrive;
  ServiceOptions o = short_service(3);
  o.charge_to_soc = 0.9;  // into the BMS taper (140 A at 85 %): the charger gives less than offered
  o.day_length_s = 3 * 3600;
  const ScenarioResult r = run_service(c, o);
  const PlantEnergy_J& e = r.energy;
  const double scale = e.charger + std::abs(e.cells) + e.aux;
  const double residual = e.uses() - (e.cells + e.charger);
  std::printf("service energy: charger %.4f kWh, cells %.4f kWh, uses %.4f kWh, residual %.3e J (%.3e of the scale)\n",
              e.charger / 3.6e6, e.cells / 3.6e6, e.uses() / 3.6e6, residual, residual / scale);
  EXPECT_NEAR(residual, 0, 1e-9 * scale);
  double charger_kWh = 0;
  const double capacity_Ah = c.plant.vehicle.capacity_As() / 3600;
  for (const ServiceDay& d : r.days) {
    charger_kWh += d.charger_kWh;
    if (d.soc_after_charge < 0) continue;
    EXPECT_EQ(d.charge_end, "soc") << d.day;
    // Tapered: less than the offered 150 kW over the whole charge.
    EXPECT_LT(d.charger_kWh, 0.95 * o.charger_kW * (d.charge_end_s - d.charge_start_s) / 3600) << d.day;
    // The depot rest draws nothing: the charge counted is the SoC gained on the charger.
    EXPECT_NEAR(d.charge_Ah, (d.soc_after_charge - d.soc_at_key_off) * capacity_Ah, 1e-3) << d.day;
  }
  EXPECT_GT(charger_kWh, 150);  // 0.49 -> 0.9 of a ~450 kWh pack, then a top-up
  EXPECT_NEAR(charger_kWh * 3.6e6, e.charger, 1e-9 * e.charger);
}

TEST(ServiceScenario, UnannouncedRouteChangeKeepsTheFirstRouteIdOnTheBus) {
  const DriveCycle& arterial = [] () -> const DriveCycle& {
    static const DriveCycle a = test::load_cycle("CYC_ARTERIAL");
    return a;
  }();
  for (const bool announce : {true, false}) {
    ScenarioConfig c = short_config();
    std::map<int, std::uint64_t> on_bus, truth;
    c.on_frame = [&](const hal::CanFrame& f) {
      if (f.id == bus::Route_Command::kId) ++on_bus[f.data[0] | f.data[1] << 8];
    };
    c.on_step = [&](const PlantState& s, const MissionContext& m, double) {
      if (s.key_on) ++truth[m.route_id];
    };
    ServiceOptions o = short_service(1);
    o.day_legs = {{RouteLeg{&cbd(), 1, 42}, RouteLeg{&arterial, 2, 43}}};
    o.announce_route_changes = announce;
    const ScenarioResult r = run_service(c, o);
    EXPECT_EQ(r.laps, 3);
    EXPECT_EQ(truth.size(), 2u);
    EXPECT_GT(truth[43], 0u);
    EXPECT_EQ(on_bus.size(), announce ? 2u : 1u) << announce;
    EXPECT_GT(on_bus[42], 0u);
  }
}

TEST(ServiceScenario, LastDayToReserveEndsAtTheReserve) {
  ScenarioConfig c = short_config();
  c.initial_soc = c.plant.vehicle.reserve_soc + 0.02;
  ServiceOptions o = short_service(1);
  o.last_day_to_reserve = true;
  const ScenarioResult r = run_service(c, o);
  ASSERT_EQ(r.days.size(), 1u);
  EXPECT_TRUE(r.days[0].reached_reserve);
  EXPECT_LE(r.final_soc, c.plant.vehicle.reserve_soc);
  EXPECT_GT(r.final_soc, c.plant.vehicle.reserve_soc - 1e-4);
  EXPECT_GT(r.duration_s, cbd().duration_s() + kLayover_s);  // more than the leg's one lap
}

TEST(ServiceScenario, TruthCsvGainsDayAndPhaseAtTheEnd) {
  ScenarioConfig c = short_config();
  c.truth_path = testing::TempDir() + "vbus_service_truth.csv";
  c.truth_every = 100;
  run_service(c, short_service(2));
  std::ifstream in(c.truth_path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.substr(0, 7), "time_s,");
  const std::string tail = ",lap,stop,layover,true_remaining_range_km,day,phase";
  ASSERT_GT(line.size(), tail.size());
  EXPECT_EQ(line.substr(line.size() - tail.size()), tail);
  std::map<std::string, int> day_phase;
  double last_t = -1, max_gap = 0;
  while (std::getline(in, line)) {
    const std::size_t p = line.rfind(','), d = line.rfind(',', p - 1);
    ++day_phase[line.substr(d + 1)];
    const double t = std::stod(line.substr(0, line.find(',')));
    if (last_t >= 0) max_gap = std::max(max_gap, t - last_t);
    last_t = t;
  }
  for (const char* k : {"0,0", "0,1", "0,2", "0,3", "0,4", "1,0", "1,1"}) EXPECT_GT(day_phase[k], 0) << k;
  EXPECT_EQ(day_phase.count("1,3"), 0u);  // no charge after the last day
  // A row per second; where a 1 s rest step follows the 10 ms steps, the row comes at its end.
  EXPECT_LE(max_gap, 2.0 + 1e-6);
}

TEST(ServiceScenario, RefusesOptionsItCannotRun) {
  const ScenarioConfig c = short_config();
  ServiceOptions o = short_service(2);
  o.day_legs.clear();
  EXPECT_THROW(run_service(c, o), ScenarioUsageError);
  o = short_service(2);
  o.day_legs = {{RouteLeg{nullptr, 1, 1}}};
  EXPECT_THROW(run_service(c, o), ScenarioUsageError);
  o = short_service(2);
  o.day_legs[0][0].laps = 0;
  EXPECT_THROW(run_service(c, o), ScenarioUsageError);
  o = short_service(2);
  o.day_length_s = 700;  // the lap and the depot rest do not fit
  EXPECT_THROW(run_service(c, o), ScenarioUsageError);
  o = short_service(2);
  o.rest_step_s = 0.015;
  EXPECT_THROW(run_service(c, o), ScenarioUsageError);
  o = short_service(2);
  o.charge_to_soc = 1.5;
  EXPECT_THROW(run_service(c, o), ScenarioUsageError);
  o = short_service(2);
  o.charger_kW = std::nan("");
  EXPECT_THROW(run_service(c, o), ScenarioUsageError);
}

TEST(ServiceScenario, SameSeedSameBytes) {
  const auto run = [](std::uint64_t seed, const std::string& stem) {
    ScenarioConfig c = short_config();
    c.mode = LogMode::kDrive;
    c.seed = seed;
    c.log_path = testing::TempDir() + stem + ".log";
    c.truth_path = testing::TempDir() + stem + "_truth.csv";
    c.truth_every = 50;
    ServiceOptions o = short_service(2);
    o.layover_s = 0;
    run_service(c, o);
    std::ifstream a(c.log_path), b(c.truth_path);
    return std::string(std::istreambuf_iterator<char>(a), {}) + std::string(std::istreambuf_iterator<char>(b), {});
  };
  const std::string a = run(3, "svc_a"), b = run(3, "svc_b"), other = run(4, "svc_c");
  EXPECT_GT(a.size(), 1000000u);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == other);
}

}  // namespace
}  // namespace busrange::sim

namespace busrange::sim {
namespace {

// The wall time of three service days streamed through hooks that only count (the firmware-free
// cost the accuracy harness adds its ECU to): 12 laps of CYC_OCC a day, coarse rest steps and not.
// By hand: test_vbus --gtest_also_run_disabled_tests --gtest_filter='*ThreeDayWallTime*' (docs/vbus.md).
TEST(ServiceScenario, DISABLED_ThreeDayWallTime) {
  const DriveCycle occ = test::load_cycle("CYC_OCC");
  for (const double rest_step_s : {1.0, 0.01}) {
    ScenarioConfig c;
    c.initial_soc = 0.95;
    std::uint64_t frames = 0, steps = 0;
    c.on_frame = [&frames](const hal::CanFrame&) { ++frames; };
    c.on_step = [&steps](const PlantState&, const MissionContext&, double) { ++steps; };
    ServiceOptions o;
    o.day_legs = {{RouteLeg{&occ, 12, 42}}};
    o.rest_step_s = rest_step_s;
    const auto t0 = std::chrono::steady_clock::now();
    const ScenarioResult r = run_service(c, o);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("3 days, OCC x 12 a day, rest_step_s %.2f: %.1f h simulated, %.1f km, %llu frames, %llu steps, %.2f s wall\n",
                rest_step_s, r.duration_s / 3600, r.distance_m * 1e-3, static_cast<unsigned long long>(frames),
                static_cast<unsigned long long>(steps), wall);
    EXPECT_EQ(frames, r.frames);
  }
}

}  // namespace
}  // namespace busrange::sim
