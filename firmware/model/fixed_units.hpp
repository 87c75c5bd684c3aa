// The bus model in fixed point: one Q14.18 scalar and a coherent set of units that fits it.
//
// The model is a template over one scalar T, and its equations hold in any coherent unit
// system (F = m a, P = T omega = V I, V = R I). In SI the values span 1.5e-3 Ohm to 3.6e5 V^2
// and 2e5 N: no one Q format of an int32 holds that. In the units below every quantity of a
// step but the smallest coefficients lies within 2^-7 .. 2^12 (docs/numerics.md, Fixed
// point: the measured range of each one), so BusModel<ModelFixed> runs unchanged on
// parameters converted once, at
// construction, by in_fixed_units(). Its inputs and outputs are in these units too: the
// fields keep their SI names (speed_m_s, aux_power_W, battery_current_A ...) but hold
// kW in a _W field, hA (100 A) in an _A field, and so on.
//
//   mass t (1000 kg)      force kN         torque kNm       power kW        energy kJ
//   voltage daV (10 V)    current hA (100 A: kW / daV)     resistance 0.1 Ohm (daV / hA)
//   length m, time s, speed m/s, angle rad, SoC, grade and efficiencies as fractions
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/model/bus_model.hpp"
#include "firmware/numerics/fixed.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::model {

// Q14.18: +-8192 with a resolution of 3.8e-6 of each unit. Q16.16 missed the SoC bound on a
// range run (0.07 pp): the rolling resistance 0.008 and the aero coefficient 3.1e-3 kN/(m/s)^2
// rounded 0.05 % and 0.2 % low and the current ran 0.05 A low for 11 hours (docs/decisions.md).
using ModelFixed = numerics::Fixed<18>;

// The SI value of one fixed unit of each kind.
struct FixedUnits {
  static constexpr double kMass_kg = 1e3;
  static constexpr double kForce_N = 1e3;    // t m/s^2
  static constexpr double kTorque_Nm = 1e3;  // kN m
  static constexpr double kPower_W = 1e3;    // kN m/s
  static constexpr double kVoltage_V = 10.0;
  static constexpr double kCurrent_A = kPower_W / kVoltage_V;       // 100 A
  static constexpr double kResistance_ohm = kVoltage_V / kCurrent_A;  // 0.1 Ohm
};

// The vehicle in the fixed units, in double: BusModel<ModelFixed>(in_fixed_units(p)) converts
// it into Q16.16 as BusModel<double>(p) converts p. Every field with a unit is listed; the
// others are fractions, m, s or rad. capacity_Ah becomes hA h (the fixed Coulomb counter
// counts in uA s whatever the current's unit).
constexpr VehicleParams in_fixed_units(const VehicleParams& si) {
  using U = FixedUnits;
  VehicleParams p = si;
  p.curb_mass_kg = si.curb_mass_kg / U::kMass_kg;
  p.payload_kg = si.payload_kg / U::kMass_kg;
  p.max_payload_kg = si.max_payload_kg / U::kMass_kg;
  p.air_density_kg_m3 = si.air_density_kg_m3 / U::kMass_kg;
  p.motor_max_torque_Nm = si.motor_max_torque_Nm / U::kTorque_Nm;
  p.motor_max_power_W = si.motor_max_power_W / U::kPower_W;
  p.willans_loss_torque_Nm = si.willans_loss_torque_Nm / U::kTorque_Nm;
  p.capacity_Ah = si.capacity_Ah / U::kCurrent_A;
  p.r_discharge_ohm = si.r_discharge_ohm / U::kResistance_ohm;
  p.r_charge_ohm = si.r_charge_ohm / U::kResistance_ohm;
  for (std::size_t i = 0; i < p.cell_ocv_vs_soc.size; ++i) p.cell_ocv_vs_soc.y[i] = si.cell_ocv_vs_soc.y[i] / U::kVoltage_V;
  p.max_discharge_current_A = si.max_discharge_current_A / U::kCurrent_A;
  p.max_charge_current_A = si.max_charge_current_A / U::kCurrent_A;
  p.min_cell_voltage_V = si.min_cell_voltage_V / U::kVoltage_V;
  p.max_cell_voltage_V = si.max_cell_voltage_V / U::kVoltage_V;
  p.aux_power_W = si.aux_power_W / U::kPower_W;
  return p;
}

// The two quantities nearest the format's limit are bound by the parameters alone, not by
// the inputs: the square of the highest pack voltage (eq. 14's discriminant, 3,460 daV^2 for
// the default bus) and the highest pack voltage over R0 (twice the discharge limit's vertex
// current, 3,920 hA). True if both leave 2x headroom in ModelFixed (below 2^12): check once,
// at start-up, before running a vehicle in fixed point. `fu` is in the fixed units.
constexpr bool fits_fixed_units(const VehicleParams& fu) {
  constexpr double kLimit = static_cast<double>(std::int64_t{1} << (31 - ModelFixed::kFractionBits)) / 2.0;
  double cell_max = fu.max_cell_voltage_V;
  for (std::size_t i = 0; i < fu.cell_ocv_vs_soc.size; ++i) {
    cell_max = fu.cell_ocv_vs_soc.y[i] > cell_max ? fu.cell_ocv_vs_soc.y[i] : cell_max;
  }
  const double v = cell_max * fu.cells_series;
  if (!(v * v < kLimit)) return false;
  for (double r : {fu.r_discharge_ohm, fu.r_charge_ohm}) {
    if (r > 0.0 && !(v / r < kLimit)) return false;
  }
  return true;
}

extern template class BusModel<ModelFixed>;

}  // namespace busrange::model
