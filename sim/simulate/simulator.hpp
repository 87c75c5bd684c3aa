// Simulator: drives the bus model over a drive cycle at fixed steps (10 ms).
//
// The 1 Hz cycle is interpolated linearly. A driver asks each step for the
// acceleration that reaches the cycle's next speed; where the bus cannot give it
// (torque/power envelope, battery limit) the model delivers less, the speed lags the
// cycle and catches up when it can. The trace miss reports how far it fell behind.
// Braking requests are capped at the service brakes' deceleration.
//
// Energies are integrated in double whatever the model's scalar; SoC uses the model's
// integer Coulomb counter.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "firmware/model/regen_block.hpp"
#include "firmware/vehicle/vehicle_params.hpp"
#include "sim/cycles/drive_cycle.hpp"

namespace busrange::sim {

struct SimulationOptions {
  double step_s = 0.01;
  double initial_soc = 0.90;
  double wind_m_s = 0.0;
  double max_brake_decel_m_s2 = 5.0;      // service brakes (~0.5 g)
  double off_cycle_tolerance_m_s = 0.894;  // 2 mph, the usual dynamometer trace tolerance
};

// One row of the trace (what --trace writes).
struct TraceRow {
  double time_s, cycle_speed_m_s, speed_m_s, accel_m_s2, wheel_force_N, motor_torque_Nm,
      motor_speed_rad_s, em_power_W, battery_current_A, battery_voltage_V, soc;
};

struct EnergyTotals_J {
  double wheel = 0;            // integral of F_w v (traction positive, braking negative)
  double wheel_radius = 0;     // eq. 5/7 radius mismatch
  double final_drive = 0;
  double machine = 0;          // Willans (incl. spinning loss) and regen efficiency
  double inverter = 0;
  double resistive = 0;        // I^2 R0
  double friction_brake = 0;
  double aux = 0;
  double chemical = 0;         // integral of V_OC I: what the cells gave
  double terminal_consumed = 0;    // integral of max(P_batt, 0)
  double terminal_regenerated = 0; // integral of max(-P_batt, 0)
  double terminal_net() const { return terminal_consumed - terminal_regenerated; }
  double losses_and_uses() const {
    return wheel + wheel_radius + final_drive + machine + inverter + resistive + friction_brake + aux;
  }
};

struct TraceMiss {
  double seconds_off_cycle = 0;    // time more than the tolerance below the cycle speed
  double max_shortfall_m_s = 0;    // largest (cycle speed - bus speed)
  double traction_asked_J = 0;     // traction energy at the wheels a perfect follower needs
  double traction_delivered_J = 0; // traction energy the bus put on the road
  double traction_missed_J() const {
    return traction_asked_J > traction_delivered_J ? traction_asked_J - traction_delivered_J : 0.0;
  }
  double cycle_distance_m = 0;
};

struct SimulationSummary {
  std::string cycle;
  std::string scalar;  // "double" or "float"
  std::string regen;   // "table" (PBM) or "network" (PIML)
  std::uint64_t steps = 0;
  double duration_s = 0;
  double distance_m = 0;
  double initial_soc = 0;
  double terminal_soc = 0;
  double min_battery_voltage_V = 0;
  double max_battery_current_A = 0;
  double min_battery_current_A = 0;
  EnergyTotals_J energy;
  TraceMiss miss;
  std::uint16_t flags_seen = 0;  // OR of model::ModelFlag over the run
  std::uint32_t regen_envelope_clamps = 0;  // network outputs held to [T omega, 0]
  std::uint32_t regen_non_finite = 0;       // network outputs NaN or inf (the table used)
};

using TraceSink = std::function<void(const TraceRow&)>;

// Runs the cycle. T is double or float (the model's scalar). sink may be empty. The
// regen block is the vehicle's table (PBM) unless `regen` gives one (a network: PIML).
template <typename T>
SimulationSummary simulate(const DriveCycle& cycle, const VehicleParams& vehicle,
                           const SimulationOptions& options, const TraceSink& sink = {},
                           const model::RegenBlock<T>* regen = nullptr);

extern template SimulationSummary simulate<double>(const DriveCycle&, const VehicleParams&,
                                                   const SimulationOptions&, const TraceSink&,
                                                   const model::RegenBlock<double>*);
extern template SimulationSummary simulate<float>(const DriveCycle&, const VehicleParams&,
                                                  const SimulationOptions&, const TraceSink&,
                                                  const model::RegenBlock<float>*);

}  // namespace busrange::sim
