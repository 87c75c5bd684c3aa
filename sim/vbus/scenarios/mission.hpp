// A drive mission: laps of a drive cycle through the virtual bus, with stops (doors
// open, passengers board and alight) and a layover at the terminus (doors open, HVAC
// in low mode). The driver follows the cycle with its lag (driver_model.hpp).
//
// A stop is where the cycle stands still for at least min_stop_s; the doors open for
// it, from 1 s after the bus is at rest to 1 s before the cycle moves again.
// Passengers are drawn from the mission's own PCG32: the same seed, the same mission.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/plant/driver_model.hpp"
#include "sim/vbus/plant/virtual_bus.hpp"
#include "sim/vbus/sensors/random.hpp"

namespace busrange::sim {

struct MissionOptions {
  double step_s = 0.01;
  int laps = 1;
  double layover_s = 300.0;   // at the terminus after each lap (0: none)
  double min_stop_s = 5.0;
  bool passengers = true;     // board/alight at stops; else the payload stays
  std::uint64_t seed = 1;
  int initial_passengers = -1;  // on board at the start (the bus's payload is set to them); < 0: payload_kg's
};

// Where a service run (service.hpp) is: driving, at the terminus, key-off at the depot,
// on the depot charger, or the rest of the night. Written as 0..4 in the truth CSV.
enum class ServicePhase { kDuty, kLayover, kDepotRest, kCharging, kNightRest };

// Where the mission is, for the route messages and the truth.
struct MissionContext {
  int lap = 0;                // 0-based
  int stop_index = 0;         // stops passed in this lap
  bool layover = false;
  int passengers = 0;
  double cycle_speed_m_s = 0; // the driver's target
  // Service runs (service.hpp); the other scenarios leave the defaults.
  int day = 0;                          // 0-based duty day
  ServicePhase phase = ServicePhase::kDuty;
  std::uint16_t route_id = 0;           // the route driven (the truth, announced or not); 0 at the depot
  bool ecu_powered = true;              // key on, or charging with ecu_awake_while_charging
};

struct Stop {
  double start_s, end_s;  // cycle times of standstill
};

// The stops of a cycle: standstills of at least min_stop_s.
std::vector<Stop> find_stops(const DriveCycle& cycle, double min_stop_s);

class Mission {
 public:
  Mission(const DriveCycle& cycle, VirtualBus& bus, const MissionOptions& options);

  // One step; false once all laps (and their layovers) are done.
  bool step();
  const MissionContext& context() const { return ctx_; }
  const PlantInputs& inputs() const { return in_; }
  double lap_duration_s() const { return cycle_.duration_s() + options_.layover_s; }

 private:
  void at_door_opening();

  const DriveCycle& cycle_;
  VirtualBus& bus_;
  MissionOptions options_;
  DriverModel driver_;
  std::vector<Stop> stops_;
  Pcg32 rng_;
  MissionContext ctx_;
  PlantInputs in_;
  double lap_time_s_ = 0;
  bool doors_were_open_ = false;
  std::uint64_t steps_in_lap_ = 0;
};

}  // namespace busrange::sim
