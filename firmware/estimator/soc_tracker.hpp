// SocTracker: the state of charge.
//  - Coulomb count: the counted current in an integer counter (numerics::CoulombCounter);
//    the model's current in a second one from the same start (soc_model).
//  - Rest blend: rested = |I| < rest.current_A for rest.time_s with measured I and V; then the
//    SoC is pulled towards OCV^-1(V + R0 I) by a first-order blend (rest.ocv_blend_tau_s): a
//    tick moves at most dt/(tau+dt) of the error. The OCV table is one 25 degC curve: not used
//    with a measured pack temperature outside [rest.min_temp_C, rest.max_temp_C].
//  - Power-up: from the NV record; after a rested key-off (>= rest.time_s), the first tick
//    with |I| < soc.power_up_current_A is an OCV point (the pack meter's if one comes within
//    soc.init_refine_s; until it the SoC is not shown). The record's count and the OCV are
//    blended by their variances (the count's: the sensor drift and the capacity's error over
//    the SoC counted since the last OCV point; the OCV's: the voltage error over the OCV
//    slope, soc.ocv_sigma_V): on the flat top of the OCV curve a good count is kept, after
//    a long count the OCV wins. An OCV more than 3 sigma from the count says the pack was
//    charged (or drained) while the ECU was off: the OCV is taken and the count reported
//    broken (the capacity learner drops its window). No record: the first measured voltage
//    sets the SoC (an OCV point if the pack meter's, |I| < soc.power_up_current_A); one from the link
//    voltage is set again from the first pack-meter sample within soc.init_refine_s while
//    |I| stays below soc.init_refine_current_A.
//  - Stated uncertainty: soc.uncertainty_ocv + the current sensor's datasheet drift since
//    the last OCV point (offset + gain x |I|, integrated, / capacity; and soc.off_current_A
//    over the time off, never counted), forgotten by the blend.
// Each OCV point (rest start, power-up snap, a first pack-meter voltage at rest) is
// returned as an anchor for the capacity learner, with its own SoC error; set_capacity()
// rescales the counters when the capacity changes.
#pragma once

#include <cstdint>

#include "firmware/estimator/capacity_learner.hpp"
#include "firmware/estimator/config.hpp"
#include "firmware/estimator/integral.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/count_scale.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/lookup_table.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {

// What the tracker sees in one tick (the estimator picks the sources).
template <typename T>
struct SocMeasurement {
  T current_A = T(0);            // the counted current (battery sensor, inverters or model)
  bool current_measured = false; // a sensor's, not the model's
  T ocv_voltage_V = T(0);        // the pack meter's where usable, else the link voltage
  bool ocv_voltage_measured = false;
  bool pack_meter_usable = false;
  bool pack_meter_accepted = false;  // a pack-meter sample arrived this tick
  T pack_meter_V = T(0);
  bool temp_ok = true;           // no pack temperature, or inside the OCV table's range
  T temp_offset_K = T(0);        // |pack temperature - 25 degC| (the table's); 10 K if unknown
};

template <typename T>
class SocTracker {
  using U = EstimatorUnits<T>;
  static constexpr T kOneVolt = T(1.0 / U::kVoltage_V);

 public:
  using PackOcv = numerics::Table1D<T, kOcvTableCapacity>;

  constexpr SocTracker(const VehicleParams& p, const SocConfig& s, const RestConfig& r, const PackOcv& pack_ocv)
      : pack_ocv_(pack_ocv),
        r0_ohm_(in_units<T>(p.r_discharge_ohm, U::kResistance_ohm)),
        capacity_As_(in_units<T>(p.capacity_As(), U::kCharge_As)),
        per_capacity_(capacity_As_),
        power_up_current_A_(in_units<T>(s.power_up_current_A, U::kCurrent_A)),
        init_refine_s_(numerics::from_double<T>(s.init_refine_s)),
        init_refine_current_A_(in_units<T>(s.init_refine_current_A, U::kCurrent_A)),
        uncertainty_ocv_(numerics::from_double<T>(s.uncertainty_ocv)),
        ocv_sigma_V_(in_units<T>(s.ocv_sigma_V, U::kVoltage_V)),
        link_ocv_sigma_V_(in_units<T>(s.link_ocv_sigma_V, U::kVoltage_V)),
        off_current_A_(in_units<T>(s.off_current_A, U::kCurrent_A)),
        ocv_temp_V_per_K_(in_units<T>(s.ocv_temp_sigma_V_per_K, U::kVoltage_V)),
        sensor_offset_A_(in_units<T>(s.current_sensor_offset_A, U::kCurrent_A)),
        sensor_gain_(numerics::from_double<T>(s.current_sensor_gain)),
        rest_current_A_(in_units<T>(r.current_A, U::kCurrent_A)),
        rest_time_s_(numerics::from_double<T>(r.time_s)),
        rest_time_us_(static_cast<std::int64_t>(r.time_s * 1e6 + 0.5)),
        blend_tau_s_(numerics::from_double<T>(r.ocv_blend_tau_s)),
        soc_(p.capacity_As(), s.initial_soc),
        model_(p.capacity_As(), s.initial_soc) {}

