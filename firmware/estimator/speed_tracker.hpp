// SpeedTracker: what the estimator takes from the speed signal.
//  - Acceleration at the signal's own rate: on each accepted sample a_raw = dv / (its
//    interval), low-passed to first order (speed.accel_tau_s); held between samples, so the
//    10 ms model never sees a differentiated step. 0 while the signal is not usable.
//  - The speed for distance: the measured speed while the signal is usable; over a gap (the
//    signal stale) the last speed, for up to speed.bridge_max_s from the last sample (a
//    drive-mode log loses 1-8 s of speed now and then: counting none lost 3.4 % of the
//    distance). A longer gap is flagged and counts nothing beyond the bridge. The model
//    itself gets 0 over a gap (no measured speed).
#pragma once

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/signals.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

template <typename T>
class SpeedTracker {
 public:
  explicit SpeedTracker(const SpeedConfig& c)
      : accel_tau_s_(numerics::from_double<T>(c.accel_tau_s)), bridge_max_s_(numerics::from_double<T>(c.bridge_max_s)) {}

  struct Gap {
    bool bridged_ended = false;  // a gap ended within the bridge this tick
    bool flagged_now = false;    // a gap passed the bridge this tick
    bool long_gap = false;       // in a gap beyond the bridge
  };

  // One tick, after the speed monitor's update. max_dt_s: the interval cap.
  Gap update(const SignalMonitor<T>& speed, T dt, T max_dt_s) {
    since_speed_s_ = numerics::min(since_speed_s_ + dt, max_dt_s);
    if (speed.accepted()) {
      if (have_prev_ && since_speed_s_ > T(0)) {
        const T raw = (speed.value() - prev_) / since_speed_s_;
        const T alpha = since_speed_s_ / (accel_tau_s_ + since_speed_s_);
        accel_ += alpha * (raw - accel_);
      }
      prev_ = speed.value();
      since_speed_s_ = T(0);
      have_prev_ = true;
      seen_ = true;
    }
    Gap g;
    if (speed.usable()) {
      model_speed_ = speed.value();
      distance_speed_ = speed.value();
      if (in_gap_ && !gap_flagged_) g.bridged_ended = true;
      in_gap_ = false;
      gap_flagged_ = false;
      return g;
    }
    accel_ = T(0);
    have_prev_ = false;
    model_speed_ = T(0);
    in_gap_ = in_gap_ || seen_;  // never received is not a gap (nothing to bridge from)
    if (seen_ && speed.age_s() <= bridge_max_s_) {
      distance_speed_ = speed.value();  // the last accepted speed
    } else {
      distance_speed_ = T(0);
      if (in_gap_ && !gap_flagged_) {
        gap_flagged_ = true;
        g.flagged_now = true;
      }
      g.long_gap = in_gap_;
    }
    return g;
  }
  T accel() const { return accel_; }
  T model_speed() const { return model_speed_; }        // for the model: 0 without a signal
  T distance_speed() const { return distance_speed_; }  // for distance: bridged over short gaps

 private:
  T accel_tau_s_;
  T bridge_max_s_;
  T accel_ = T(0);
  T prev_ = T(0);
  T since_speed_s_ = T(0);
  bool have_prev_ = false;
  bool seen_ = false;
  bool in_gap_ = false;
  bool gap_flagged_ = false;
  T model_speed_ = T(0);
  T distance_speed_ = T(0);
};

}  // namespace busrange::estimator
