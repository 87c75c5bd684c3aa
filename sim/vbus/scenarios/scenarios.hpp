// The virtual bus's scenarios (busrange vbus): each runs the plant, writes the CAN log
// its sensors would produce (candump -L, gzip if the name ends in .gz) and a truth CSV
// (every truth_every plant steps; columns in docs/vbus.md).
//  - dyno:   the thesis's dyno day: coast-downs from several speeds, 1100 s, empty bus;
//  - drive:  laps of a drive cycle with stops, passengers and layovers at the terminus;
//  - range:  laps until the true SoC reaches VehicleParams::reserve_soc; the truth CSV
//            carries the true remaining range at every row (a second, identical pass);
//  - charge: a depot charging session framed by key-off / key-on.
// Failures throw ScenarioError (the message names the file).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/plant/plant_params.hpp"
#include "sim/vbus/plant/virtual_bus.hpp"
#include "sim/vbus/scenarios/mission.hpp"
#include "sim/vbus/sensors/sensor_bus.hpp"

namespace busrange::sim {

struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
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
