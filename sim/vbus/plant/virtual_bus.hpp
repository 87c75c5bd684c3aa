// VirtualBus: the higher-fidelity forward plant the firmware is judged against.
//
// Forward-facing: the driver's acceleration request in, the bus's achieved motion,
// currents, voltages and temperatures out. It differs from the firmware's model
// (firmware/model) exactly where a real bus does:
//  - a PM machine loss map over speed and torque instead of a Willans line;
//  - regen limited by the BMS charge current, which falls with SoC and temperature;
//  - regen fading out at low speed and blended with friction above a deceleration;
//  - a time-varying aux load (HVAC with ambient, compressor duty, doors, heater);
//  - passenger mass that changes at stops and road grade along the route;
//  - R0 and OCV that depend on the pack temperature, an RC polarisation branch and a
//    lumped thermal state of the pack and the motor;
//  - a depot charger and key-off.
// SoC is counted with the firmware's integer Coulomb counter, so it is exact to 1 uAs.
// The step uses only + - * / and sqrt: the same results with any libm.
#pragma once

#include <cstdint>

#include "firmware/model/driveline.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "sim/vbus/plant/motor_map.hpp"
#include "sim/vbus/plant/plant_params.hpp"

namespace busrange::sim {

struct PlantInputs {
  double accel_request_m_s2 = 0.0;  // from the driver (driver_model.hpp)
  bool key_on = true;               // off: contactors open, no current, only thermal
  bool doors_open = false;
  bool layover = false;             // at the terminus: HVAC in low mode
  double charger_power_W = 0.0;     // DC power a depot charger offers (>= 0)
  bool charger_connected = false;   // plugged in (the BMS is awake), also before any power flows
};

// Energy integrals over the run, J. The balance (test_energy_balance):
//   cells + charger = road + friction + tyre + final_drive + machine + inverter
//                     + resistive + polarisation + aux
// and road = kinetic + aero + rolling + grade (up to the integration error).
struct PlantEnergy_J {
  double cells = 0;          // integral of V_OC I (what the cells gave)
  double charger = 0;        // DC energy from the depot charger
  double road = 0;           // (F_motor + F_friction) v: the net force on the road
  double kinetic = 0, aero = 0, rolling = 0, grade = 0;
  double friction = 0;       // friction brakes (>= 0)
  double tyre = 0;           // the firmware's eq. 5/7 radius mismatch, kept alike
  double final_drive = 0, machine = 0, inverter = 0;
  double resistive = 0;      // I^2 R0
  double polarisation = 0;   // V_RC I
  double aux = 0;
  double terminal_consumed = 0;    // integral of max(P_terminal, 0)
  double terminal_regenerated = 0; // integral of max(-P_terminal, 0) while driving
  double regen_at_motor = 0;       // electric energy the machine generated
  double uses() const {
    return road + friction + tyre + final_drive + machine + inverter + resistive + polarisation + aux;
  }
};

// The truth after a step.
struct PlantState {
  double time_s = 0;
  double speed_m_s = 0;
  double accel_m_s2 = 0;
  double distance_m = 0;
  double grade = 0;
  double payload_kg = 0;
  double motor_torque_Nm = 0;
  double motor_speed_rad_s = 0;
  double friction_force_N = 0;     // <= 0
  double battery_current_A = 0;    // > 0 discharge (at the pack terminals)
  double motor_current_A = 0;      // DC side of the motor inverter
  double aux_current_A = 0;        // DC side of the aux inverter / DC-DC
  double charger_current_A = 0;    // into the pack from the charger (>= 0)
  double battery_voltage_V = 0;
  double ocv_V = 0;
  double polarisation_V = 0;
  double soc = 0;
  double pack_temp_C = 25;
  double motor_temp_C = 25;
  double ambient_C = 25;
  double cabin_C = 21;
  double aux_power_W = 0;
  double hvac_power_W = 0;
  double compressor_power_W = 0;
  double heater_power_W = 0;       // battery heater or chiller
  double dcdc_voltage_V = 0;       // HV DC link at the DC-DC (0 with the contactors open)
  double air_l = 0;                // reservoir fill above cut-in
  double max_charge_current_A = 0; // BMS limits now
  double max_discharge_current_A = 0;
  bool key_on = true;
  bool charger_connected = false;  // a depot charger plugged in (PlantInputs)
  bool doors_open = false;
  bool compressor_on = false;
  bool regen_charge_limited = false;  // this step's regen was cut by the BMS
  bool regen_faded = false;            // ... by the low-speed fade
  bool friction_blended = false;       // ... by the brake blending decel
};

class VirtualBus {
 public:
  VirtualBus(const PlantParams& p, double initial_soc);

  // Advances by dt seconds. Returns the state after the step.
  const PlantState& step(const PlantInputs& in, double dt);

  const PlantState& state() const { return s_; }
  const PlantEnergy_J& energy() const { return e_; }
  const PlantParams& params() const { return p_; }
  const MotorMap& motor() const { return motor_; }
  double soc() const { return charge_.soc(); }

  // Scenario controls (between steps).
  void set_payload_kg(double kg);
  void set_ambient_C(double c) { s_.ambient_C = c; }
  void set_pack_temp_C(double c) { s_.pack_temp_C = c; }
  void use_air_l(double litres);  // e.g. a door cycle

  // BMS current limits at this SoC and pack temperature (>= 0).
  double charge_limit_A(double soc, double temp_C) const;
  double discharge_limit_A(double soc, double temp_C) const;
  // Pack open-circuit voltage and R0 (discharge) at a SoC and temperature.
  double pack_ocv_V(double soc, double temp_C) const;
  double r0_ohm(double temp_C, bool charging) const;

 private:
  struct Drive;  // one step's motion and machine operating point
  double aux_power(const PlantInputs& in, double dt);
  Drive solve_drive(const PlantInputs& in, double p_aux, double v_oc_eff, double r0, double i_chg_max,
                    double i_dis_max, double dt) const;

  PlantParams p_;
  MotorMap motor_;
  model::Driveline<double> driveline_;
  numerics::CoulombCounter<double> charge_;
  double aero_coeff_;
  PlantState s_;
  PlantEnergy_J e_;
  bool heater_on_ = false;
  bool chiller_on_ = false;
};

}  // namespace busrange::sim
