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
//  - after the second depot charge (day 2): max |SoC - true| (pp) and |SoH - true SoH|.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/vbus/plant/plant_params.hpp"
#include "tests/system/accuracy/accuracy_harness.hpp"

namespace busrange::accuracy {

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
};

struct ServiceSample {
  int day = 0;
  double t_s = 0, distance_m = 0, true_soc = 0, soc = 0, soh = 0;
  double range_km = 0, range_low_km = 0, range_high_km = 0;
  int basis = 0;
  bool soc_valid = true;    // false: the bus shows NotAvailable (not scored)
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
  double wall_s = 0;
  int power_ups = 0;
  std::vector<ServiceSample> samples;
};

// Runs one draw. Throws SetupError (a file of the setup) or sim::ScenarioError.
ServiceScore run_service_streamed(const ServiceRunSpec& spec);

}  // namespace busrange::accuracy
