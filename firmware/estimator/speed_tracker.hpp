// SpeedTracker: what the estimator takes from the speed signal.
//  - The model's speed and acceleration at the signal's own rate, centred: the least-squares
//    slope through the last speed.accel_window samples (7: 600 ms at 100 ms) and the speed
//    of the window's middle sample, so the model runs (window - 1) / 2 samples (300 ms)
//    behind the bus with its speed and acceleration in phase. A causal low-pass lagged the
//    acceleration behind the speed by ~0.5 s and lost 9 % of the regen energy on the dyno
//    log; the regen network is trained on this same estimate (busrange extract). Held
//    between samples; the samples are placed at their frames' own times (the tick's time
//    less the frame's age); an interval over speed.accel_gap_s restarts the window, and until
//    it is full the newest speed and the slope of what there is are used.
//    0 while the signal is not usable.
//  - The speed for distance: the measured speed while the signal is usable; over a gap (the
//    signal stale) the last speed, for up to speed.bridge_max_s from the last sample (a
//    drive-mode log loses 1-8 s of speed now and then: counting none lost 3.4 % of the
//    distance). A longer gap is flagged and counts nothing beyond the bridge. The model
//    itself gets 0 over a gap (no measured speed).
#pragma once

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/signals.hpp"
#include "firmware/numerics/sample_window.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

template <typename T>
class SpeedTracker {
 public:
  static constexpr std::size_t kMaxWindow = 15;

  explicit constexpr SpeedTracker(const SpeedConfig& c)
      : window_(static_cast<std::size_t>(c.accel_window)),
        accel_gap_s_(numerics::from_double<T>(c.accel_gap_s)),
        bridge_max_s_(numerics::from_double<T>(c.bridge_max_s)) {}

  struct Gap {
    bool bridged_ended = false;  // a gap ended within the bridge this tick
    bool flagged_now = false;    // a gap passed the bridge this tick
    bool long_gap = false;       // in a gap beyond the bridge
  };

  // One tick, after the speed monitor's update. max_dt_s: the interval cap.
  Gap update(const SignalMonitor<T>& speed, T dt, T max_dt_s) {
    since_speed_s_ = numerics::min(since_speed_s_ + dt, max_dt_s);
    if (speed.accepted()) {
      // The interval between the two frames' own times: the ticks' interval corrected by each
      // frame's age when its tick took it (a frame taken late, after a stalled tick, keeps its
      // time; with tick times the slope jumped after a stall). A duplicate or a frame stamped
      // before the last one gives no interval: the window restarts.
      const T interval = since_speed_s_ + last_age_s_ - speed.age_s();
      if (!have_prev_ || interval > accel_gap_s_ || !(interval > T(0))) window_.clear();
      window_.push(speed.value(), interval > T(0) ? interval : T(0));
      last_age_s_ = speed.age_s();
      accel_ = window_.slope();
      model_speed_ = window_.full() ? window_.middle() : window_.newest();
      since_speed_s_ = T(0);
      have_prev_ = true;
      seen_ = true;
    }
    Gap g;
    if (speed.usable()) {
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
  T model_speed() const { return model_speed_; }        // for the model: 0 without a signal; centred
  T distance_speed() const { return distance_speed_; }  // for distance: bridged over short gaps

 private:
  numerics::SampleWindow<T, kMaxWindow> window_;
  T accel_gap_s_;
  T bridge_max_s_;
  T accel_ = T(0);
  T since_speed_s_ = T(0);
  T last_age_s_ = T(0);  // the last accepted frame's age when its tick took it
  bool have_prev_ = false;
  bool seen_ = false;
  bool in_gap_ = false;
  bool gap_flagged_ = false;
  T model_speed_ = T(0);
  T distance_speed_ = T(0);
};

}  // namespace busrange::estimator
