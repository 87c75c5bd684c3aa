#include "sim/vbus/plant/virtual_bus.hpp"

#include <algorithm>
#include <cmath>

namespace busrange::sim {
namespace {

double clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }

// Eq. 14 in its stable form for terminal power p with source voltage e and resistance r.
double current_for_power(double p, double e, double r) {
  const double disc = std::max(0.0, e * e - 4.0 * p * r);
  const double denom = e + std::sqrt(disc);
  return denom > 0 ? 2.0 * p / denom : 0.0;
}

}  // namespace

struct VirtualBus::Drive {
  double accel = 0, motor_torque = 0, motor_speed = 0, wheel_speed = 0;
  double motor_force = 0, friction_force = 0;  // at the wheel, N
  double aero = 0, rolling = 0, grade = 0;     // resistances, N
  double electric = 0, inverter_dc = 0;        // P_EM and the inverter's DC side, W
  double mass = 0;                             // effective
  bool charge_limited = false, faded = false, blended = false;
};

VirtualBus::VirtualBus(const PlantParams& p, double initial_soc)
    : p_(p),
      motor_(p.vehicle, p.motor),
      driveline_(p.vehicle),
      charge_(p.vehicle.capacity_As(), initial_soc),
      aero_coeff_(0.5 * p.vehicle.air_density_kg_m3 * p.vehicle.drag_coefficient * p.vehicle.frontal_area_m2) {
  s_.payload_kg = p.vehicle.payload_kg;
  s_.ambient_C = p.ambient_C;
  s_.pack_temp_C = p.pack.initial_temp_C;
  s_.motor_temp_C = p.ambient_C;
  s_.cabin_C = p.aux.cabin_setpoint_C;
  s_.air_l = p.aux.air_capacity_l;
  s_.soc = charge_.soc();
  s_.ocv_V = pack_ocv_V(s_.soc, s_.pack_temp_C);
  s_.battery_voltage_V = s_.ocv_V;
}

void VirtualBus::set_payload_kg(double kg) {
  s_.payload_kg = std::min(std::max(kg, 0.0), p_.vehicle.max_payload_kg);
}

void VirtualBus::use_air_l(double litres) { s_.air_l = std::max(0.0, s_.air_l - litres); }

double VirtualBus::charge_limit_A(double soc, double temp_C) const {
  return std::max(0.0, p_.bms.charge_current_vs_soc(soc) * p_.bms.charge_derate_vs_temp(temp_C));
}

double VirtualBus::discharge_limit_A(double soc, double temp_C) const {
  return std::max(0.0, p_.bms.discharge_current_vs_soc(soc) * p_.bms.discharge_derate_vs_temp(temp_C));
}

double VirtualBus::pack_ocv_V(double soc, double temp_C) const {
  const double cell = p_.vehicle.cell_ocv_vs_soc(soc) + p_.pack.ocv_temp_coeff_V_per_K * (temp_C - 25.0);
  return cell * p_.vehicle.cells_series;
}

double VirtualBus::r0_ohm(double temp_C, bool charging) const {
  const double r25 = charging ? p_.vehicle.r_charge_ohm : p_.vehicle.r_discharge_ohm;
  return r25 * p_.pack.resistance_factor_vs_temp(temp_C);
}

