// Zero-order battery (thesis eq. 13-16), at pack level.
//
// Table 2's R0 = 1.5 mOhm and C_nom = 841.13 Ah were fitted on pack data, so the model
// works at pack level: V_OC,pack = N_s OCV_cell(SoC). Eq. 13-14 at cell level
// (P_cell = P / (N_s N_p), R_cell = R0 N_p / N_s) give the same pack current.
//
// Eq. 14 is solved in its stable form
//   I = 2 P / (V_OC + sqrt(V_OC^2 - 4 P R0))
// which is exact at P = 0 and stays finite as R0 -> 0 (the textbook form
// (V_OC - sqrt(...)) / 2 R0 cancels catastrophically at small power and is 0/0 at R0 = 0).
// V = V_OC - R0 I (eq. 15); R0 = R_discharge for P > 0, R_charge for P < 0 (eq. 16).
//
// Limits, from the BMS: the discharge and charge current limits and the min/max pack
// voltage define the power the pack can give or take at this SoC; a power beyond
// them is clamped and flagged. The discriminant of eq. 14 is the last guard.
#pragma once

#include <cstdint>

#include "firmware/model/model_flags.hpp"
#include "firmware/numerics/lookup_table.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::model {

template <typename T>
struct BatteryLimits {
  T max_power_W;     // >= 0: the most the pack can deliver now
  T min_power_W;     // <= 0: the most it can take (regen, charging)
  std::uint16_t discharge_flags;  // what sets max_power_W if it is reached
  std::uint16_t charge_flags;     // what sets min_power_W if it is reached
};

template <typename T>
struct BatteryOperatingPoint {
  T power_W;         // at the terminals, after clamping
  T current_A;       // > 0 discharge
  T voltage_V;       // terminal
  T ocv_V;
  T resistive_loss_W;  // I^2 R0
  std::uint16_t flags;
};

template <typename T>
class Battery {
 public:
  explicit constexpr Battery(const VehicleParams& p)
      : pack_ocv_vs_soc_(scaled_ocv(p)),
        r_discharge_ohm_(numerics::from_double<T>(p.r_discharge_ohm)),
        r_charge_ohm_(numerics::from_double<T>(p.r_charge_ohm)),
        inv_r_discharge_(numerics::from_double<T>(p.r_discharge_ohm > 0.0 ? 1.0 / p.r_discharge_ohm : 0.0)),
        inv_r_charge_(numerics::from_double<T>(p.r_charge_ohm > 0.0 ? 1.0 / p.r_charge_ohm : 0.0)),
        max_discharge_current_A_(numerics::from_double<T>(p.max_discharge_current_A)),
        max_charge_current_A_(numerics::from_double<T>(p.max_charge_current_A)),
        min_voltage_V_(numerics::from_double<T>(p.pack_min_voltage_V())),
        max_voltage_V_(numerics::from_double<T>(p.pack_max_voltage_V())) {}

  // The resistance learnt in service (estimator::ResistanceLearner) for both directions, > 0;
  // its reciprocal once here, not per step.
  void set_resistance(T r_ohm) {
    if (!(r_ohm > T(0))) return;
    r_discharge_ohm_ = r_ohm;
    r_charge_ohm_ = r_ohm;
    inv_r_discharge_ = T(1) / r_ohm;
    inv_r_charge_ = inv_r_discharge_;
  }

  T ocv_V(T soc) const { return pack_ocv_vs_soc_(soc); }
  // SoC at which the pack rests at this open-circuit voltage (rest correction).
  T soc_at_ocv(T ocv) const { return pack_ocv_vs_soc_.inverse(ocv); }

  BatteryLimits<T> limits(T soc) const { return limits_at_ocv(ocv_V(soc)); }

