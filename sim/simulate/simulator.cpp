#include "sim/simulate/simulator.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/model/bus_model.hpp"
#include "firmware/numerics/coulomb_counter.hpp"

namespace busrange::sim {

template <typename T>
SimulationSummary simulate(const DriveCycle& cycle, const VehicleParams& vehicle,
                           const SimulationOptions& options, const TraceSink& sink,
                           const model::RegenBlock<T>* regen) {
  const model::BusModel<T> bus(vehicle, regen != nullptr ? *regen : model::RegenBlock<T>(vehicle));
  const model::RoadLoad<double> road(vehicle);  // for the trace miss: the cycle's own demand
  numerics::CoulombCounter<T> charge(vehicle.capacity_As(), options.initial_soc);

  SimulationSummary s;
  s.cycle = cycle.name();
  s.scalar = sizeof(T) == sizeof(double) ? "double" : "float";
  s.regen = bus.regen().mode() == model::RegenMode::kNetwork ? "network" : "table";
  s.initial_soc = static_cast<double>(charge.soc());
  s.min_battery_voltage_V = 1e9;
  s.miss.cycle_distance_m = cycle.distance_m();

  const double dt = options.step_s;
  const T dt_t = static_cast<T>(dt);
  const auto steps = static_cast<std::uint64_t>(std::llround(cycle.duration_s() / dt));
  const double t0 = cycle.start_time_s();
  double v = cycle.speed_at(t0);
  double cycle_v = v;
  EnergyTotals_J& e = s.energy;

  for (std::uint64_t k = 0; k < steps; ++k) {
    const double t = t0 + static_cast<double>(k) * dt;
    const CycleSample here = cycle.at(t);
    cycle_v = here.speed_m_s;
    const double cycle_next = cycle.speed_at(t + dt);
    const double accel_req = std::max((cycle_next - v) / dt, -options.max_brake_decel_m_s2);

    const T soc = charge.soc();
    model::ModelInputs<T> in;
    in.speed_m_s = static_cast<T>(v);
    in.accel_m_s2 = static_cast<T>(accel_req);
    in.grade = static_cast<T>(here.grade);
    in.wind_m_s = static_cast<T>(options.wind_m_s);
    in.aux_power_W = static_cast<T>(vehicle.aux_power_W);
    const model::ModelOutputs<T> o = bus.step(in, soc);
    if (charge.add(o.battery_current_A, dt_t)) {
      s.flags_seen |= o.battery_current_A > T(0) ? model::kSocClampedLow : model::kSocClampedHigh;
    }
    s.flags_seen |= o.flags;

    const auto d = [](T x) { return static_cast<double>(x); };
    const double p_batt = d(o.battery_power_W);
    e.wheel += d(o.wheel_force_N) * v * dt;
    e.wheel_radius += d(o.loss_wheel_radius_W) * dt;
    e.final_drive += d(o.loss_final_drive_W) * dt;
    e.machine += d(o.loss_machine_W) * dt;
    e.inverter += d(o.loss_inverter_W) * dt;
    e.resistive += d(o.loss_resistive_W) * dt;
    e.friction_brake += d(o.loss_friction_brake_W) * dt;
    e.aux += d(o.aux_power_W) * dt;
    e.chemical += d(o.ocv_V) * d(o.battery_current_A) * dt;
    (p_batt >= 0 ? e.terminal_consumed : e.terminal_regenerated) += std::abs(p_batt) * dt;

    // Trace miss: against the cycle's own speed and acceleration.
    const double cycle_accel = (cycle_next - cycle_v) / dt;
    const double asked = road.forces(cycle_v, cycle_accel, here.grade, options.wind_m_s).total() * cycle_v;
    if (cycle_v > 0 && asked > 0) s.miss.traction_asked_J += asked * dt;
    const double delivered = d(o.wheel_force_N) * v;
    if (delivered > 0) s.miss.traction_delivered_J += delivered * dt;
    const double shortfall = cycle_v - v;
    if (shortfall > options.off_cycle_tolerance_m_s) s.miss.seconds_off_cycle += dt;
    s.miss.max_shortfall_m_s = std::max(s.miss.max_shortfall_m_s, shortfall);

    s.min_battery_voltage_V = std::min(s.min_battery_voltage_V, d(o.battery_voltage_V));
    s.max_battery_current_A = std::max(s.max_battery_current_A, d(o.battery_current_A));
    s.min_battery_current_A = std::min(s.min_battery_current_A, d(o.battery_current_A));

    if (sink) {
      sink(TraceRow{t, cycle_v, v, d(o.accel_m_s2), d(o.wheel_force_N), d(o.motor_torque_Nm),
                    d(o.motor_speed_rad_s), d(o.em_power_W), d(o.battery_current_A),
                    d(o.battery_voltage_V), d(charge.soc())});
    }
    const double v_next = std::max(0.0, v + d(o.accel_m_s2) * dt);
    s.distance_m += 0.5 * (v + v_next) * dt;
    v = v_next;
  }
  s.steps = steps;
  s.duration_s = static_cast<double>(steps) * dt;
  s.terminal_soc = static_cast<double>(charge.soc());
  s.regen_envelope_clamps = bus.regen().counters().envelope_clamps;
  s.regen_non_finite = bus.regen().counters().non_finite;
  if (steps == 0) s.min_battery_voltage_V = 0;
  return s;
}

template SimulationSummary simulate<double>(const DriveCycle&, const VehicleParams&,
                                            const SimulationOptions&, const TraceSink&,
                                            const model::RegenBlock<double>*);
template SimulationSummary simulate<float>(const DriveCycle&, const VehicleParams&,
                                           const SimulationOptions&, const TraceSink&,
                                           const model::RegenBlock<float>*);

}  // namespace busrange::sim
