// Vehicle parameters: everything the bus model needs to know about one bus.
//
// The default is the New Flyer Xcelsior CHARGE NG 40 of the thesis (Table 1 and
// Table 2). Values the thesis does not give are chosen here; each says where it
// comes from. docs/model.md lists them all with the reasoning. Host tools load
// another bus from a TOML file (sim/config) into this same struct.
//
// Everything here is in SI units (kg, m, s, N, W, A, V, Ohm); the cell table is per
// cell. The struct is double: the model converts it once, at construction, into its
// own scalar type and precomputes what it needs.
#pragma once

#include <cstddef>

#include "firmware/numerics/lookup_table.hpp"

namespace busrange {

inline constexpr std::size_t kOcvTableCapacity = 32;
inline constexpr std::size_t kRegenTableCapacity = 16;

struct VehicleParams {
  // --- Body and road load (eq. 1-3) -------------------------------------------------
  double curb_mass_kg = 13086.0;         // Table 1/2: 28,850 lb curb weight
  double payload_kg = 0.0;               // passengers and load; full: 18813 - 13086 = 5727 kg
  double max_payload_kg = 5727.0;        // Table 2: 84 passengers x 150 lb (68 kg)
  double rotating_mass_fraction = 0.1;   // Table 2: M_eff = 1.1 M; M_eq = 0.1 x curb mass
                                         // (rotating parts do not grow with payload)
  double air_density_kg_m3 = 1.225;      // Table 2: sea level
  double drag_coefficient = 0.65;        // Table 2
  double frontal_area_m2 = 7.72;         // Table 2: 90 % of width x height
  double rolling_resistance = 0.008;     // Table 2: Continental, approximate maximum
  double gravity_m_s2 = 9.80665;         // standard gravity

  // --- Wheel (eq. 4-7) -------------------------------------------------------------
  double tire_radius_m = 0.4929;         // Table 2: 305/70R22.5
  double loaded_radius_factor = 0.98;    // eq. 5: R_w,loaded = 0.98 R_w (torque arm)
  double effective_radius_factor = 0.95; // eq. 7: R_w,eff = 0.95 R_w (rolling radius)

  // --- Final drive (eq. 8-9), physical reading: motor speed = wheel speed / ratio ----
  double final_drive_ratio = 0.176;      // thesis tau_diff (wheel/motor speed): 5.68:1
  double final_drive_efficiency = 0.97;  // not given; a single-reduction hypoid axle
                                         // (ZF AVE 130 class) is 0.96-0.98

  // --- Electric machine (eq. 10-11, Figure 5) ----------------------------------------
  double motor_max_torque_Nm = 1400.0;   // Table 1: 1,033 lb-ft
  double motor_max_power_W = 160e3;      // Table 1: 160 kW (base speed 160e3/1400 = 114 rad/s)
  double motor_max_speed_rad_s = 440.0;  // not given; ~4200 rpm, 70 mph at the 5.68:1 axle
  // Willans line in traction: P_el = (P_mech + T_loss x omega) / e. Not given; chosen
  // so that the machine is 92-94 % efficient at rated load and drops at light load,
  // the shape of thesis Figure 4 for a PM traction motor.
  double willans_efficiency = 0.95;      // e: the slope of the Willans line
  double willans_loss_torque_Nm = 8.0;   // T_loss: speed-proportional spinning loss
  // Regen efficiency vs SoC (eq. 11, eta_EM,regen): the thesis uses a table "derived
  // experimentally" without giving it. Fitted by least squares (busrange-train
  // --fit-regen-table) to the same dyno and drive logs as the regen network
  // (tools/train-regen.sh, data/nn/training.txt), so that PBM against PIML is fair; flat
  // below 0.85, where the pack takes charge freely; 0 at full charge (the prior before the
  // fit: 0.88, 0.80 at 0.90, 0.50 at 0.95).
  numerics::Table1D<double, kRegenTableCapacity> regen_efficiency_vs_soc{
      {0.85, 0.90, 0.95, 1.0}, {0.7760, 0.8711, 0.6881, 0.0}, 4};

  // --- Inverter (eq. 12) -----------------------------------------------------------
  double inverter_efficiency = 0.95;     // thesis: eta_M-Inv = 0.95

  // --- Battery (eq. 13-18) ---------------------------------------------------------
  double capacity_Ah = 841.13;           // Table 2: C_nom, from dyno data
  double r_discharge_ohm = 1.5e-3;       // Table 2: R0, pack level (fitted on pack data)
  double r_charge_ohm = 1.5e-3;          // Table 2 gives one R0; eq. 16 allows two
  int cells_series = 141;                // not given; 440 kWh / 841.13 Ah / 3.716 V
                                         // (mean cell OCV) = 140.8
  int cells_parallel = 168;              // not given; 841.13 Ah / 5.0 Ah per cell
  // Cell OCV vs SoC: NMC811/graphite (LG M50) from PyBaMM Chen2020 electrode OCPs,
  // full-cell OCV derived in data/ocv/ (BSD-3). 141 x mean 3.716 V = 524 V nominal.
  numerics::Table1D<double, kOcvTableCapacity> cell_ocv_vs_soc{
      {0.00, 0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50,
       0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95, 1.00},
      {2.5000, 3.1246, 3.3139, 3.4397, 3.4866, 3.5304, 3.5835, 3.6242, 3.6632, 3.7059, 3.7491,
       3.7932, 3.8376, 3.8847, 3.9393, 3.9851, 4.0342, 4.0717, 4.0867, 4.1102, 4.1867},
      21};
  // Pack limits (BMS). Not given; chosen for a 440 kWh NMC pack and a 160 kW motor.
  double max_discharge_current_A = 700.0;  // ~1.6C peak
  double max_charge_current_A = 450.0;     // ~0.5C peak regen / depot charge
  double min_cell_voltage_V = 2.8;         // under load
  double max_cell_voltage_V = 4.2;