  // Power-up from the NV record (soc in [0, 1], the error of its last OCV point, its drift
  // bound in uAs since) after `off_time_s` off.
  // off_time_us: the same off time in whole microseconds if known (< 0: not). Fixed takes it:
  // Q14.18's 8,192 s do not hold a night.
  void restore(T soc, T point_sigma, std::int64_t drift_uAs, T capacity_As, T off_time_s, std::int64_t off_time_us = -1) {
    point_sigma_ = point_sigma;
    capacity_As_ = capacity_As;
    per_capacity_ = numerics::Divisor<T>(capacity_As);
    soc_ = numerics::CoulombCounter<T>::from_scalar(capacity_As, soc);
    model_ = soc_;
    known_ = true;
    drift_As_.reset();
    drift_As_.add_counts(drift_uAs > 0 ? drift_uAs : 0);
    if constexpr (std::is_floating_point_v<T>) {
      static_cast<void>(off_time_us);
      // One step, held at 2e9 counts (2,000 A s) as every step is: a night at 0.5 A is 14,400 A s
      // (found, not fixed: docs/numerics.md).
      drift_As_.add(off_current_A_, off_time_s > T(0) && off_time_s < T(1.0e8f) ? off_time_s : T(0));
      power_up_snap_ = off_time_s >= rest_time_s_;
    } else if (off_time_us >= 0) {
      // The float's rule in integers: off current x us, held at 2e9 counts likewise.
      const std::int32_t raw = off_current_A_.raw();
      const std::uint64_t per_us = raw > 0 && raw < 42949672 ? static_cast<std::uint64_t>(raw) * 100u : 0u;  // uA s x 2^F / us
      const std::uint64_t us = off_time_us < 100'000'000'000'000 ? static_cast<std::uint64_t>(off_time_us) : 0u;  // < 3.2 years
      drift_As_.add_counts(static_cast<std::int64_t>(
          per_us == 0 ? 0u : numerics::count_scale_detail::mul_shift(us, static_cast<std::uint32_t>(per_us), T::kFractionBits, 2000000000u)));
      power_up_snap_ = off_time_us >= rest_time_us_;
    } else {
      drift_As_.add(off_current_A_, off_time_s > T(0) && off_time_s < T(U::kMaxAge_s) ? off_time_s : T(0));
      power_up_snap_ = off_time_s >= rest_time_s_;
    }
    since_power_up_s_ = T(0);
  }

  // The SoC error (1 sigma) of an OCV point at `soc` measured at `current_A`, dT_K from the
  // table's 25 degC: the voltage error, R0 x I (R0 itself as its error: an aged pack's R0 is up
  // to twice the datasheet's, a learnt one follows the temperature with a lag) and the OCV's
  // unknown temperature coefficient x dT, over the OCV slope.
  T ocv_sigma(T soc, bool pack_meter, T current_A = T(0), T dT_K = T(0)) const {
    constexpr T kHalf = T(0.025f);
    const T a = numerics::clamp(soc - kHalf, T(0), T(1));
    const T b = numerics::clamp(soc + kHalf, T(0), T(1));
    const T slope_V = b > a ? (pack_ocv_(b) - pack_ocv_(a)) / (b - a) : T(0);  // V per unit SoC
    const T sigma_V = pack_meter ? ocv_sigma_V_ : link_ocv_sigma_V_;
    const T r_V = r0_ohm_ * current_A;
    const T t_V = ocv_temp_V_per_K_ * dT_K;
    return numerics::sqrt(sigma_V * sigma_V + r_V * r_V + t_V * t_V) / numerics::max(slope_V, kOneVolt);
  }

  // The SoC from OCV of V + R0 I (the table's inverse).
  T ocv_soc(T voltage_V, T current_A) const { return pack_ocv_.inverse(voltage_V + r0_ohm_ * current_A); }