double VirtualBus::aux_power(const PlantInputs& in, double dt) {
  const AuxParams& a = p_.aux;
  // Battery heater / chiller (hysteresis), also with the key off: the BMS keeps the pack
  // in its window on the depot charger.
  if (s_.pack_temp_C < p_.pack.heater_on_C) heater_on_ = true;
  if (s_.pack_temp_C > p_.pack.heater_off_C) heater_on_ = false;
  if (s_.pack_temp_C > p_.pack.chiller_on_C) chiller_on_ = true;
  if (s_.pack_temp_C < p_.pack.chiller_off_C) chiller_on_ = false;
  const bool thermal_allowed = in.key_on || in.charger_power_W > 0;
  s_.heater_power_W = !thermal_allowed ? 0.0
                      : heater_on_     ? p_.pack.heater_W
                      : chiller_on_    ? p_.pack.chiller_electric_W
                                       : 0.0;
  if (!in.key_on) {
    s_.hvac_power_W = 0;
    s_.compressor_power_W = 0;
    s_.compressor_on = false;
    return s_.heater_power_W;
  }
  // HVAC holds the cabin at the setpoint: heat flow through the body (more with the
  // doors open) plus the sun in summer, over the COP of heating or cooling.
  const double ua = a.cabin_ua_W_K + (in.doors_open ? a.door_ua_W_K : 0.0);
  const double heat_in = ua * (s_.ambient_C - a.cabin_setpoint_C) + (s_.ambient_C > a.cabin_setpoint_C ? a.solar_gain_W : 0.0);
  const double thermal = heat_in > 0 ? heat_in / a.cooling_cop : -heat_in / a.heating_cop;
  double hvac = std::min(a.hvac_max_W, a.hvac_fan_W + thermal);
  if (in.layover) hvac *= a.layover_hvac_factor;
  s_.hvac_power_W = hvac;
  // Air compressor: on below an empty reservoir, off when full.
  s_.compressor_power_W = s_.compressor_on ? a.compressor_W : 0.0;
  if (s_.compressor_on) s_.air_l = std::min(a.air_capacity_l, s_.air_l + a.compressor_l_s * dt);
  s_.air_l = std::max(0.0, s_.air_l - a.air_leak_l_s * dt);
  if (s_.air_l <= 0.0) s_.compressor_on = true;
  if (s_.air_l >= a.air_capacity_l - a.air_leak_l_s * dt) s_.compressor_on = false;
  return a.base_W + hvac + s_.compressor_power_W + (in.doors_open ? a.door_W : 0.0) + s_.heater_power_W;
}

VirtualBus::Drive VirtualBus::solve_drive(const PlantInputs& in, double p_aux, double e, double r0,
                                          double i_chg_max, double i_dis_max, double dt) const {
  const VehicleParams& vp = p_.vehicle;
  Drive d;
  const double v = s_.speed_m_s;
  const double g = s_.grade;
  d.mass = (vp.curb_mass_kg + s_.payload_kg) + vp.equivalent_rotating_mass_kg();
  const double weight = (vp.curb_mass_kg + s_.payload_kg) * vp.gravity_m_s2;
  const double inv_hyp = 1.0 / std::sqrt(1.0 + g * g);  // cos(atan g)
  d.aero = aero_coeff_ * v * v;
  d.rolling = v > 0 ? vp.rolling_resistance * weight * inv_hyp : 0.0;
  d.grade = weight * g * inv_hyp;
  const double resist = d.aero + d.rolling + d.grade;
  double a_req = std::max(in.accel_request_m_s2, -p_.brakes.max_decel_m_s2);
  if (!in.key_on) a_req = std::min(a_req, 0.0);
  d.wheel_speed = driveline_.wheel_speed_rad_s(v);
  d.motor_speed = driveline_.motor_speed_rad_s(d.wheel_speed);
  if (!(v > 0) && !(a_req > 0)) {  // at rest and not pulling away: held by the brakes
    d.aero = d.rolling = d.grade = 0;
    d.electric = in.key_on ? motor_.electric_power_W(0.0, 0.0) : 0.0;
    d.inverter_dc = d.electric / p_.inverter.efficiency;
    return d;
  }
  const double f_req = d.mass * a_req + resist;
  const double t_max = in.key_on ? motor_.max_torque_Nm(d.motor_speed) : 0.0;
  const double eta = p_.inverter.efficiency;
  const auto dc_of = [&](double torque) {
    const double el = motor_.electric_power_W(torque, d.motor_speed);
    return el >= 0 ? el / eta : el * eta;
  };
  double torque = 0;
  if (f_req >= 0) {
    torque = std::min(driveline_.motor_torque_Nm(driveline_.wheel_torque_Nm(f_req)), t_max);
    // Discharge limit (BMS current, min pack voltage): cut traction torque to fit.
    const double i_volt = r0 > 0 ? (e - vp.pack_min_voltage_V()) / r0 : i_dis_max;
    const double i_max = std::max(0.0, std::min({i_dis_max, i_volt, r0 > 0 ? e / (2 * r0) : i_dis_max}));
    const double p_max = i_max * (e - r0 * i_max);
    if (in.key_on && dc_of(torque) + p_aux > p_max) {
      double lo = 0, hi = torque;
      for (int k = 0; k < 30; ++k) {
        const double mid = 0.5 * (lo + hi);
        (dc_of(mid) + p_aux > p_max ? hi : lo) = mid;
      }
      torque = lo;
    }
  } else {
    // Regen takes braking up to the blending decel, fading out at low speed; friction
    // takes the rest.
    const double braking = -f_req;
    const double cap = d.mass * p_.brakes.regen_max_decel_m_s2;
    const BrakeParams& b = p_.brakes;
    const double fade = clamp01((v - b.fade_end_m_s) / (b.fade_start_m_s - b.fade_end_m_s));
    d.blended = braking > cap;
    d.faded = fade < 1.0;
    const double regen_force = std::min(braking, cap) * fade;
    torque = std::max(driveline_.motor_torque_Nm(driveline_.wheel_torque_Nm(-regen_force)), -t_max);
    // BMS charge limit (current, max pack voltage): scale the regen torque back.
    const double rc = r0_ohm(s_.pack_temp_C, true);
    const double i_volt = rc > 0 ? (vp.pack_max_voltage_V() - e) / rc : i_chg_max;
    const double i_chg = std::max(0.0, std::min(i_chg_max, i_volt));
    const double p_min = -i_chg * (e + rc * i_chg);
    if (in.key_on && dc_of(torque) + p_aux < p_min) {
      double lo = torque, hi = 0;  // lo breaks the limit, hi keeps it
      for (int k = 0; k < 30; ++k) {
        const double mid = 0.5 * (lo + hi);
        (dc_of(mid) + p_aux < p_min ? lo : hi) = mid;
      }
      torque = hi;
      d.charge_limited = true;
    }
  }
  d.motor_torque = torque;
  d.motor_force = driveline_.wheel_force_N(driveline_.wheel_torque_from_motor_Nm(torque));
  d.friction_force = f_req < 0 ? std::min(0.0, f_req - d.motor_force) : 0.0;
  d.accel = (d.motor_force + d.friction_force - resist) / d.mass;
  if (v + d.accel * dt < 0) {  // the brakes stop the bus within this step
    d.accel = -v / dt;
    d.friction_force = std::min(0.0, d.mass * d.accel + resist - d.motor_force);
    d.accel = (d.motor_force + d.friction_force - resist) / d.mass;
  }
  d.electric = in.key_on ? motor_.electric_power_W(torque, d.motor_speed) : 0.0;
  d.inverter_dc = d.electric >= 0 ? d.electric / eta : d.electric * eta;
  return d;
}

