#include "sim/vbus/plant/motor_map.hpp"

#include <cmath>

namespace busrange::sim {

MotorMap::MotorMap(const VehicleParams& v, const MotorLossParams& p)
    : max_torque_(v.motor_max_torque_Nm), max_power_(v.motor_max_power_W), max_speed_(v.motor_max_speed_rad_s) {
  const int ns = p.speed_points, nt = p.torque_points;
  for (int i = 0; i < ns; ++i) loss_.x.push_back(max_speed_ * i / (ns - 1));
  for (int j = 0; j < nt; ++j) loss_.y.push_back(max_torque_ * j / (nt - 1));
  for (double w : loss_.x) {
    for (double t : loss_.y) {
      // omega^1.5 as omega * sqrt(omega): no libm transcendental, same on every libm.
      const double turning = w > 0 ? p.standing_W : 0.0;
      loss_.z.push_back(p.copper_W_per_Nm2 * t * t + p.iron_W_per_rad_s_1_5 * w * std::sqrt(w) +
                        p.windage_W_per_rad2_s2 * w * w + turning);
    }
  }
}

double MotorMap::max_torque_Nm(double speed_rad_s) const {
  if (speed_rad_s > max_speed_) return 0.0;
  if (speed_rad_s * max_torque_ > max_power_) return max_power_ / speed_rad_s;
  return max_torque_;
}

double MotorMap::efficiency(double torque_Nm, double speed_rad_s) const {
  const double mech = torque_Nm * speed_rad_s;
  const double el = electric_power_W(torque_Nm, speed_rad_s);
  if (mech > 0) return mech / el;
  if (mech < 0 && el < 0) return el / mech;
  return 0.0;
}

}  // namespace busrange::sim
