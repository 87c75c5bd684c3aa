// The driver: follows a speed trace with a first-order lag (dv/dt = (v_ref - v) / tau),
// within the bus's comfort limits. Towards a stop it keeps a minimum braking so the
// bus comes to rest instead of creeping up to zero.
#pragma once

#include <algorithm>

namespace busrange::sim {

struct DriverModel {
  double lag_s = 0.7;
  double max_accel_m_s2 = 1.6;
  double max_decel_m_s2 = 5.0;
  double stopping_decel_m_s2 = 0.6;

  double accel_request(double target_m_s, double speed_m_s) const {
    double a = (target_m_s - speed_m_s) / lag_s;
    if (!(target_m_s > 0.05) && speed_m_s > 0) a = std::min(a, -stopping_decel_m_s2);
    return std::min(max_accel_m_s2, std::max(-max_decel_m_s2, a));
  }
};

}  // namespace busrange::sim
