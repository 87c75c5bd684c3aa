// The regen block: the seam where the physics-informed network replaces the regen
// efficiency coefficient (thesis chapter 3, Figure 11).
//
// Interface (a compile-time concept; BusModel is a template over it):
//   T electric_power_W(const RegenInputs<T>& in) const;
// It maps the machine's regen operating point to its electric power P_EM (<= 0:
// power into the inverter). The inputs are the thesis's theta = [T_diff, omega_diff,
// eta_EM] plus SoC, which the table needs and a network may use.
#pragma once

#include "firmware/numerics/lookup_table.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::model {

template <typename T>
struct RegenInputs {
  T motor_torque_Nm;      // < 0 in regen (after the torque envelope)
  T motor_speed_rad_s;    // > 0
  T willans_efficiency;   // eta_EM of the Willans line at |torque|, speed
  T soc;                  // 0..1
  T battery_temperature_C = T(25);  // a network with the extended inputs may use it
};

// The analytical model's regen: P_EM = eta_regen(SoC) * T omega (eq. 10, 11).
template <typename T>
class RegenEfficiencyTable {
 public:
  explicit constexpr RegenEfficiencyTable(const VehicleParams& p)
      : efficiency_vs_soc_(p.regen_efficiency_vs_soc.as<T>()) {}

  T efficiency(T soc) const { return efficiency_vs_soc_(soc); }
  T electric_power_W(const RegenInputs<T>& in) const {
    return efficiency(in.soc) * in.motor_torque_Nm * in.motor_speed_rad_s;
  }

 private:
  numerics::Table1D<T, kRegenTableCapacity> efficiency_vs_soc_;
};

}  // namespace busrange::model
