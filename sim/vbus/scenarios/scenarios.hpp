// The virtual bus's scenarios (busrange vbus): each runs the plant, writes the CAN log
// its sensors would produce (candump -L, gzip if the name ends in .gz) and a truth CSV
// (every truth_every plant steps; columns in docs/vbus.md).
//  - dyno:   the thesis's dyno day: coast-downs from several speeds, 1100 s, empty bus;
//  - drive:  laps of a drive cycle with stops, passengers and layovers at the terminus;
//  - range:  laps until the true SoC reaches VehicleParams::reserve_soc; the truth CSV
//            carries the true remaining range at every row (a second, identical pass);
//  - charge: a depot charging session framed by key-off / key-on;
//  - service: duty days with depot charges between them (service.hpp).
// Failures throw ScenarioError (the message names the file); options a scenario cannot
// run with throw ScenarioUsageError (a ScenarioError).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/plant/plant_params.hpp"
#include "sim/vbus/plant/virtual_bus.hpp"
#include "sim/vbus/scenarios/mission.hpp"
#include "sim/vbus/sensors/sensor_bus.hpp"

namespace busrange::sim {

struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct ScenarioUsageError : ScenarioError {
  using ScenarioError::ScenarioError;
};

struct ScenarioConfig {
  PlantParams plant;
  std::uint64_t seed = 1;
  LogMode mode = LogMode::kDrive;
  std::string log_path;     // empty: no CAN log
  std::string truth_path;   // empty: no truth CSV
  int truth_every = 1;      // truth row every N steps of 10 ms
  double step_s = 0.01;
  double initial_soc = 0.9;
  bool progress = false;    // a line on stderr per simulated hour
  std::int64_t epoch_us = 1700000000000000;  // log time of t = 0 (2023-11-14 22:13:20 UTC)
  // Optional hooks (tests/system/accuracy streams a run into the firmware with them): each CAN
  // frame as it leaves the sensors (log or not), then each recorded plant step with its
  // truth and the true remaining range (m; < 0 outside range). range calls them in its
  // second pass only.
  std::function<void(const hal::CanFrame&)> on_frame;
  std::function<void(const PlantState&, const MissionContext&, double remaining_range_m)> on_step;
};

// One day of a service run (run_service): its duty, then the depot charge (none on the last day).
struct ServiceDay {
  int day = 0;
  double key_on_s = 0, key_off_s = 0;  // plant time of the day's key-on and of the key-off at the depot
  double distance_m = 0;               // driven this day
  int laps = 0;                        // completed laps (all legs)
  double soc_at_key_on = 0, soc_at_key_off = 0;
  bool reached_reserve = false;        // last_day_to_reserve: the day ended at the reserve
  double charge_start_s = -1, charge_end_s = -1;  // the charger connected / disconnected (-1: no charge)
  double charger_kWh = 0;              // DC energy the charger delivered
  double charge_Ah = 0;                // net charge into the pack while connected (true)
  double soc_after_charge = -1;        // -1: no charge (the last day)
  std::string charge_end;              // "soc" (charge_to_soc), "bms_limit" (BMS charge limit 0),
                                       // "next_key_on" (cut short by the next day), "" (no charge)
};

struct ScenarioResult {
  std::string scenario;
  double duration_s = 0;
  double distance_m = 0;
  double initial_soc = 0;
  double final_soc = 0;
  double true_range_km = -1;   // range only
  int laps = 0;
  double min_voltage_V = 0;
  double max_current_A = 0;
  double min_current_A = 0;
  PlantEnergy_J energy;
  std::uint64_t frames = 0;
  std::uint64_t frames_dropped = 0;
  std::uint64_t truth_rows = 0;
  std::vector<ServiceDay> days;  // service only
};

// Coast-downs from these speeds (km/h) until 1100 s: the dyno day's speed trace.
DriveCycle dyno_cycle();

ScenarioResult run_dyno(const ScenarioConfig& c);
ScenarioResult run_drive(const ScenarioConfig& c, const DriveCycle& cycle, int laps, double layover_s);
// then_cycle (optional): after then_after_laps laps of `cycle` the bus changes route and
// drives laps of then_cycle (same layovers) until the reserve: a route the window has not seen.
ScenarioResult run_range(const ScenarioConfig& c, const DriveCycle& cycle, double layover_s,
                         const DriveCycle* then_cycle = nullptr, int then_after_laps = 0);
ScenarioResult run_charge(const ScenarioConfig& c, double charge_s, double charger_kW);

}  // namespace busrange::sim
