// The plant's traction machine: a speed x torque loss map (a PM machine, not the
// firmware's Willans line), tabulated from MotorLossParams at construction and read
// by bilinear interpolation, as a map measured on a test bench would be.
// Electric power, motoring or generating: P_el = T omega + P_loss(|T|, omega).
#pragma once

#include "firmware/vehicle/vehicle_params.hpp"
#include "sim/vbus/plant/curve.hpp"
#include "sim/vbus/plant/plant_params.hpp"

namespace busrange::sim {

class MotorMap {
 public:
  MotorMap(const VehicleParams& v, const MotorLossParams& p);

  // Torque envelope (constant torque, then constant power), both directions.
  double max_torque_Nm(double speed_rad_s) const;
  double loss_W(double torque_abs_Nm, double speed_rad_s) const { return loss_(speed_rad_s, torque_abs_Nm); }
  double electric_power_W(double torque_Nm, double speed_rad_s) const {
    return torque_Nm * speed_rad_s + loss_W(torque_Nm < 0 ? -torque_Nm : torque_Nm, speed_rad_s);
  }
  // Mechanical over electric (motoring) or electric over mechanical (generating); 0 if
  // the machine gives nothing useful at this point.
  double efficiency(double torque_Nm, double speed_rad_s) const;
  const Map2D& loss_map() const { return loss_; }

 private:
  double max_torque_;
  double max_power_;
  double max_speed_;
  Map2D loss_;  // x: speed rad/s, y: |torque| Nm, z: W
};

}  // namespace busrange::sim
