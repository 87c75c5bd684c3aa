// The matrix of unseen buses (issue 11): for each drawn plant (plant_draw.hpp) a three-day
// service run (sim::run_service) streamed into the firmware app, which is built from the
// nominal vehicle file and the default configuration and learns the bus in service:
//   day 0  learn_laps laps of the route, key-off, depot rest, the depot charge to 0.95, night;
//   day 1  laps until the true SoC reaches the reserve (the range run), depot, charge, night;
//   day 2  check_laps laps (after the second depot charge).
// The ECU is powered while the bus is (key on, or charging with the ECU awake): at each
// power-up a new EcuApp is built and restores the NV record (a real ECU's RAM is gone), and it
// runs on 0.3 s after the power goes so it sees the key-off and saves.
//
// Scores (docs/figures.md, the matrix):
//  - range (day 1, from 10 % of the day's distance on): max |range - true remaining| in % of
//    the day's true total range; band coverage (low <= true <= high);
//  - after the second depot charge (day 2): max |SoC - true| (pp) and |SoH - true SoH|;
//  - on every day (ServiceScore::days): the same SoC and SoH errors and the SoC error over
//    the estimator's stated uncertainty (soc_uncertainty), samples while the SoC is shown.
// Other runs of service days (the soak, soak_report.cpp) give their own days' laps
// (ServiceRunSpec::day_laps) and watch the app through ServiceHooks.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "firmware/app/ecu_app.hpp"
#include "sim/vbus/plant/plant_params.hpp"
#include "sim/vbus/scenarios/mission.hpp"
#include "sim/vbus/sensors/sensor_bus.hpp"
#include "tests/system/accuracy/accuracy_harness.hpp"

namespace busrange::accuracy {

// What a caller may watch while the app runs (each optional). Those called inside or
// around the app's tick (delivered, before_tick, ticked) must not allocate when the caller
// counts allocations.
struct ServiceHooks {
  // After each power-up (a new EcuApp, the NV record restored: power_up()'s Status).
  std::function<void(const app::EcuApp&, std::int64_t now_us, Status restored)> powered_up;
  // Each frame the app receives (inside its tick).
  std::function<void(const hal::CanFrame&)> delivered;
  std::function<void(std::int64_t t_us)> before_tick;
  std::function<void(const app::EcuApp&, std::int64_t t_us, const sim::MissionContext&)> ticked;
  // After shut_down() (the record saved), before the app goes.
  std::function<void(const app::EcuApp&, std::int64_t t_us)> shut_down;
};

struct ServiceRunSpec {
  std::string name;
  sim::PlantParams plant;
  double true_soh = 1.0;             // plant capacity / the vehicle file's nominal
  std::uint64_t seed = 1;            // the mission's and the sensors'
  std::string cycle = "CYC_OCC";
  int learn_laps = 8;
  int check_laps = 3;
  bool ecu_awake_while_charging = true;
  EstimatorSetup estimator{};
  // Empty: the matrix's three days (learn_laps, laps to the reserve, check_laps). Else one
  // entry a day (laps of `cycle`), no reserve day; the last day ends after its duty.
  std::vector<int> day_laps;
  // The matrix's blocks (issue 11), days 2 and 3 after the range run (empty: day 2 is check_laps
  // laps of `cycle`, no day 3): one lap of `cycle` (RouteId 1), then block_laps laps of
  // block_cycle (RouteId 2). Day 2 announces the change through RouteId and the ECU has the
  // block [1, 2 x block_laps] (block_routes); day 3 drives the same and announces nothing, and
  // the ECU has only its plan, route 1 (laps of it, plan_routes). Both files list routes 1 and 2.
  std::string block_cycle;
  int block_laps = 3;
  std::string block_routes;  // route table file (data/routes/...)
  std::string plan_routes;
  bool keep_samples = true;          // false: only the per-day scores (a week in constant memory)
  sim::LogMode log_mode = sim::LogMode::kDrive;  // kDyno: a clean bus (no drops, gaps, jitter or late sources)
  const ServiceHooks* hooks = nullptr;
};

struct ServiceSample {
  int day = 0;
  double t_s = 0, distance_m = 0, true_soc = 0, soc = 0, soh = 0;
  double range_km = 0, range_low_km = 0, range_high_km = 0;
  int basis = 0;
  bool soc_valid = true;    // false: the bus shows NotAvailable (not scored)
  bool route_valid = false;  // Est_Route: a route-end SoC is shown
  bool route_lookback = false;
  double route_end_soc = 0;
  int route_id = 0;          // the route driven (the truth)
};

// One service day's scores over its samples with the SoC shown (duty and layovers).
struct ServiceDayScore {
  std::uint64_t samples = 0;
  double max_soc_error_pp = 0;         // max |SoC - true|
  double max_soc_error_over_stated = 0;  // max |SoC - true| / soc_uncertainty
  double min_stated_pp = 1e9, max_stated_pp = 0;  // soc_uncertainty over the day
  double max_soh_error = 0;            // max |SoH - true SoH|
  double soh_end = 0;
  // The estimator's R0 at the day's last sample, and the plant's there (its R0 at the pack's
  // temperature: the vehicle's x the draw's factor x the cells' resistance-vs-temperature curve).
  double r0_learnt_ohm = 0, r0_true_ohm = 0;
  bool r0_learnt = false;
  // The SoC below which the BMS charge limit stops cutting regen: the estimator's at the day's
  // last sample (ChargeLimitLearner::free_soc at the pack's temperature) and the plant's (the
  // highest SoC where its charge curve is within 3 % of its top).
  double knee_learnt = 0, knee_true = 0;
  double knee_first = -1;  // the estimator's at the day's first sample (day 1: after the night's charge)
  // The estimator's battery-heater power at the day's last sample (the prior until a step is
  // learnt) and its steps; the plant's is spec.plant.pack.heater_W (scored, never given).
  double heater_W = 0;
  unsigned heater_steps = 0;
};

struct ServiceScore {
  std::string name;
  double true_soh = 1;
  double range_total_km = 0;         // day 1's true total range
  double max_range_error_pct = 0;    // day 1 from 10 % on, % of the total
  double mean_range_error_pct = 0;
  double band_coverage = 0;
  std::uint64_t range_points = 0;
  double max_soc_error_after_pp = 0; // day 2
  double max_soh_error_after = 0;    // day 2, |soh - true| (fraction)
  double soh_end = 0;
  // The blocks (ServiceRunSpec::block_cycle): max |route-end SoC - the true SoC at the block's
  // end| (pp), announced from 10 % of the block's distance, unannounced from 1 km after the change.
  bool have_blocks = false;
  double block_announced_pp = 0;
  double block_unannounced_pp = 0;
  double block_km = 0;
  double block_change_km = 0;  // day 3: where the change came
  std::uint64_t block_announced_points = 0, block_unannounced_points = 0;    // samples scored (1 s)
  std::uint64_t block_announced_unshown = 0, block_unannounced_unshown = 0;  // of them NotAvailable (more than half: fails)
  double wall_s = 0;
  int power_ups = 0;
  std::vector<ServiceDayScore> days;
  std::vector<ServiceSample> samples;  // empty unless keep_samples
};

// Runs one draw. Throws SetupError (a file of the setup) or sim::ScenarioError.
ServiceScore run_service_streamed(const ServiceRunSpec& spec);

}  // namespace busrange::accuracy
