// CapacityLearner: the pack's usable capacity (its state of health) from the charge counted
// between two OCV points, each measurement weighted by its uncertainty: a scalar Kalman
// filter on the capacity, relative to nominal.
//
// OCV points (anchors): the start of a rest, and the snap at power-up after a rested key-off
// (the morning key-on after the night; the start of a depot charge when the ECU wakes for
// it, so the charge session itself is counted). Between two of them:
//   measured = dQ / dSoC,   dQ the counted charge (discharge > 0), dSoC = SoC_a - SoC_b.
// It is kept only if |dSoC| >= capacity.min_delta_soc, dQ has dSoC's sign, and it lies in
// [capacity.min, capacity.max] x nominal: a charge the ECU did not see (the pack charged
// while it was off) makes the signs differ or the ratio absurd, and the window is dropped,
// never clamped into the estimate.
//   R = (sigma_a^2 + sigma_b^2) / dSoC^2 + (drift / dQ)^2   (relative variance)
// with sigma_a, sigma_b the OCV points' SoC errors (the voltage error over the OCV slope
// there, from SocTracker) and drift the current sensor's datasheet error over the window.
//   K = P / (P + R);  C += K (measured - C);  P = (1 - K) P + capacity.ageing_sigma^2
// P starts at capacity.prior_sigma^2 (a bus of unknown age). Saved in the NV record with
// its variance and the open window.
// Partial windows (issue 11): a layover's OCV point (layover_ocv.hpp) is weaker and comes
// every lap, a few pp of SoC apart. It does not close the window: at_point() keeps the
// anchor and holds the window to it with the least variance R so far (on a discharging day,
// the longest) as pending. The pending window is committed at the end of the drive
// (commit_pending(), key-off) or before the next anchor, and its point becomes the anchor
// (with the charge counted after it). So a day with the ECU off while the bus charges still
// gives one window from the morning's key-on OCV to the last layover.
#pragma once

#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/integral.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

// An OCV point: its SoC and that SoC's standard error (soc < 0: none).
template <typename T>
struct OcvAnchor {
  T soc = T(-1);
  T sigma = T(0);
  bool valid() const { return soc >= T(0); }
};

template <typename T>
class CapacityLearner {
  using U = EstimatorUnits<T>;
  static constexpr T kScale = T(U::kSigmaScale);  // relative errors are squared x this (units.hpp)

 public:
  constexpr CapacityLearner(double nominal_As, const CapacityConfig& c, const SocConfig& s)
      : nominal_As_(in_units<T>(nominal_As, U::kCharge_As)),
        per_nominal_(nominal_As_),
        lo_(numerics::from_double<T>(c.min)),
        hi_(numerics::from_double<T>(c.max)),
        min_delta_soc_(numerics::from_double<T>(c.min_delta_soc)),
        ageing_var_(numerics::from_double<T>(c.ageing_sigma * c.ageing_sigma * U::kSigmaScale * U::kSigmaScale)),
        sensor_offset_A_(in_units<T>(s.current_sensor_offset_A, U::kCurrent_A)),
        sensor_gain_(numerics::from_double<T>(s.current_sensor_gain)),
        relative_(T(1)),
        variance_(numerics::from_double<T>(c.prior_sigma * c.prior_sigma * U::kSigmaScale * U::kSigmaScale)) {}

  // From the NV record: the capacity (clamped to its bounds), its variance and the open window.
  void restore(T capacity_As, T variance, std::int64_t charge_since_anchor_uAs, std::int64_t drift_uAs,
               OcvAnchor<T> anchor) {
    relative_ = numerics::clamp(capacity_As / nominal_As_, lo_, hi_);
    if (variance > T(0) && variance < T(U::kMaxVariance)) set_variance(variance);
    charge_.reset();
    charge_.add_counts(charge_since_anchor_uAs);
    drift_.reset();
    drift_.add_counts(drift_uAs < 0 ? 0 : drift_uAs);
    anchor_ = anchor;
  }

  // The counted current (discharge > 0), every tick once the SoC is known: exact in its
  // 0.05 A steps (numerics::CoulombCounter::measured_counts).
  void add_charge(T current_A, T dt, std::int32_t dt_us = -1) {
    charge_.add_counts(numerics::CoulombCounter<T>::measured_counts(current_A, dt, dt_us));
    drift_.add(sensor_offset_A_ + sensor_gain_ * numerics::abs(current_A), dt, dt_us);
  }

  // An OCV point. Returns true if the capacity changed (the SoC counters follow it).
  bool at_anchor(OcvAnchor<T> b) {
    bool changed = commit_pending();
    if (anchor_.valid() && b.valid()) {
      T measured = T(0);
      T r = T(0);
      if (measurement(b, charge_.counts(), drift_.counts(), measured, r)) {
        update(measured, r);
        changed = true;
      } else if (numerics::abs(anchor_.soc - b.soc) >= min_delta_soc_) {
        ++rejected_;  // a swing with the wrong sign (charge the ECU did not count), or absurd
      }
    }
    anchor_ = b;
    charge_.reset();
    drift_.reset();
    return changed;
  }