  // Counting, each tick: the first measured voltage, its refinement, the Coulomb count and
  // the drift; the model's own count.
  // Returns the OCV point of a first pack-meter voltage at rest (set at once, or the
  // refinement of one from the link voltage), else an invalid anchor.
  // dt_us: the tick in whole microseconds (Integral::add; < 0: from dt).
  OcvAnchor<T> count(const SocMeasurement<T>& m, T model_current_A, T dt, std::int32_t dt_us = -1) {
    OcvAnchor<T> anchor{};
    const bool at_rest = numerics::abs(m.current_A) < power_up_current_A_ && m.temp_ok;
    if (!known_ && m.ocv_voltage_measured && m.current_measured) {
      const T soc_ocv = ocv_soc(m.ocv_voltage_V, m.current_A);
      const T sigma = ocv_sigma(soc_ocv, m.pack_meter_usable, m.current_A, m.temp_offset_K);
      set_from_ocv(soc_ocv, m.pack_meter_usable, sigma);
      known_ = true;
      if (m.pack_meter_usable && at_rest) anchor = {soc_ocv, sigma};
    } else if (refine_pending_) {
      since_init_s_ += dt;
      if (!(since_init_s_ <= init_refine_s_) || !(numerics::abs(m.current_A) < init_refine_current_A_)) {
        refine_pending_ = false;
      } else if (m.pack_meter_accepted && m.current_measured) {
        const T soc_ocv = ocv_soc(m.pack_meter_V, m.current_A);
        const T sigma = ocv_sigma(soc_ocv, true, m.current_A, m.temp_offset_K);
        set_from_ocv(soc_ocv, true, sigma);
        if (at_rest) anchor = {soc_ocv, sigma};
      }
    }
    if (known_) {
      static_cast<void>(soc_.add_measured(m.current_A, dt, dt_us));  // exact; clamped at 0 and 1: nothing to report
      drift_As_.add(sensor_offset_A_ + sensor_gain_ * numerics::abs(m.current_A), dt, dt_us);
    }
    static_cast<void>(model_.add(model_current_A, dt, dt_us));  // clamped at 0 and 1 likewise
    return anchor;
  }

  struct RestResult {
    OcvAnchor<T> anchor;        // an OCV point for the capacity learner, if any
    bool count_broken = false;  // the power-up OCV contradicts the count: charge not seen
  };

  // The rest correction, each tick after count(). count_sigma: the count's SoC error now
  // (1 sigma; the estimator's, with the capacity's share).
  RestResult rest(const SocMeasurement<T>& m, T dt, T count_sigma) {
    correcting_ = false;
    RestResult r;
    if (!m.current_measured || !m.ocv_voltage_measured) {
      rest_s_ = T(0);
      resting_ = false;
      return r;
    }
    const T abs_i = numerics::abs(m.current_A);
    // The OCV point of this measurement, computed only where it is used (a power-up snap, a
    // rest): under way it is not, and its two table lookups and a sqrt were a tenth of a tick.
    const auto ocv_point = [&]() -> OcvAnchor<T> {
      const T soc_ocv = ocv_soc(m.ocv_voltage_V, m.current_A);
      return {soc_ocv, ocv_sigma(soc_ocv, m.pack_meter_usable, m.current_A, m.temp_offset_K)};
    };
    since_power_up_s_ = numerics::min(since_power_up_s_ + dt, T(U::kMaxAge_s));
    // The first measurement after a rested key-off (the pack meter's, if it comes within
    // soc.init_refine_s): count and OCV by their variances. A bus already drawing more than
    // soc.power_up_current_A gives no OCV point: the record's count goes on.
    if (power_up_snap_ && !(abs_i < power_up_current_A_ && m.temp_ok)) power_up_snap_ = false;
    if (power_up_snap_ && (m.pack_meter_usable || !(since_power_up_s_ <= init_refine_s_))) {
      power_up_snap_ = false;
      const OcvAnchor<T> p = ocv_point();
      const T soc_ocv = p.soc;
      const T sigma_ocv = p.sigma;
      // In U::kSigmaScale (1 for a float): the variances of 0.2 pp errors stay resolved in fixed point.
      constexpr T kScale = T(U::kSigmaScale);
      const T d = (soc_ocv - soc_.soc()) * kScale;
      const T c_s = count_sigma * kScale;
      const T o_s = sigma_ocv * kScale;
      const T var_c = c_s * c_s;
      const T var_o = o_s * o_s;
      // Fixed compares |d| and multiplies sigmas, not their squares: a 95 pp jump (a depot charge
      // with the ECU off) is 9,025 pp^2, beyond the format.
      bool broken = false;
      T blended_sigma = T(0);
      if constexpr (std::is_floating_point_v<T>) {
        broken = d * d > T(9) * (var_c + var_o);
        if (!broken) blended_sigma = numerics::sqrt(var_c * var_o / (var_c + var_o)) / kScale;
      } else {
        const T root = numerics::sqrt(var_c + var_o);
        broken = numerics::abs(d) > T(3) * root;
        if (!broken) blended_sigma = root > T(0) ? c_s * o_s / root / kScale : T(0);
      }
      if (broken) {
        set_from_ocv(soc_ocv, m.pack_meter_usable, sigma_ocv);
        r.count_broken = true;
      } else {
        set_from_ocv(soc_.soc() + var_c / (var_c + var_o) * d / kScale, m.pack_meter_usable, blended_sigma);
      }
      r.anchor = {soc_ocv, sigma_ocv};
      correcting_ = true;
    }
    if (!(abs_i < rest_current_A_)) {
      rest_s_ = T(0);
      resting_ = false;
      return r;
    }
    rest_s_ = numerics::min(rest_s_ + dt, T(U::kMaxAge_s));
    if (!rested() || !m.temp_ok) return r;
    const OcvAnchor<T> p = ocv_point();
    const T soc_ocv = p.soc;
    const T sigma_ocv = p.sigma;
    if (!resting_) {
      resting_ = true;
      r.anchor = {soc_ocv, sigma_ocv};
    }
    const T alpha = dt / (blend_tau_s_ + dt);
    soc_.blend_towards(soc_ocv, alpha);
    // The sigma's step in U::kSigmaScale (pp for Fixed: alpha x 0.5 pp as a fraction is below a raw step).
    constexpr T kScale = T(U::kSigmaScale);
    point_sigma_ += alpha * ((sigma_ocv - point_sigma_) * kScale) / kScale;
    // The blend forgets the drift at its own rate.
    drift_As_.add_counts(-numerics::scale_count(drift_As_.counts(), alpha));
    correcting_ = true;
    return r;
  }

