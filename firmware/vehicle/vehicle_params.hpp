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

// Checks what a vehicle file could get wrong: every value finite (each comparison below is
// false for NaN) and within what any road bus can have, from a minibus to a loaded 25 m
// bi-articulated one, so that a slip of units or exponent (1e30 kg, a negative capacity,
// no cells) is refused with the key's line, never simulated (issue 15). Each bound says why.
struct InvalidField {
  const char* field = nullptr;  // nullptr: all plausible
  const char* rule = nullptr;   // the bound and its physical reason
};

namespace vehicle_detail {
constexpr bool within(double v, double lo, double hi) { return v >= lo && v <= hi; }
template <typename Table>
constexpr bool axis_within(const Table& t, bool y, double lo, double hi) {
  for (std::size_t i = 0; i < t.size; ++i) {
    if (!within(y ? t.y[i] : t.x[i], lo, hi)) return false;
  }
  return true;
}
}  // namespace vehicle_detail

constexpr InvalidField check_vehicle_params(const VehicleParams& p) {
  using vehicle_detail::axis_within;
  using vehicle_detail::within;
  if (!within(p.curb_mass_kg, 1000.0, 60000.0))
    return {"curb_mass_kg", "within 1,000..60,000 kg (a minibus is over 2 t, a bi-articulated bus about 30 t empty)"};
  if (!within(p.max_payload_kg, 0.0, 30000.0))
    return {"max_payload_kg", "within 0..30,000 kg (250 passengers of 68 kg, the most a 25 m bus carries, are 17 t)"};
  if (!within(p.payload_kg, 0.0, p.max_payload_kg)) return {"payload_kg", "within 0..max_payload_kg"};
  if (!(p.rotating_mass_fraction >= 0.0 && p.rotating_mass_fraction < 0.5))
    return {"rotating_mass_fraction", "within 0..0.5 (wheels, axles and motor add 5-15 % of a bus's mass)"};
  if (!within(p.air_density_kg_m3, 0.5, 2.0))
    return {"air_density_kg_m3", "within 0.5..2.0 kg/m3 (0.7 at 5,000 m, 1.5 at -40 degC at sea level)"};
  if (!within(p.drag_coefficient, 0.1, 2.0))
    return {"drag_coefficient", "within 0.1..2.0 (a streamlined car 0.2, a bus 0.6-0.8, a flat plate 1.2-2)"};
  if (!within(p.frontal_area_m2, 1.0, 20.0))
    return {"frontal_area_m2", "within 1..20 m2 (a double-decker is 2.55 m x 4.4 m = 11 m2)"};
  if (!(p.rolling_resistance >= 0.0 && p.rolling_resistance < 0.1))
    return {"rolling_resistance", "within 0..0.1 (truck tyres on asphalt 0.004-0.012; 0.1 is sand)"};
  if (!within(p.gravity_m_s2, 9.7, 10.0))
    return {"gravity_m_s2", "within 9.7..10 m/s2 (9.78 at the equator, 9.83 at the poles, 10 rounded)"};
  if (!within(p.tire_radius_m, 0.2, 1.0))
    return {"tire_radius_m", "within 0.2..1.0 m (22.5 in bus tyres are about 0.5 m; a metre is a mining truck's)"};
  if (!(p.loaded_radius_factor > 0.5 && p.loaded_radius_factor <= 1.0))
    return {"loaded_radius_factor", "within 0.5..1 (a loaded tyre is a few percent smaller, never larger)"};
  if (!(p.effective_radius_factor > 0.5 && p.effective_radius_factor <= 1.0))
    return {"effective_radius_factor", "within 0.5..1 (the rolling radius is a few percent under the free one)"};
  if (!(p.final_drive_ratio > 0.01 && p.final_drive_ratio <= 1.0))
    return {"final_drive_ratio", "within 0.01..1 (wheel / motor speed: a reduction, 1 for a hub motor)"};
  if (!(p.final_drive_efficiency > 0.5 && p.final_drive_efficiency <= 1.0))
    return {"final_drive_efficiency", "within 0.5..1 (axles are 0.95-0.98 efficient)"};
  if (!(p.motor_max_torque_Nm > 0.0 && p.motor_max_torque_Nm <= 20000.0))
    return {"motor_max_torque_Nm", "within 0..20,000 Nm (direct-drive bus motors give 2,000-4,000 Nm)"};
  if (!(p.motor_max_power_W > 0.0 && p.motor_max_power_W <= 2e6))
    return {"motor_max_power_W", "within 0..2 MW (bus and truck motors are 100-500 kW; 2 MW is a locomotive's)"};
  if (!(p.motor_max_speed_rad_s > 0.0 && p.motor_max_speed_rad_s <= 2100.0))
    return {"motor_max_speed_rad_s", "within 0..2,100 rad/s (traction motors turn at most 15,000-20,000 rpm)"};
  if (!(p.willans_efficiency > 0.5 && p.willans_efficiency <= 1.0))
    return {"willans_efficiency", "within 0.5..1 (traction motors are 90-97 % efficient at load)"};
  if (!(p.willans_loss_torque_Nm >= 0.0 && p.willans_loss_torque_Nm < p.motor_max_torque_Nm))
    return {"willans_loss_torque_Nm", "within 0..motor_max_torque_Nm (a loss over the rated torque could never turn)"};
  if (!p.regen_efficiency_vs_soc.x_increasing() || !axis_within(p.regen_efficiency_vs_soc, false, 0.0, 1.0) ||
      !axis_within(p.regen_efficiency_vs_soc, true, 0.0, 1.0))
    return {"regen_efficiency_vs_soc", "soc increasing within 0..1, efficiency within 0..1"};
  if (!(p.inverter_efficiency > 0.5 && p.inverter_efficiency <= 1.0))
    return {"inverter_efficiency", "within 0.5..1 (traction inverters are 95-99 % efficient)"};
  if (!(p.capacity_Ah > 0.0 && p.capacity_Ah <= 10000.0))
    return {"capacity_Ah", "within 0..10,000 Ah (a 1 MWh pack at 600 V is 1,700 Ah)"};
  if (!within(p.r_discharge_ohm, 0.0, 1.0))
    return {"r_discharge_ohm", "within 0..1 Ohm (a pack's R0 is milliohms; 1 Ohm at 500 A would drop 500 V)"};
  if (!within(p.r_charge_ohm, 0.0, 1.0))
    return {"r_charge_ohm", "within 0..1 Ohm (a pack's R0 is milliohms; 1 Ohm at 500 A would drop 500 V)"};
  if (!(p.cells_series >= 1 && p.cells_series <= 600))
    return {"cells_series", "within 1..600 (600 cells of 2.5 V are 1,500 V DC, the top of low voltage)"};
  if (!(p.cells_parallel >= 1 && p.cells_parallel <= 2000))
    return {"cells_parallel", "within 1..2,000 (a 10,000 Ah pack of 5 Ah cells)"};
  if (!p.cell_ocv_vs_soc.x_increasing() || !p.cell_ocv_vs_soc.y_increasing() ||
      !axis_within(p.cell_ocv_vs_soc, false, 0.0, 1.0) || !axis_within(p.cell_ocv_vs_soc, true, 1.0, 5.0))
    return {"cell_ocv_vs_soc", "soc and ocv_V strictly increasing, soc within 0..1, ocv_V within 1..5 V (lithium cells: "
                               "1.5 V for titanate at empty, 4.4 V the highest charge voltage)"};
  if (!(p.max_discharge_current_A > 0.0 && p.max_discharge_current_A <= 10000.0))
    return {"max_discharge_current_A", "within 0..10,000 A (2 MW at 200 V)"};
  if (!within(p.max_charge_current_A, 0.0, 10000.0))
    return {"max_charge_current_A", "within 0..10,000 A (a 1 MW pantograph charger at 600 V gives 1,700 A)"};
  if (!(p.max_cell_voltage_V > 1.0 && p.max_cell_voltage_V <= 5.0))
    return {"max_cell_voltage_V", "within 1..5 V (no lithium cell charges above 4.5 V)"};
  if (!(p.min_cell_voltage_V > 0.0 && p.min_cell_voltage_V < p.max_cell_voltage_V))
    return {"min_cell_voltage_V", "within 0..max_cell_voltage_V"};
  if (!within(p.aux_power_W, 0.0, 100e3))
    return {"aux_power_W", "within 0..100 kW (a bus's HVAC at full heat or cooling is 20-40 kW)"};
  if (!(p.reserve_soc >= 0.0 && p.reserve_soc < 1.0)) return {"reserve_soc", "within 0..1"};
  return {};
}

// The name of the first implausible field, or nullptr (check_vehicle_params says why).
constexpr const char* first_invalid_field(const VehicleParams& p) { return check_vehicle_params(p).field; }

static_assert(first_invalid_field(kXcelsiorCharge40) == nullptr, "the default bus must be valid");

}  // namespace busrange
