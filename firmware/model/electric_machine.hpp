// Electric machine (thesis eq. 10-11, Figures 4 and 5).
//
// Torque envelope (Figure 5): constant torque up to the base speed, constant power
// above it, nothing beyond the maximum speed. It holds in both directions.
//
// Traction: a Willans line (Rizzoni et al. 1999),
//   P_el = (P_mech + T_loss omega) / e
// e is the slope and T_loss omega the speed-proportional spinning (idle) loss, which
// the machine draws even at zero torque while it turns.
// Regen: P_el = eta_regen * P_mech, with eta_regen from the regen block (regen.hpp).
#pragma once

#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::model {

template <typename T>
class ElectricMachine {
 public:
  explicit constexpr ElectricMachine(const VehicleParams& p)
      : max_torque_Nm_(numerics::from_double<T>(p.motor_max_torque_Nm)),
        max_power_W_(numerics::from_double<T>(p.motor_max_power_W)),
        max_speed_rad_s_(numerics::from_double<T>(p.motor_max_speed_rad_s)),
        base_speed_rad_s_(numerics::from_double<T>(p.motor_max_power_W / p.motor_max_torque_Nm)),
        willans_e_(numerics::from_double<T>(p.willans_efficiency)),
        inv_willans_e_(numerics::from_double<T>(1.0 / p.willans_efficiency)),
        loss_torque_Nm_(numerics::from_double<T>(p.willans_loss_torque_Nm)) {}

  // Largest torque magnitude at a speed (Figure 5).
  T max_torque_Nm(T speed_rad_s) const {
    if (speed_rad_s > max_speed_rad_s_) return T(0);
    if (speed_rad_s > base_speed_rad_s_) return max_power_W_ / speed_rad_s;
    return max_torque_Nm_;
  }
  bool over_speed(T speed_rad_s) const { return speed_rad_s > max_speed_rad_s_; }

  // Electric power in traction (torque >= 0): the Willans line.
  T traction_power_W(T torque_Nm, T speed_rad_s) const {
    return (torque_Nm + loss_torque_Nm_) * speed_rad_s * inv_willans_e_;
  }
  // The largest torque an electric power allows in traction (the Willans line
  // inverted), for clamping to the battery's limit. speed > 0.
  T torque_for_traction_power_Nm(T electric_power_W, T speed_rad_s) const {
    return electric_power_W * willans_e_ / speed_rad_s - loss_torque_Nm_;
  }
  // Efficiency of the Willans line at a torque magnitude (the network's eta_EM input).
  T willans_efficiency(T torque_abs_Nm, T speed_rad_s) const {
    if (!(speed_rad_s > T(0)) || !(torque_abs_Nm > T(0))) return T(0);
    return willans_e_ * torque_abs_Nm / (torque_abs_Nm + loss_torque_Nm_);
  }

  constexpr T base_speed_rad_s() const { return base_speed_rad_s_; }

 private:
  T max_torque_Nm_;
  T max_power_W_;
  T max_speed_rad_s_;
  T base_speed_rad_s_;
  T willans_e_;
  T inv_willans_e_;
  T loss_torque_Nm_;
};

}  // namespace busrange::model
