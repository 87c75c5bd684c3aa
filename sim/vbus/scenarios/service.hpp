// Service days on the virtual bus (busrange vbus service, issue 11): duty days of one or
// more routes with layovers, key-off at the depot, a depot charge, and the rest of the night
// until the next day's key-on. Streamed in process like the other scenarios (scenarios.hpp):
// every CAN frame to ScenarioConfig::on_frame, every plant step to on_step (remaining range
// always -1: the harness computes the range truth afterwards), and optionally the CAN log
// (c.log_path) and the truth CSV (c.truth_path, every c.truth_every steps, with the columns
// day and phase after the usual ones).
//
// A day d (0-based): key-on at d x day_length_s (day 0 at t = 0, SoC c.initial_soc); the day's
// legs (laps of each cycle, each lap followed by its layover at the terminus; passengers as in
// Mission); key-off at the depot; depot_rest_before_charge_s with the key off; the charger
// (connected charger_handshake_s before any current, then charger_kW offered, held to the BMS charge limit and the max pack voltage) until the true SoC
// reaches charge_to_soc, the BMS charge limit is 0 or the next key-on comes; the key-off rest
// until the next key-on. The last day ends after its duty (no key-off, no charge), or at the
// reserve SoC with last_day_to_reserve.
//
// While the contactors are open and nothing charges (depot rest, night) the plant steps by
// rest_step_s (1 s; the key-off plant is only thermal and the RC branch's relaxation), and
// on_step comes once per such step; the sensors still see the state at every c.step_s, so
// every frame (Body_Status at 100 ms) keeps its cycle time. The charge is stepped at c.step_s.
//
// CAN: Body_Status.KeyState is 2 Run with the key on, 4 Charging while the charger is connected
// (ecu_awake_while_charging; else 0 Off), 0 Off otherwise. Route_Command (key on only) carries
// the leg's RouteId (announce_route_changes, and not unannounced_day; else the day's first
// leg's all day), the distance to go of the day's planned legs (to the end of the block) (laps x cycle distance, never below 0) and TripReset in the
// first second after each key-on.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/scenarios/mission.hpp"
#include "sim/vbus/scenarios/scenarios.hpp"

namespace busrange::sim {

struct RouteLeg {
  const DriveCycle* cycle;  // not owned; must outlive run_service
  int laps;                 // >= 1
  std::uint16_t route_id;   // Route_Command.RouteId of the leg (0 = no route)
};

struct ServiceOptions {
  int days = 3;
  std::vector<std::vector<RouteLeg>> day_legs;   // the legs of each duty day; a day index past the end reuses the last
  double layover_s = 300;                         // at the terminus after each lap
  bool announce_route_changes = true;             // false: Route_Command keeps the first leg's RouteId all day
  int unannounced_day = -1;                       // this day (0-based) only, as announce_route_changes = false
  bool last_day_to_reserve = false;               // the last day drives laps of its last leg until the true SoC reaches VehicleParams::reserve_soc (then ends)
  int reserve_day = -1;                           // this day (0-based) drives laps of its last leg until the reserve, then the depot and the night follow as on any day
  double depot_rest_before_charge_s = 1800;       // key-off at the depot before the charger connects
  double charger_kW = 150;                        // DC power offered; the BMS charge limit tapers it
  double charger_handshake_s = 30;                // connected before any current flows (CCS cable check, isolation test, pre-charge)
  double charge_to_soc = 0.95;                    // the charger stops when the true SoC reaches this
  double day_length_s = 86400;                    // key-on of day d+1 is at d+1 * day_length_s (the rest after charging fills the night)
  bool ecu_awake_while_charging = true;           // true: Body_Status.KeyState = 4 "Charging" while the charger is connected (the BMS, pack meter and charger frames are on the bus); false: KeyState Off during the charge
  double rest_step_s = 1.0;                       // plant step with the contactors open and no charger (a whole multiple of ScenarioConfig::step_s; = step_s: no coarse steps)
};

// ServicePhase and MissionContext's day / phase / route_id / ecu_powered: mission.hpp.

// Throws ScenarioUsageError for options it cannot run (an empty day, a duty and depot rest
// longer than day_length_s, ...) and ScenarioError for files it cannot write.
ScenarioResult run_service(const ScenarioConfig& c, const ServiceOptions& o);

// The truth CSV's phase column: 0 duty, 1 layover, 2 depot_rest, 3 charging, 4 night_rest.
const char* to_string(ServicePhase p);

}  // namespace busrange::sim