  // A partial-window point (a layover's OCV): the window to it is held as pending if it is
  // usable (as at_anchor's rules) and has less variance than the pending one; the anchor stays.
  // Without an anchor the point opens the window.
  void at_point(OcvAnchor<T> b) {
    if (!b.valid()) return;
    if (!anchor_.valid()) {
      anchor_ = b;
      charge_.reset();
      drift_.reset();
      pending_ = Pending{};
      return;
    }
    T measured = T(0);
    T r = T(0);
    if (!measurement(b, charge_.counts(), drift_.counts(), measured, r)) return;
    if (pending_.valid && !(r < pending_.r)) return;
    pending_ = Pending{charge_.counts(), drift_.counts(), b, r, true};
  }

  // The pending partial window into the estimate; its point becomes the anchor. Returns true
  // if the capacity changed.
  bool commit_pending() {
    if (!pending_.valid) return false;
    const Pending p = pending_;
    pending_ = Pending{};
    T measured = T(0);
    T r = T(0);
    if (measurement(p.point, p.charge_counts, p.drift_counts, measured, r)) update(measured, r);
    anchor_ = p.point;
    charge_.add_counts(-p.charge_counts);
    drift_.add_counts(-p.drift_counts);
    return true;
  }

  // The open window is broken (a charge while the ECU was off): the next anchor opens the next window.
  void drop_window() {
    anchor_ = OcvAnchor<T>{};
    charge_.reset();
    drift_.reset();
    pending_ = Pending{};
  }

  T capacity_As() const { return relative_ * nominal_As_; }
  T soh() const { return relative_; }
  T variance() const { return variance_; }  // relative^2 x U::kSigmaScale^2
  // Relative. Kept from one change of the variance to the next: a root and a division each tick
  // cost the M3 three hundred instructions.
  T sigma() const {
    if (!sigma_known_) {
      sigma_ = numerics::sqrt(variance_) / kScale;
      sigma_known_ = true;
    }
    return sigma_;
  }
  // The charge counted since the anchor, x nominal (discharge > 0), and its drift (same unit).
  T charge_since_anchor() const { return per_nominal_(charge_.value_cast_of(charge_.counts())); }
  std::int64_t charge_since_anchor_counts() const { return charge_.counts(); }
  std::int64_t drift_counts() const { return drift_.counts(); }
  const OcvAnchor<T>& anchor() const { return anchor_; }
  std::uint32_t updates() const { return updates_; }
  std::uint32_t rejected() const { return rejected_; }
  bool has_pending() const { return pending_.valid; }

 private:
  struct Pending {
    std::int64_t charge_counts = 0;  // counted from the anchor to the point
    std::int64_t drift_counts = 0;
    OcvAnchor<T> point{};
    T r = T(0);
    bool valid = false;
  };

  // The window from the anchor to b with `charge` counted: a usable measurement and its
  // relative variance (at_anchor's rules, without counting a refusal).
  bool measurement(OcvAnchor<T> b, std::int64_t charge, std::int64_t drift_counts, T& measured, T& r) const {
    const T dsoc = anchor_.soc - b.soc;
    const T dq = charge_.value_cast_of(charge) / nominal_As_;
    const T drift = drift_.value_of(drift_counts) / nominal_As_;
    if (!(numerics::abs(dsoc) >= min_delta_soc_) || (dsoc > T(0)) != (dq > T(0)) || !(numerics::abs(dq) > T(0))) {
      return false;
    }
    measured = dq / dsoc;
    if (!(measured >= lo_ && measured <= hi_)) return false;
    const T sa = anchor_.sigma * kScale;
    const T sb = b.sigma * kScale;
    const T sd = drift * kScale;
    r = (sa * sa + sb * sb) / (dsoc * dsoc) + (sd * sd) / (dq * dq);
    return true;
  }

  void update(T measured, T r) {
    const T k = variance_ / (variance_ + r);
    relative_ = numerics::clamp(relative_ + k * (measured - relative_), lo_, hi_);
    set_variance((T(1) - k) * variance_ + ageing_var_);
    ++updates_;
  }

  void set_variance(T v) {
    variance_ = v;
    sigma_known_ = false;
  }

  T nominal_As_;
  numerics::Divisor<T> per_nominal_;  // x / nominal_As_
  T lo_;
  T hi_;
  T min_delta_soc_;
  T ageing_var_;
  T sensor_offset_A_;
  T sensor_gain_;
  T relative_;   // capacity / nominal
  T variance_;   // of relative_ (set_variance)
  mutable T sigma_ = T(0);  // sigma(), while sigma_known_
  mutable bool sigma_known_ = false;
  // uA s, read in the capacity's unit: since the anchor; the sensor's error bound, same window.
  Integral<T> charge_{numerics::CoulombCounter<T>::kUnit_As, U::kCurrent_A, U::kCharge_As};
  Integral<T> drift_{numerics::CoulombCounter<T>::kUnit_As, U::kCurrent_A, U::kCharge_As};
  OcvAnchor<T> anchor_{};
  Pending pending_{};
  std::uint32_t updates_ = 0;
  std::uint32_t rejected_ = 0;
};

}  // namespace busrange::estimator
