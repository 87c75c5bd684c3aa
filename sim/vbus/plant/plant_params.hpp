// The virtual bus's truth parameters: everything the plant knows that the firmware's
// model does not (see docs/vbus.md). The VehicleParams part is shared with the
// firmware (body, driveline, motor envelope, pack size, OCV at 25 degC, reserve SoC);
// the rest is the plant's own. Defaults are the mild (25 degC) calibrated bus; a plant
// file ([plant] schema, plant_toml.hpp) overrides any of them.
#pragma once

#include <string>

#include "firmware/vehicle/vehicle_params.hpp"
#include "sim/vbus/plant/curve.hpp"
#include "sim/vbus/sensors/sensor_params.hpp"

namespace busrange::sim {

// PM traction machine losses, tabulated into a speed x torque map at start-up:
//   P_loss = k_cu T^2 + k_fe omega^1.5 + k_fw omega^2 + P_0 (while turning)
// Copper loss grows with torque (current), iron loss with speed (eddy + hysteresis),
// friction/windage with speed squared. Defaults give 95.7 % at the best point, about
// 88 % at rated torque and base speed, and poor efficiency at low speed and high
// torque, where a bus brakes hardest.
struct MotorLossParams {
  double copper_W_per_Nm2 = 0.0085;
  double iron_W_per_rad_s_1_5 = 0.65;
  double windage_W_per_rad2_s2 = 0.004;
  double standing_W = 300.0;    // inverter gate drive, cooling pump share while turning
  int speed_points = 24;        // map grid, 0..max speed
  int torque_points = 29;       // 0..max torque
};

struct InverterParams {
  double efficiency = 0.975;    // SiC/IGBT traction inverter at useful load
};

// Braking controller: regen first, friction for what regen cannot or must not take.
struct BrakeParams {
  double regen_max_decel_m_s2 = 0.6;  // regen covers braking up to this decel, friction above
  double fade_start_m_s = 4.0;        // regen torque starts to fade below this speed
  double fade_end_m_s = 1.5;          // and is zero below this one (friction only)
  double max_decel_m_s2 = 5.0;        // service brakes (~0.5 g)
};

// The BMS: current limits depend on SoC and pack temperature; the products
// current_vs_soc(soc) x derate_vs_temp(T) are sent on the bus (BMS limits message).
struct BmsParams {
  Curve charge_current_vs_soc{{0.0, 0.60, 0.75, 0.85, 0.95, 1.0}, {420.0, 420.0, 260.0, 140.0, 40.0, 0.0}};
  Curve charge_derate_vs_temp{{-20.0, -10.0, 0.0, 10.0, 25.0, 45.0, 55.0}, {0.0, 0.10, 0.30, 0.70, 1.0, 1.0, 0.3}};
  Curve discharge_current_vs_soc{{0.0, 0.05, 0.15, 1.0}, {100.0, 300.0, 700.0, 700.0}};
  Curve discharge_derate_vs_temp{{-30.0, -10.0, 0.0, 20.0, 45.0, 60.0}, {0.3, 0.6, 0.9, 1.0, 1.0, 0.4}};
};

// Pack electrics beyond the firmware's zero-order model: R0 and OCV with temperature
// and a first-order RC polarisation branch (relaxation after a current step).
struct PackParams {
  Curve resistance_factor_vs_temp{{-20.0, -10.0, 0.0, 10.0, 25.0, 40.0}, {3.6, 2.7, 2.0, 1.45, 1.0, 0.85}};
  double ocv_temp_coeff_V_per_K = 1.0e-4;   // per cell, entropic shift around 25 degC
  double polarisation_ohm = 0.8e-3;         // R1 at 25 degC (scaled like R0)
  double polarisation_tau_s = 40.0;         // R1 C1
  // Lumped thermal model: C dT/dt = I^2 R + heater - UA (T - T_ambient) - chiller
  double heat_capacity_J_K = 2.6e6;         // ~2600 kg of cells and structure
  double ua_W_K = 120.0;
  double heater_on_C = 5.0;                 // battery heater keeps the pack warm in winter
  double heater_off_C = 10.0;
  double heater_W = 6000.0;
  double chiller_on_C = 35.0;
  double chiller_off_C = 30.0;
  double chiller_heat_W = 6000.0;           // heat removed
  double chiller_electric_W = 2500.0;       // drawn from the pack (counted in aux)
  double initial_temp_C = 25.0;
};

struct MotorThermalParams {
  double heat_capacity_J_K = 1.2e5;
  double ua_W_K = 200.0;                    // liquid cooled
};

// Auxiliaries, drawn through the aux inverter and the DC-DC: a base load, HVAC with
// the ambient, the air compressor on a pressure hysteresis, doors.
struct AuxParams {
  double base_W = 3000.0;              // 24 V DC-DC, steering pump, lights, controllers
  double cabin_setpoint_C = 21.0;
  double cabin_ua_W_K = 450.0;         // body conduction + ventilation, doors closed
  double door_ua_W_K = 900.0;          // extra while doors are open
  double cooling_cop = 2.5;
  double heating_cop = 1.0;            // resistive heaters (most North American buses)
  double hvac_fan_W = 800.0;
  double hvac_max_W = 30000.0;
  double layover_hvac_factor = 0.3;    // HVAC in low mode at the terminus
  double solar_gain_W = 1500.0;        // cooling load from the sun (summer)
  double compressor_W = 6500.0;
  double air_capacity_l = 300.0;       // reservoir, at the cut-in..cut-out band (free air)
  double air_leak_l_s = 0.4;
  double air_per_door_cycle_l = 40.0;  // doors + kneeling at a stop
  double air_per_brake_kJ_l = 0.02;    // brake chambers: litres per kJ of friction braking
  double compressor_l_s = 8.0;
  double door_W = 400.0;               // door actuators, ramp, interior lights while open
};

struct PlantParams {
  VehicleParams vehicle = kXcelsiorCharge40;
  MotorLossParams motor;
  InverterParams inverter;
  BrakeParams brakes;
  BmsParams bms;
  PackParams pack;
  MotorThermalParams motor_thermal;
  AuxParams aux;
  double ambient_C = 25.0;
  double driver_lag_s = 0.7;           // first-order lag of the driver on the cycle speed
  double driver_max_accel_m_s2 = 1.6;
  // Road grade along the route, by distance (repeats every profile length).
  Curve grade_vs_distance{{0.0, 1.0}, {0.0, 0.0}};
  // Passengers: mean mass, boarding and alighting per stop (scenarios draw them).
  double passenger_kg = 68.0;
  double mean_boarding_per_stop = 3.0;
  SensorParams sensors;                // what the CAN side measures (sim/vbus/sensors)
};

// The first implausible value: its key as in a plant file ("plant.pack.heater_W"; a vehicle
// field by its name) and the bound with its physical reason; an empty key: all plausible.
struct PlantFieldError {
  std::string key;
  const char* rule = nullptr;
};
PlantFieldError check_plant_params(const PlantParams& p);

}  // namespace busrange::sim
