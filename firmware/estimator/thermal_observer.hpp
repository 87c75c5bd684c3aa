// ThermalObserver: the battery heater, from the pack temperature and the BMS's datasheet
// rule ([thermal]: heater_W = 0 means no heater). The heater draws from the aux inverter,
// so the window's aux energy would carry it into the prediction for the whole range
// although it stops when the pack is warm. The observer mirrors the BMS rule: latched below
// heater_on_C + heater_temp_tol_C (the sensor's accuracy: a reading a little high must not
// hide a heater that switched on), released above heater_off_C; the heater is taken as on
// while latched and the pack temperature rises (the slope over a 30 min ring of 16 samples,
// one every temp_sample_s) by at least heater_min_rise_C_h (assumed rising until the ring
// is full). It also keeps the heater cycle's slopes: the steepest heating slope of each
// phase (and the previous phase's), and the cooling slope once a phase has been seen and
// the pack falls below heater_off_C again (at least heater_min_fall_C_h).
// What the heater will still cost is the range predictor's (range_predictor.hpp).
#pragma once

#include <array>
#include <cstddef>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/estimator/signals.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

inline constexpr std::size_t kTempRing = 16;  // temperature samples for the heater's slope

// The observer's state, as the range predictor reads it.
template <typename T>
struct HeaterState {
  bool on = false;
  T temp_C = T(0);         // the last usable pack temperature
  T slope_C_s = T(0);      // over the ring, 0 until it is full
  T rise_C_s = T(0);       // the steepest heating slope of the present (or last) phase
  T rise_prev_C_s = T(0);  // that of the phase before (0: none)
  T fall_C_s = T(0);       // the last cooling slope after a phase (0: none seen)
};

template <typename T>
class ThermalObserver {
  using U = EstimatorUnits<T>;

 public:
  explicit constexpr ThermalObserver(const ThermalConfig& c)
      : enabled_(c.heater_W > 0.0),
        latch_below_C_(numerics::from_double<T>(c.heater_on_C + c.heater_temp_tol_C)),
        off_C_(numerics::from_double<T>(c.heater_off_C)),
        min_rise_C_s_(numerics::from_double<T>(c.heater_min_rise_C_h / 3600.0 * U::kTime_s)),
        min_fall_C_s_(numerics::from_double<T>(c.heater_min_fall_C_h / 3600.0 * U::kTime_s)),
        sample_s_(numerics::from_double<T>(c.temp_sample_s)),
        inv_ring_span_s_(numerics::from_double<T>(U::kTime_s / (static_cast<double>(kTempRing - 1) * c.temp_sample_s))) {}

  void update(const SignalMonitor<T>& temp, T dt) {
    if (!enabled_) {
      s_.on = false;
      return;
    }
    if (!temp.usable()) return;  // a gap holds the state (drive-mode gaps are seconds)
    const T t = temp.value();
    s_.temp_C = t;
    since_s_ = numerics::min(since_s_ + dt, T(U::kMaxAge_s));
    if (count_ == 0 || since_s_ >= sample_s_) {
      ring_[head_] = t;
      head_ = (head_ + 1) % kTempRing;
      if (count_ < kTempRing) ++count_;
      since_s_ = count_ == 1 || since_s_ >= T(2) * sample_s_ ? T(0) : since_s_ - sample_s_;
    }
    s_.slope_C_s = T(0);
    if (count_ == kTempRing) {
      const T newest = ring_[(head_ + kTempRing - 1) % kTempRing];
      const T oldest = ring_[head_];
      s_.slope_C_s = (newest - oldest) * inv_ring_span_s_;
    }
    if (t < latch_below_C_) latched_ = true;
    if (t > off_C_) latched_ = false;
    const bool rising = count_ < kTempRing || s_.slope_C_s >= min_rise_C_s_;
    s_.on = latched_ && rising;
    // A phase's heating slope is its steepest ring slope: the ring starts it half cooling.
    if (s_.on && !was_on_) {
      if (s_.rise_C_s > T(0)) s_.rise_prev_C_s = s_.rise_C_s;
      s_.rise_C_s = T(0);
    }
    was_on_ = s_.on;
    if (count_ == kTempRing) {
      if (s_.on) s_.rise_C_s = numerics::max(s_.rise_C_s, s_.slope_C_s);
      if (!s_.on && s_.rise_C_s > T(0) && t < off_C_ && -s_.slope_C_s >= min_fall_C_s_) s_.fall_C_s = -s_.slope_C_s;
    }
  }

  const HeaterState<T>& state() const { return s_; }
  bool heater_on() const { return s_.on; }

 private:
  bool enabled_;
  T latch_below_C_;
  T off_C_;
  T min_rise_C_s_;
  T min_fall_C_s_;
  T sample_s_;
  T inv_ring_span_s_;
  std::array<T, kTempRing> ring_{};
  std::size_t head_ = 0;   // next slot
  std::size_t count_ = 0;
  T since_s_ = T(0);
  bool latched_ = false;   // the BMS rule (below heater_on_C + tol, until above heater_off_C)
  bool was_on_ = false;
  HeaterState<T> s_{};
};

}  // namespace busrange::estimator