  // R0 learnt in service (ResistanceLearner): V + R0 I, and R0 x I in an OCV point's error.
  void set_resistance(T r0_ohm) { r0_ohm_ = r0_ohm; }
  T r0_ohm() const { return r0_ohm_; }

  // The capacity changed (capacity learner): the counters keep their SoC.
  void set_capacity(T capacity_As) {
    capacity_As_ = capacity_As;
    per_capacity_ = numerics::Divisor<T>(capacity_As);
    soc_ = numerics::CoulombCounter<T>::from_scalar(capacity_As, soc_.soc());
    model_ = numerics::CoulombCounter<T>::from_scalar(capacity_As, model_.soc());
  }

  bool known() const { return known_; }
  // After a rested key-off, until the OCV point (at most soc.init_refine_s): the record's
  // SoC may be far off (a charge while the ECU was off), so it is not shown.
  bool snap_pending() const { return power_up_snap_; }
  T soc() const { return soc_.soc(); }
  T soc_model() const { return model_.soc(); }
  T uncertainty() const { return uncertainty_ocv_ + per_capacity_(drift_As_.value()); }
  // The current sensor's drift bound since the last OCV point (SoC fraction, and uAs).
  T drift() const { return per_capacity_(drift_As_.value()); }
  // The SoC error (1 sigma) of the last OCV point (or of the blend at a snap).
  T point_sigma() const { return point_sigma_; }
  std::int64_t drift_counts() const { return drift_As_.counts(); }
  bool rested() const { return rest_s_ >= rest_time_s_; }
  bool correcting() const { return correcting_; }

 private:
  void set_from_ocv(T soc_ocv, bool precise, T sigma) {
    point_sigma_ = sigma;
    soc_.set_soc_scalar(soc_ocv);
    model_.set_soc_scalar(soc_ocv);
    drift_As_.reset();
    refine_pending_ = !precise;
    since_init_s_ = T(0);
  }

  PackOcv pack_ocv_;
  T r0_ohm_;
  T capacity_As_;
  numerics::Divisor<T> per_capacity_;  // x / capacity_As_ (the drift's SoC every tick)
  T power_up_current_A_;
  T init_refine_s_;
  T init_refine_current_A_;
  T uncertainty_ocv_;
  T ocv_sigma_V_;
  T link_ocv_sigma_V_;
  T off_current_A_;
  T ocv_temp_V_per_K_;
  T sensor_offset_A_;
  T sensor_gain_;
  T rest_current_A_;
  T rest_time_s_;
  std::int64_t rest_time_us_;
  T blend_tau_s_;
  numerics::CoulombCounter<T> soc_;
  numerics::CoulombCounter<T> model_;
  bool known_ = false;  // false: the first voltage sets it
  bool power_up_snap_ = false;
  bool refine_pending_ = false;
  T since_init_s_ = T(0);
  T since_power_up_s_ = T(0);
  T point_sigma_ = T(0.05f);  // nothing known yet: 5 pp
  // Current-sensor drift since the OCV: uA s, from current x s, read in the capacity's unit.
  Integral<T> drift_As_{numerics::CoulombCounter<T>::kUnit_As, U::kCurrent_A, U::kCharge_As};
  T rest_s_ = T(0);
  bool resting_ = false;
  bool correcting_ = false;
};

}  // namespace busrange::estimator
