#include "sim/vbus/plant/plant_params.hpp"

#include <cmath>
#include <string_view>

namespace busrange::sim {
namespace {

bool within(double v, double lo, double hi) { return v >= lo && v <= hi; }  // false for NaN

bool curve_within(const Curve& c, double x_lo, double x_hi, double y_lo, double y_hi) {
  for (double x : c.x) {
    if (!within(x, x_lo, x_hi)) return false;
  }
  for (double y : c.y) {
    if (!within(y, y_lo, y_hi)) return false;
  }
  return true;
}

}  // namespace

// Every value finite (each comparison is false for NaN) and within what a bus can have; each
// bound says why (issue 15). Keys as in the plant file.
PlantFieldError check_plant_params(const PlantParams& p) {
  if (const InvalidField v = check_vehicle_params(p.vehicle); v.field != nullptr) {
    // Only the payload can be set here; the vehicle file was checked when it was loaded.
    if (std::string_view(v.field) == "payload_kg") return {"plant.payload_kg", v.rule};
    return {v.field, v.rule};
  }
  if (!within(p.ambient_C, -50, 60))
    return {"plant.ambient_C", "within -50..60 degC (the coldest and hottest cities buses run in)"};
  if (!(p.driver_lag_s > 0 && p.driver_lag_s <= 10))
    return {"plant.driver_lag_s", "within 0..10 s (a driver follows the speed within seconds)"};
  if (!(p.driver_max_accel_m_s2 > 0 && p.driver_max_accel_m_s2 <= 4))
    return {"plant.driver_max_accel_m_s2", "within 0..4 m/s2 (buses accelerate at 1-2; more throws standing passengers)"};
  if (!within(p.passenger_kg, 20, 200)) return {"plant.passenger_kg", "within 20..200 kg (a mean passenger with luggage)"};
  if (!within(p.mean_boarding_per_stop, 0, 250))
    return {"plant.mean_boarding_per_stop", "within 0..250 (the most a bus holds)"};
  const MotorLossParams& m = p.motor;
  if (!within(m.copper_W_per_Nm2, 0, 1) || !within(m.iron_W_per_rad_s_1_5, 0, 100) || !within(m.windage_W_per_rad2_s2, 0, 1))
    return {"plant.motor", "copper_W_per_Nm2 within 0..1, iron_W_per_rad_s_1_5 within 0..100, windage_W_per_rad2_s2 "
                           "within 0..1 (the default's are 0.0085, 0.65, 0.004)"};
  if (!within(m.standing_W, 0, 20e3)) return {"plant.motor.standing_W", "within 0..20 kW (gate drive and pumps)"};
  // The losses at rated torque and top speed below the rated power: no motor is under 50 %.
  const double w = p.vehicle.motor_max_speed_rad_s, t = p.vehicle.motor_max_torque_Nm;
  if (!(m.copper_W_per_Nm2 * t * t + m.iron_W_per_rad_s_1_5 * w * std::sqrt(w) + m.windage_W_per_rad2_s2 * w * w +
            m.standing_W <=
        p.vehicle.motor_max_power_W))
    return {"plant.motor", "the losses at the motor's rated torque and top speed exceed its rated power"};
  if (m.speed_points < 2 || m.speed_points > 1000) return {"plant.motor.speed_points", "within 2..1000 (the loss map's grid)"};
  if (m.torque_points < 2 || m.torque_points > 1000) return {"plant.motor.torque_points", "within 2..1000 (the loss map's grid)"};
  if (!(p.inverter.efficiency > 0.5 && p.inverter.efficiency <= 1))
    return {"plant.inverter.efficiency", "within 0.5..1 (traction inverters are 95-99 % efficient)"};
  const BrakeParams& b = p.brakes;
  if (!within(b.regen_max_decel_m_s2, 0, 5)) return {"plant.brakes.regen_max_decel_m_s2", "within 0..5 m/s2 (0.5 g)"};
  if (!within(b.fade_end_m_s, 0, 30)) return {"plant.brakes.fade_end_m_s", "within 0..30 m/s"};
  if (!(b.fade_start_m_s > b.fade_end_m_s && b.fade_start_m_s <= 30))
    return {"plant.brakes.fade_start_m_s", "above fade_end_m_s, at most 30 m/s (108 km/h)"};
  if (!(b.max_decel_m_s2 > 0 && b.max_decel_m_s2 <= 10))
    return {"plant.brakes.max_decel_m_s2", "within 0..10 m/s2 (1 g is what tyres can give)"};
  const PackParams& k = p.pack;
  if (!within(k.ocv_temp_coeff_V_per_K, -2e-3, 2e-3))
    return {"plant.pack.ocv_temp_coeff_V_per_K", "within -2..2 mV/K (lithium cells' entropic coefficients are +-0.5)"};
  if (!(k.polarisation_ohm > 0 && k.polarisation_ohm <= 1))
    return {"plant.pack.polarisation_ohm", "within 0..1 Ohm (milliohms, as R0)"};
  if (!(k.polarisation_tau_s > 0 && k.polarisation_tau_s <= 3600))
    return {"plant.pack.polarisation_tau_s", "within 0..3600 s (relaxation takes seconds to minutes)"};
  if (!(k.heat_capacity_J_K > 0 && k.heat_capacity_J_K <= 1e8))
    return {"plant.pack.heat_capacity_J_K", "within 0..1e8 J/K (~1 kJ/(kg K): 1e8 is 100 t of pack)"};
  if (!within(k.ua_W_K, 0, 1e4)) return {"plant.pack.ua_W_K", "within 0..10,000 W/K"};
  if (!(within(k.heater_on_C, -50, 80) && within(k.heater_off_C, -50, 80) && k.heater_off_C > k.heater_on_C))
    return {"plant.pack.heater_on_C", "within -50..80 degC, below heater_off_C"};
  if (!(within(k.chiller_on_C, -50, 80) && within(k.chiller_off_C, -50, 80) && k.chiller_on_C > k.chiller_off_C))
    return {"plant.pack.chiller_on_C", "within -50..80 degC, above chiller_off_C"};
  if (!within(k.heater_W, 0, 100e3)) return {"plant.pack.heater_W", "within 0..100 kW"};
  if (!within(k.chiller_heat_W, 0, 100e3)) return {"plant.pack.chiller_heat_W", "within 0..100 kW"};
  if (!within(k.chiller_electric_W, 0, 100e3)) return {"plant.pack.chiller_electric_W", "within 0..100 kW"};
  if (!within(k.initial_temp_C, -50, 80)) return {"plant.pack.initial_temp_C", "within -50..80 degC"};
  if (!(p.motor_thermal.heat_capacity_J_K > 0 && p.motor_thermal.heat_capacity_J_K <= 1e7))
    return {"plant.motor_thermal.heat_capacity_J_K", "within 0..1e7 J/K (a 1 t motor is 5e5)"};
  if (!within(p.motor_thermal.ua_W_K, 0, 1e4)) return {"plant.motor_thermal.ua_W_K", "within 0..10,000 W/K"};
  const AuxParams& a = p.aux;
  const std::pair<const char*, double> powers[] = {
      {"plant.aux.base_W", a.base_W},         {"plant.aux.hvac_fan_W", a.hvac_fan_W},
      {"plant.aux.hvac_max_W", a.hvac_max_W}, {"plant.aux.solar_gain_W", a.solar_gain_W},
      {"plant.aux.compressor_W", a.compressor_W}, {"plant.aux.door_W", a.door_W}};
  for (const auto& [key, value] : powers) {
    if (!within(value, 0, 100e3)) return {key, "within 0..100 kW (a bus's whole HVAC is 20-40 kW)"};
  }
  if (!within(a.cabin_setpoint_C, 5, 35)) return {"plant.aux.cabin_setpoint_C", "within 5..35 degC"};
  if (!within(a.cabin_ua_W_K, 0, 1e4)) return {"plant.aux.cabin_ua_W_K", "within 0..10,000 W/K"};
  if (!within(a.door_ua_W_K, 0, 1e4)) return {"plant.aux.door_ua_W_K", "within 0..10,000 W/K"};
  if (!(a.cooling_cop > 0 && a.cooling_cop <= 10))
    return {"plant.aux.cooling_cop", "within 0..10 (bus air conditioners are 2-3; Carnot at 10 K lift is 30)"};
  if (!(a.heating_cop > 0 && a.heating_cop <= 6))
    return {"plant.aux.heating_cop", "within 0..6 (resistive heaters 1, heat pumps 2-4)"};
  if (!within(a.layover_hvac_factor, 0, 1)) return {"plant.aux.layover_hvac_factor", "within 0..1"};
  if (!(a.air_capacity_l > 0 && a.air_capacity_l <= 5000)) return {"plant.aux.air_capacity_l", "within 0..5,000 l"};
  if (!(a.compressor_l_s > 0 && a.compressor_l_s <= 100))
    return {"plant.aux.compressor_l_s", "within 0..100 l/s (bus compressors give 5-15)"};
  if (!(a.air_leak_l_s >= 0 && a.air_leak_l_s < a.compressor_l_s))
    return {"plant.aux.air_leak_l_s", "within 0..compressor_l_s (else the reservoir never fills)"};
  if (!within(a.air_per_door_cycle_l, 0, 1000)) return {"plant.aux.air_per_door_cycle_l", "within 0..1,000 l"};
  if (!within(a.air_per_brake_kJ_l, 0, 10)) return {"plant.aux.air_per_brake_kJ_l", "within 0..10 l/kJ"};
  // Curves: currents within 0..10 kA (as the vehicle's limits), SoC within 0..1, temperatures
  // within -60..100 degC, derates 0..1, R0 factors 0..100 (cold cells ~3x), grade +-35 %.
  const BmsParams& bms = p.bms;
  if (!curve_within(bms.charge_current_vs_soc, 0, 1, 0, 10000))
    return {"plant.bms.charge_current_vs_soc", "soc within 0..1, current within 0..10,000 A"};
  if (!curve_within(bms.discharge_current_vs_soc, 0, 1, 0, 10000))
    return {"plant.bms.discharge_current_vs_soc", "soc within 0..1, current within 0..10,000 A"};
  if (!curve_within(bms.charge_derate_vs_temp, -60, 100, 0, 1))
    return {"plant.bms.charge_derate_vs_temp", "temperature within -60..100 degC, derate within 0..1"};
  if (!curve_within(bms.discharge_derate_vs_temp, -60, 100, 0, 1))
    return {"plant.bms.discharge_derate_vs_temp", "temperature within -60..100 degC, derate within 0..1"};
  if (!curve_within(k.resistance_factor_vs_temp, -60, 100, 1e-3, 100) || !(k.resistance_factor_vs_temp.y.size() >= 1))
    return {"plant.pack.resistance_factor_vs_temp", "temperature within -60..100 degC, factor within 0..100 (cold cells ~3x)"};
  if (!curve_within(p.grade_vs_distance, 0, 1e7, -0.35, 0.35))
    return {"plant.route.grade_vs_distance", "distance within 0..10,000 km, grade within -0.35..0.35 (the steepest streets)"};
  // Sensors: the units differ by channel (A, V, m/s, degC), so the bounds are loose.
  SensorParams sensors = p.sensors;
  for (const auto& [name, c] : sensors.channels()) {
    if (!within(c->offset, -100, 100) || !within(c->gain_error, -0.5, 0.5) || !within(c->noise_std, 0, 100))
      return {std::string("plant.") + std::string(name),
              "offset within +-100 and noise_std within 0..100 (A, V, m/s or K: beyond, the sensor is broken), "
              "gain_error within +-0.5"};
  }
  const DriveImpairments& d = p.sensors.drive;
  if (!within(d.jitter_std_ms, 0, 1000) || !within(d.drop_probability, 0, 1) || !within(d.gaps_per_hour, 0, 3600) ||
      !within(d.gap_min_s, 0, 3600) || !within(d.gap_max_s, d.gap_min_s, 3600) || !within(d.rate_spread, 0, 1) ||
      !within(d.max_latency_ms, 0, 10000))
    return {"plant.drive_mode", "jitter_std_ms 0..1000, drop_probability 0..1, gaps_per_hour 0..3600, "
                                "gap_min_s <= gap_max_s within 0..3600 s, rate_spread 0..1, max_latency_ms 0..10000"};
  return {};
}

}  // namespace busrange::sim
