#include "sim/vbus/plant/plant_params.hpp"

namespace busrange::sim {

const char* first_invalid_plant_field(const PlantParams& p) {
  if (const char* bad = first_invalid_field(p.vehicle)) return bad;
  if (p.vehicle.payload_kg > p.vehicle.max_payload_kg) return "payload_kg";
  const MotorLossParams& m = p.motor;
  if (!(m.copper_W_per_Nm2 >= 0 && m.iron_W_per_rad_s_1_5 >= 0 && m.windage_W_per_rad2_s2 >= 0)) return "motor";
  if (!(m.standing_W >= 0)) return "standing_W";
  if (m.speed_points < 2 || m.speed_points > 1000 || m.torque_points < 2 || m.torque_points > 1000) return "speed_points";
  if (!(p.inverter.efficiency > 0 && p.inverter.efficiency <= 1)) return "inverter.efficiency";
  const BrakeParams& b = p.brakes;
  if (!(b.regen_max_decel_m_s2 >= 0)) return "regen_max_decel_m_s2";
  if (!(b.fade_end_m_s >= 0 && b.fade_start_m_s > b.fade_end_m_s)) return "fade_start_m_s";
  if (!(b.max_decel_m_s2 > 0)) return "max_decel_m_s2";
  const PackParams& k = p.pack;
  if (!(k.polarisation_ohm > 0 && k.polarisation_tau_s > 0)) return "polarisation_ohm";
  if (!(k.heat_capacity_J_K > 0 && k.ua_W_K >= 0)) return "heat_capacity_J_K";
  if (!(k.heater_off_C > k.heater_on_C && k.chiller_on_C > k.chiller_off_C)) return "heater_on_C";
  for (double f : k.resistance_factor_vs_temp.y) {
    if (!(f > 0)) return "resistance_factor_vs_temp";
  }
  if (!(p.motor_thermal.heat_capacity_J_K > 0)) return "motor_thermal.heat_capacity_J_K";
  const AuxParams& a = p.aux;
  if (!(a.base_W >= 0 && a.hvac_max_W >= 0 && a.compressor_W >= 0)) return "aux";
  if (!(a.cooling_cop > 0 && a.heating_cop > 0)) return "cooling_cop";
  if (!(a.air_capacity_l > 0 && a.compressor_l_s > a.air_leak_l_s)) return "compressor_l_s";
  if (!(p.driver_lag_s > 0 && p.driver_max_accel_m_s2 > 0)) return "driver_lag_s";
  if (!(p.passenger_kg > 0 && p.mean_boarding_per_stop >= 0)) return "passenger_kg";
  if (!(p.grade_vs_distance.x.front() >= 0)) return "grade_vs_distance";
  return nullptr;
}

}  // namespace busrange::sim
