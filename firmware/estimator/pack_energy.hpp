// PackEnergy: the battery energy between two SoCs at OCV, capacity x the integral of the
// pack OCV over SoC (exact trapezoids for the piecewise-linear table). The pack OCV table
// is the vehicle's cell table x cells in series, converted once.
#pragma once

#include <array>
#include <cstddef>

#include "firmware/estimator/units.hpp"
#include "firmware/numerics/lookup_table.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {

template <typename T>
class PackEnergy {
  using U = EstimatorUnits<T>;

 public:
  using Table = numerics::Table1D<T, kOcvTableCapacity>;

  // p in SI; the pack OCV in T's voltage unit (daV for Fixed: a 750 V pack is 75).
  explicit constexpr PackEnergy(const VehicleParams& p)
      : ocv_(p.cell_ocv_vs_soc.as<T>()), reserve_soc_(numerics::from_double<T>(p.reserve_soc)) {
    const T n = numerics::from_double<T>(static_cast<double>(p.cells_series));
    if constexpr (std::is_floating_point_v<T>) {
      for (std::size_t i = 0; i < ocv_.size; ++i) ocv_.y[i] = ocv_.y[i] * n;
    } else {  // the product in double: a cell's 4.2 V is 0.42 daV, 2^-18 of which is 1e-5 relative
      for (std::size_t i = 0; i < ocv_.size; ++i) {
        ocv_.y[i] = in_units<T>(p.cell_ocv_vs_soc.y[i] * static_cast<double>(p.cells_series), U::kVoltage_V);
      }
    }
    // The running integral at each breakpoint, summed in double once: between_J is then two
    // lookups and a difference, not a loop over the table (it runs four times a range update).
    const auto& c = p.cell_ocv_vs_soc;
    const double cells = static_cast<double>(p.cells_series);
    double area = 0.0;
    for (std::size_t i = 0; i < ocv_.size; ++i) {
      if (i > 0) area += (c.x[i] - c.x[i - 1]) * (c.y[i - 1] + c.y[i]) * cells * 0.5;
      area_to_[i] = in_units<T>(area, U::kVoltage_V);
    }
  }

  // Energy (J; Fixed: 1.024 MJ) from soc_low to soc_high (0 if not above) for a capacity in A s
  // (hA x 1,024 s). V x A s = J; daV x hA x 1,024 s = 1.024 MJ: the same formula in either unit set.
  T between_J(T soc_low, T soc_high, T capacity_As) const {
    const T a = numerics::clamp(soc_low, T(0), T(1));
    const T b = numerics::clamp(soc_high, T(0), T(1));
    if (!(b > a)) return T(0);
    return (area_to(b) - area_to(a)) * capacity_As;
  }
  // Down to the reserve SoC (range counts to it).
  T usable_J(T soc, T capacity_As) const { return between_J(reserve_soc_, soc, capacity_As); }

  constexpr const Table& ocv() const { return ocv_; }
  T reserve_soc() const { return reserve_soc_; }

 private:
  // The integral of the pack OCV (V x SoC) from the first breakpoint to s: the running sum
  // at the breakpoint below plus the trapezoid to s; the end values held outside the table.
  T area_to(T s) const {
    const std::size_t last = ocv_.size - 1;
    if (!(s > ocv_.x[0])) return (s - ocv_.x[0]) * ocv_.y[0];
    if (!(s < ocv_.x[last])) return area_to_[last] + (s - ocv_.x[last]) * ocv_.y[last];
    std::size_t lo = 0, hi = last;  // x[lo] <= s < x[hi]
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      (ocv_.x[mid] > s ? hi : lo) = mid;
    }
    const T t = (s - ocv_.x[lo]) / (ocv_.x[hi] - ocv_.x[lo]);
    const T y = ocv_.y[lo] + t * (ocv_.y[hi] - ocv_.y[lo]);
    return area_to_[lo] + (s - ocv_.x[lo]) * (ocv_.y[lo] + y) * T(0.5f);
  }

  Table ocv_;
  T reserve_soc_;
  std::array<T, kOcvTableCapacity> area_to_{};
};

}  // namespace busrange::estimator
