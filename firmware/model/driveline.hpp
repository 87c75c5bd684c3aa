// Wheel (thesis eq. 4-7) and final drive (eq. 8-9).
//
//   T_w = F_w R_loaded,  R_loaded = 0.98 R_w       (torque arm: the loaded radius)
//   omega_w = V / R_eff,  R_eff = 0.95 R_w          (rolling radius)
// The two radii differ, so the axle power T_w omega_w is R_loaded/R_eff = 1.032 times
// the road power F_w V: the model's tyre loss in traction (and, as the thesis writes
// it, a gain of the same ratio in regen). The energy balance names it.
//
// Final drive, in its physical reading (the printed eq. 8-9 are upside down, see
// docs/model.md): tau = 0.176 is wheel speed over motor speed, a 5.68:1 reduction.
//   omega_m = omega_w / tau
//   T_m = T_w tau / eta_diff   (traction: the motor supplies the axle's loss)
//   T_m = T_w tau * eta_diff   (regen: the axle's loss is taken from the wheel power)
#pragma once

#include "firmware/numerics/divisor.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::model {

template <typename T>
class Driveline {
 public:
  explicit constexpr Driveline(const VehicleParams& p)
      : loaded_radius_m_(numerics::from_double<T>(p.loaded_radius_factor * p.tire_radius_m)),
        per_loaded_radius_(loaded_radius_m_),
        inv_effective_radius_(numerics::from_double<T>(1.0 / (p.effective_radius_factor * p.tire_radius_m))),
        ratio_(numerics::from_double<T>(p.final_drive_ratio)),
        inv_ratio_(numerics::from_double<T>(1.0 / p.final_drive_ratio)),
        efficiency_(numerics::from_double<T>(p.final_drive_efficiency)),
        inv_efficiency_(numerics::from_double<T>(1.0 / p.final_drive_efficiency)) {}

  T wheel_torque_Nm(T wheel_force_N) const { return wheel_force_N * loaded_radius_m_; }
  T wheel_force_N(T wheel_torque_Nm) const { return per_loaded_radius_(wheel_torque_Nm); }
  T wheel_speed_rad_s(T speed_m_s) const { return speed_m_s * inv_effective_radius_; }
  T motor_speed_rad_s(T wheel_speed_rad_s) const { return wheel_speed_rad_s * inv_ratio_; }

  // Motor torque for a wheel torque (eq. 8, physical reading).
  T motor_torque_Nm(T wheel_torque_Nm) const {
    return wheel_torque_Nm >= T(0) ? wheel_torque_Nm * ratio_ * inv_efficiency_
                                   : wheel_torque_Nm * ratio_ * efficiency_;
  }
  // Inverse: the wheel torque a motor torque gives.
  T wheel_torque_from_motor_Nm(T motor_torque_Nm) const {
    return motor_torque_Nm >= T(0) ? motor_torque_Nm * inv_ratio_ * efficiency_
                                   : motor_torque_Nm * inv_ratio_ * inv_efficiency_;
  }

 private:
  T loaded_radius_m_;
  numerics::Divisor<T> per_loaded_radius_;  // x / loaded_radius_m_, every model step
  T inv_effective_radius_;
  T ratio_;
  T inv_ratio_;
  T efficiency_;
  T inv_efficiency_;
};

}  // namespace busrange::model
