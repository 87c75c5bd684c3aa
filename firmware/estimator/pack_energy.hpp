// PackEnergy: the battery energy between two SoCs at OCV, capacity x the integral of the
// pack OCV over SoC (exact trapezoids for the piecewise-linear table). The pack OCV table
// is the vehicle's cell table x cells in series, converted once.
#pragma once

#include <cstddef>

#include "firmware/numerics/lookup_table.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {

template <typename T>
class PackEnergy {
 public:
  using Table = numerics::Table1D<T, kOcvTableCapacity>;

  explicit PackEnergy(const VehicleParams& p)
      : ocv_(p.cell_ocv_vs_soc.as<T>()), reserve_soc_(numerics::from_double<T>(p.reserve_soc)) {
    const T n = numerics::from_double<T>(static_cast<double>(p.cells_series));
    for (std::size_t i = 0; i < ocv_.size; ++i) ocv_.y[i] = ocv_.y[i] * n;
  }

  // Energy (J) from soc_low to soc_high (0 if not above) for a capacity in A*s.
  T between_J(T soc_low, T soc_high, T capacity_As) const {
    const T a = numerics::clamp(soc_low, T(0), T(1));
    const T b = numerics::clamp(soc_high, T(0), T(1));
    if (!(b > a)) return T(0);
    // Trapezoids between a, the breakpoints inside (a, b), and b.
    T area = T(0);
    T x_prev = a;
    T y_prev = ocv_(a);
    for (std::size_t i = 0; i <= ocv_.size; ++i) {
      const T x = i < ocv_.size ? ocv_.x[i] : b;
      if (!(x > x_prev)) continue;
      const T xe = numerics::min(x, b);
      const T ye = ocv_(xe);
      area += (xe - x_prev) * (y_prev + ye) * T(0.5);
      x_prev = xe;
      y_prev = ye;
      if (!(xe < b)) break;
    }
    return area * capacity_As;
  }
  // Down to the reserve SoC (range counts to it).
  T usable_J(T soc, T capacity_As) const { return between_J(reserve_soc_, soc, capacity_As); }

  const Table& ocv() const { return ocv_; }
  T reserve_soc() const { return reserve_soc_; }

 private:
  Table ocv_;
  T reserve_soc_;
};

}  // namespace busrange::estimator
