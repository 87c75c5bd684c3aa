// Road load (thesis eq. 1-3): the force the wheels must put on the road.
//
//   (M + M_eq) dV/dt = F_w - 1/2 rho Cd A V_eff |V_eff| - Cr M g cos(a) - M g sin(a)
//   V_eff = V - V_wind,   a = atan(grade)
//
// cos and sin of atan(g) are 1/sqrt(1+g^2) and g/sqrt(1+g^2): no libm trigonometry.
// Grade is rise over run (0.05 = 5 %); the thesis's eq. 3 divides a percentage by 100.
// V_wind is the wind speed along the direction of travel (a tailwind is positive).
// The aero term keeps the sign of V_eff so a strong tailwind pushes.
// At standstill the rolling resistance acts only against motion: a bus at rest with
// no traction request is held by its brakes (see BusModel).
#pragma once

#include <type_traits>

#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::model {

template <typename T>
struct RoadLoadForces {
  T inertia_N;   // (M + M_eq) a
  T aero_N;      // 1/2 rho Cd A V_eff |V_eff|
  T rolling_N;   // Cr M g cos(a)
  T grade_N;     // M g sin(a)
  T total() const { return inertia_N + aero_N + rolling_N + grade_N; }
  T resistance() const { return aero_N + rolling_N + grade_N; }
};

template <typename T>
class RoadLoad {
 public:
  explicit constexpr RoadLoad(const VehicleParams& p)
      : effective_mass_kg_(numerics::from_double<T>(p.total_mass_kg() + p.equivalent_rotating_mass_kg())),
        inv_effective_mass_(numerics::from_double<T>(1.0 / (p.total_mass_kg() + p.equivalent_rotating_mass_kg()))),
        aero_coefficient_(numerics::from_double<T>(0.5 * p.air_density_kg_m3 * p.drag_coefficient * p.frontal_area_m2)),
        weight_N_(numerics::from_double<T>(p.total_mass_kg() * p.gravity_m_s2)),
        rolling_resistance_(numerics::from_double<T>(p.rolling_resistance)) {}

  // Forces at speed v >= 0 with acceleration a, grade (rise/run) and wind.
  RoadLoadForces<T> forces(T speed_m_s, T accel_m_s2, T grade, T wind_m_s) const {
    const T v_eff = speed_m_s - wind_m_s;
    // cos(atan g); most roads in a cycle file are flat: skip the sqrt and divide there.
    T inv_hyp = T(1);
    if constexpr (std::is_floating_point_v<T>) {
      inv_hyp = grade == T(0) ? T(1) : T(1) / numerics::sqrt(T(1) + grade * grade);
    } else if (grade != T(0)) {
      // The series holds below a 100 % grade (a route's bound); beyond, the root and the division.
      const T g2 = grade * grade;
      inv_hyp = g2 < T(1) ? inverse_root_1p(g2) : T(1) / numerics::sqrt(T(1) + g2);
    }
    RoadLoadForces<T> f;
    f.inertia_N = effective_mass_kg_ * accel_m_s2;
    f.aero_N = aero_coefficient_ * v_eff * numerics::abs(v_eff);
    f.rolling_N = speed_m_s > T(0) ? rolling_resistance_ * weight_N_ * inv_hyp : T(0);
    f.grade_N = weight_N_ * grade * inv_hyp;                           // M g sin(atan g)
    return f;
  }

  constexpr T effective_mass_kg() const { return effective_mass_kg_; }

  // 1 / sqrt(1 + x) for 0 <= x < 1 in fixed point without a root or a division (together 330
  // instructions on the M3, every model step on a graded road): Newton's y' = y (3 - (1 + x) y^2) / 2
  // from the series 1 - x/2 + 3x^2/8, which is within 2.3e-4 for a 30 % grade, so that one
  // step reaches the last bit there; steeper grades take up to four more (the error squares
  // each step). It stops when a step changes nothing.
  static T inverse_root_1p(T x) {  // 0 <= x < 1
    const T one_plus_x = T(1) + x;
    T y = T(1) - x * T(0.5) + x * x * T(0.375);
    for (int k = 0; k < 6; ++k) {
      const T next = y * (T(1.5) - T(0.5) * one_plus_x * y * y);
      if (next == y) break;
      y = next;
    }
    return y;
  }
  // The acceleration a net force gives (eq. 1 solved for dV/dt).
  T acceleration_m_s2(T net_force_N) const { return net_force_N * inv_effective_mass_; }

 private:
  T effective_mass_kg_;
  T inv_effective_mass_;
  T aero_coefficient_;
  T weight_N_;
  T rolling_resistance_;
};

}  // namespace busrange::model