  BatteryLimits<T> limits_at_ocv(T v_oc) const {
    BatteryLimits<T> lim{};
    // Discharge: I <= I_max and V_OC - R I >= V_min.
    T i_max = max_discharge_current_A_;
    lim.discharge_flags = kDischargeLimited;
    if (r_discharge_ohm_ > T(0)) {
      const T i_voltage = (v_oc - min_voltage_V_) * inv_r_discharge_;
      if (i_voltage < i_max) {
        i_max = numerics::max(i_voltage, T(0));
        lim.discharge_flags = kDischargeLimited | kVoltageLimited;
      }
      const T i_vertex = v_oc * inv_r_discharge_ * T(0.5);  // P(I) peaks here
      if (i_vertex < i_max) {
        i_max = i_vertex;
        lim.discharge_flags = kDischargeLimited | kDiscriminantLimited;
      }
    } else if (!(v_oc > min_voltage_V_)) {
      i_max = T(0);
      lim.discharge_flags = kDischargeLimited | kVoltageLimited;
    }
    lim.max_power_W = i_max * (v_oc - r_discharge_ohm_ * i_max);
    // Charge: -I <= I_chg_max and V_OC + R |I| <= V_max.
    T i_chg = max_charge_current_A_;
    lim.charge_flags = kChargeLimited;
    if (r_charge_ohm_ > T(0)) {
      const T i_voltage = (max_voltage_V_ - v_oc) * inv_r_charge_;
      if (i_voltage < i_chg) {
        i_chg = numerics::max(i_voltage, T(0));
        lim.charge_flags = kChargeLimited | kVoltageLimited;
      }
    } else if (!(v_oc < max_voltage_V_)) {
      i_chg = T(0);
      lim.charge_flags = kChargeLimited | kVoltageLimited;
    }
    lim.min_power_W = -i_chg * (v_oc + r_charge_ohm_ * i_chg);
    return lim;
  }

  // Tightens the charge side of `lim` to a charge current limit (a BMS's, measured), if it is
  // the lower one.
  void apply_charge_limit(T charge_limit_A, T v_oc, BatteryLimits<T>& lim) const {
    const T p_min = -charge_limit_A * (v_oc + r_charge_ohm_ * charge_limit_A);
    if (p_min > lim.min_power_W) {
      lim.min_power_W = p_min;
      lim.charge_flags = kChargeLimited;
    }
  }

  // The operating point for a terminal power at this SoC; P is clamped to the limits.
  BatteryOperatingPoint<T> solve(T power_W, T soc) const {
    const T v_oc = ocv_V(soc);
    return solve_at_ocv(power_W, v_oc, limits_at_ocv(v_oc));
  }

  BatteryOperatingPoint<T> solve_at_ocv(T power_W, T v_oc, const BatteryLimits<T>& lim) const {
    BatteryOperatingPoint<T> op{};
    op.flags = 0;
    T p = power_W;
    if (!(p == p)) {  // NaN: nothing trustworthy to deliver
      p = T(0);
      op.flags |= kInputInvalid;
    }
    if (p > lim.max_power_W) {
      p = lim.max_power_W;
      op.flags |= lim.discharge_flags;
    } else if (p < lim.min_power_W) {
      p = lim.min_power_W;
      op.flags |= lim.charge_flags;
    }
    const T r = p >= T(0) ? r_discharge_ohm_ : r_charge_ohm_;
    T disc = v_oc * v_oc - T(4) * p * r;
    if (disc < T(0)) {  // unreachable after the vertex clamp, kept as the last guard
      disc = T(0);
      p = v_oc * v_oc / (T(4) * r);
      op.flags |= kDiscriminantLimited;
    }
    const T denom = v_oc + numerics::sqrt(disc);
    op.current_A = denom > T(0) ? T(2) * p / denom : T(0);
    op.power_W = p;
    op.ocv_V = v_oc;
    op.voltage_V = v_oc - r * op.current_A;
    op.resistive_loss_W = op.current_A * op.current_A * r;
    return op;
  }

 private:
  static constexpr numerics::Table1D<T, kOcvTableCapacity> scaled_ocv(const VehicleParams& p) {
    auto t = p.cell_ocv_vs_soc.as<T>();
    const T n = numerics::from_double<T>(static_cast<double>(p.cells_series));
    for (std::size_t i = 0; i < t.size; ++i) t.y[i] = t.y[i] * n;
    return t;
  }

  numerics::Table1D<T, kOcvTableCapacity> pack_ocv_vs_soc_;
  T r_discharge_ohm_;
  T r_charge_ohm_;
  T inv_r_discharge_;  // reciprocals: the limits are computed every step
  T inv_r_charge_;
  T max_discharge_current_A_;
  T max_charge_current_A_;
  T min_voltage_V_;
  T max_voltage_V_;
};

}  // namespace busrange::model