  // --- Auxiliaries (eq. 17) --------------------------------------------------------
  double aux_power_W = 5000.0;           // a 40-ft bus without HVAC: air compressor,
                                         // steering pump, 24 V DC-DC, lights

  // --- Range ---------------------------------------------------------------------
  double reserve_soc = 0.10;             // SoC kept in reserve: range counts down to it

  // Derived values
  constexpr double total_mass_kg() const { return curb_mass_kg + payload_kg; }
  constexpr double equivalent_rotating_mass_kg() const { return rotating_mass_fraction * curb_mass_kg; }
  constexpr double capacity_As() const { return capacity_Ah * 3600.0; }
  constexpr double pack_min_voltage_V() const { return min_cell_voltage_V * cells_series; }
  constexpr double pack_max_voltage_V() const { return max_cell_voltage_V * cells_series; }
  constexpr double pack_ocv_V(double soc) const { return cell_ocv_vs_soc(soc) * cells_series; }
};

// The default bus (thesis Table 2).
inline constexpr VehicleParams kXcelsiorCharge40{};

// Checks what a vehicle file could get wrong. Returns the name of the first bad field,
// or nullptr if all are plausible.
constexpr const char* first_invalid_field(const VehicleParams& p) {
  if (!(p.curb_mass_kg > 0.0)) return "curb_mass_kg";
  if (!(p.max_payload_kg >= 0.0)) return "max_payload_kg";
  if (!(p.payload_kg >= 0.0 && p.payload_kg <= p.max_payload_kg)) return "payload_kg";
  if (!(p.rotating_mass_fraction >= 0.0 && p.rotating_mass_fraction < 1.0)) return "rotating_mass_fraction";
  if (!(p.air_density_kg_m3 > 0.0)) return "air_density_kg_m3";
  if (!(p.drag_coefficient >= 0.0)) return "drag_coefficient";
  if (!(p.frontal_area_m2 >= 0.0)) return "frontal_area_m2";
  if (!(p.rolling_resistance >= 0.0 && p.rolling_resistance < 0.1)) return "rolling_resistance";
  if (!(p.gravity_m_s2 > 0.0)) return "gravity_m_s2";
  if (!(p.tire_radius_m > 0.0)) return "tire_radius_m";
  if (!(p.loaded_radius_factor > 0.5 && p.loaded_radius_factor <= 1.0)) return "loaded_radius_factor";
  if (!(p.effective_radius_factor > 0.5 && p.effective_radius_factor <= 1.0)) return "effective_radius_factor";
  if (!(p.final_drive_ratio > 0.0)) return "final_drive_ratio";
  if (!(p.final_drive_efficiency > 0.0 && p.final_drive_efficiency <= 1.0)) return "final_drive_efficiency";
  if (!(p.motor_max_torque_Nm > 0.0)) return "motor_max_torque_Nm";
  if (!(p.motor_max_power_W > 0.0)) return "motor_max_power_W";
  if (!(p.motor_max_speed_rad_s > 0.0)) return "motor_max_speed_rad_s";
  if (!(p.willans_efficiency > 0.0 && p.willans_efficiency <= 1.0)) return "willans_efficiency";
  if (!(p.willans_loss_torque_Nm >= 0.0)) return "willans_loss_torque_Nm";
  if (!p.regen_efficiency_vs_soc.x_increasing()) return "regen_efficiency_vs_soc";
  for (std::size_t i = 0; i < p.regen_efficiency_vs_soc.size; ++i) {
    const double e = p.regen_efficiency_vs_soc.y[i];
    if (!(e >= 0.0 && e <= 1.0)) return "regen_efficiency_vs_soc";
  }
  if (!(p.inverter_efficiency > 0.0 && p.inverter_efficiency <= 1.0)) return "inverter_efficiency";
  if (!(p.capacity_Ah > 0.0)) return "capacity_Ah";
  if (!(p.r_discharge_ohm >= 0.0)) return "r_discharge_ohm";
  if (!(p.r_charge_ohm >= 0.0)) return "r_charge_ohm";
  if (!(p.cells_series > 0)) return "cells_series";
  if (!(p.cells_parallel > 0)) return "cells_parallel";
  if (!p.cell_ocv_vs_soc.x_increasing() || !p.cell_ocv_vs_soc.y_increasing()) return "cell_ocv_vs_soc";
  if (!(p.max_discharge_current_A > 0.0)) return "max_discharge_current_A";
  if (!(p.max_charge_current_A >= 0.0)) return "max_charge_current_A";
  if (!(p.min_cell_voltage_V > 0.0 && p.min_cell_voltage_V < p.max_cell_voltage_V)) return "min_cell_voltage_V";
  if (!(p.aux_power_W >= 0.0)) return "aux_power_W";
  if (!(p.reserve_soc >= 0.0 && p.reserve_soc < 1.0)) return "reserve_soc";
  return nullptr;
}

static_assert(first_invalid_field(kXcelsiorCharge40) == nullptr, "the default bus must be valid");

}  // namespace busrange