const PlantState& VirtualBus::step(const PlantInputs& in, double dt) {
  const VehicleParams& vp = p_.vehicle;
  const PackParams& pk = p_.pack;
  const double soc = charge_.soc();
  const double temp = s_.pack_temp_C;
  const double route_length = p_.grade_vs_distance.x.back();
  s_.grade = p_.grade_vs_distance(route_length > 0 ? std::fmod(s_.distance_m, route_length) : 0.0);

  const double p_aux = aux_power(in, dt);
  const double ocv = pack_ocv_V(soc, temp);
  const double e = ocv - s_.polarisation_V;
  const double i_chg_max = charge_limit_A(soc, temp);
  const double i_dis_max = discharge_limit_A(soc, temp);
  const Drive d = solve_drive(in, p_aux, e, r0_ohm(temp, false), i_chg_max, i_dis_max, dt);

  // Terminal power; a depot charger is held to the BMS charge limit (CC phase) and the
  // max pack voltage (CV phase).
  double p_charger = std::max(0.0, in.charger_power_W);
  const double p_load = d.inverter_dc + p_aux;
  if (p_charger > 0) {
    const double rc = r0_ohm(temp, true);
    const double i_volt = rc > 0 ? (vp.pack_max_voltage_V() - e) / rc : i_chg_max;
    const double i_chg = std::max(0.0, std::min(i_chg_max, i_volt));
    const double p_min = -i_chg * (e + rc * i_chg);
    p_charger = std::max(0.0, std::min(p_charger, p_load - p_min));
  }
  const bool contactors = in.key_on || p_charger > 0;
  const double p_term = contactors ? p_load - p_charger : 0.0;
  const double r0 = r0_ohm(temp, p_term < 0);
  const double current = current_for_power(p_term, e, r0);
  const double v_term = e - r0 * current;
  charge_.add(current, dt);

  // Energy, with this step's powers over dt.
  const double v = s_.speed_m_s;
  const double v_next = std::max(0.0, v + d.accel * dt);
  const double axle = driveline_.wheel_torque_from_motor_Nm(d.motor_torque) * d.wheel_speed;
  const double mech = d.motor_torque * d.motor_speed;
  e_.cells += ocv * current * dt;
  e_.charger += p_charger * dt;
  e_.road += (d.motor_force + d.friction_force) * v * dt;
  e_.kinetic += 0.5 * d.mass * (v_next * v_next - v * v);
  e_.aero += d.aero * v * dt;
  e_.rolling += d.rolling * v * dt;
  e_.grade += d.grade * v * dt;
  e_.friction += -d.friction_force * v * dt;
  e_.tyre += (axle - d.motor_force * v) * dt;
  e_.final_drive += (mech - axle) * dt;
  e_.machine += (d.electric - mech) * dt;
  e_.inverter += (d.inverter_dc - d.electric) * dt;
  e_.resistive += current * current * r0 * dt;
  e_.polarisation += s_.polarisation_V * current * dt;
  e_.aux += (contactors ? p_aux : 0.0) * dt;
  if (p_charger <= 0) (p_term >= 0 ? e_.terminal_consumed : e_.terminal_regenerated) += std::abs(p_term) * dt;
  if (d.electric < 0) e_.regen_at_motor += -d.electric * dt;

  // RC branch (implicit Euler: stable for any dt, no exp) and thermal states.
  const double r_factor = pk.resistance_factor_vs_temp(temp);
  const double r1 = pk.polarisation_ohm * r_factor;
  const double c1 = pk.polarisation_tau_s / pk.polarisation_ohm;
  const double heat = current * current * r0 + s_.polarisation_V * current;
  s_.polarisation_V = (s_.polarisation_V + dt / c1 * current) / (1.0 + dt / (r1 * c1));
  const double thermal_W = heater_on_ && s_.heater_power_W > 0   ? pk.heater_W
                           : chiller_on_ && s_.heater_power_W > 0 ? -pk.chiller_heat_W
                                                                  : 0.0;
  s_.pack_temp_C += dt * (heat + thermal_W - pk.ua_W_K * (temp - s_.ambient_C)) / pk.heat_capacity_J_K;
  const MotorThermalParams& mt = p_.motor_thermal;
  s_.motor_temp_C += dt * ((d.electric - mech) - mt.ua_W_K * (s_.motor_temp_C - s_.ambient_C)) / mt.heat_capacity_J_K;
  if (d.friction_force < 0) use_air_l(p_.aux.air_per_brake_kJ_l * (-d.friction_force * v * dt) / 1000.0);

  s_.time_s += dt;
  s_.distance_m += 0.5 * (v + v_next) * dt;
  s_.speed_m_s = v_next;
  s_.accel_m_s2 = d.accel;
  s_.motor_torque_Nm = d.motor_torque;
  s_.motor_speed_rad_s = d.motor_speed;
  s_.friction_force_N = d.friction_force;
  s_.battery_current_A = current;
  s_.battery_voltage_V = contactors ? v_term : ocv;
  s_.ocv_V = ocv;
  const double inv_v = v_term > 0 ? 1.0 / v_term : 0.0;
  s_.motor_current_A = contactors ? d.inverter_dc * inv_v : 0.0;
  s_.aux_current_A = contactors ? p_aux * inv_v : 0.0;
  s_.charger_current_A = p_charger * inv_v;
  s_.soc = charge_.soc();
  s_.aux_power_W = contactors ? p_aux : 0.0;
  s_.dcdc_voltage_V = contactors ? v_term : 0.0;  // the HV link at the DC-DC
  s_.max_charge_current_A = i_chg_max;
  s_.max_discharge_current_A = i_dis_max;
  s_.key_on = in.key_on;
  s_.charger_connected = in.charger_connected || in.charger_power_W > 0;
  s_.doors_open = in.doors_open;
  s_.regen_charge_limited = d.charge_limited;
  s_.regen_faded = d.faded && d.motor_torque < 0;
  s_.friction_blended = d.blended;
  return s_;
}

}  // namespace busrange::sim
