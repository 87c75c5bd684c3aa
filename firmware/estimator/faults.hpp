// Fault handling: the per-signal checks (SignalMonitor, signals.hpp) of every input, the
// tick's own faults (time going backwards, overrun, current fallback, NV record), their
// bits and counters, and sanitize(): the last line before the outputs leave.
//
// sanitize() clamps every output into a finite, plausible range, so nothing non-finite or
// absurd reaches the bus. A NaN or inf it catches is a fault, not a value: it is counted
// (FaultCounters::non_finite, Est_Diag) and flagged (kFaultNonFinite), and a caught range
// is marked invalid (range_valid: Est_Range sends NotAvailable, not a valid 0 km). Tests
// check the estimator's values before sanitize (Estimator::raw_outputs()), so that a test of
// band order or finiteness is not answered by the clamp.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/estimator_io.hpp"
#include "firmware/estimator/signals.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

// Faults beyond the per-signal bits (fault_bit(signal, fault), bits 0..23).
enum EstimatorFault : std::uint32_t {
  kFaultTimeBackwards = 1u << 24,    // the tick time went back or jumped ahead (a gap, kMaxTimeGap_s)
  kFaultOverrun = 1u << 25,          // set by the task (note_overrun)
  kFaultCurrentFallback = 1u << 26,  // battery current lost: inverters or model in use
  kFaultNvInvalid = 1u << 27,        // the stored record was unusable (set by restore)
  kFaultNonFinite = 1u << 28,        // sanitize() caught a NaN or inf output this tick
  kFaultSpeedGap = 1u << 29,         // the speed signal is gone for longer than the bridge
  kFaultFramesLost = 1u << 30,       // received frames lost: a full receive queue or over the tick's budget (the task)
};

struct FaultCounters {
  std::array<std::array<std::uint32_t, kSignalFaultCount>, kSignalCount> signal{};
  std::uint32_t time_backwards = 0;
  std::uint32_t time_gaps = 0;           // ticks more than kMaxTimeGap_s after the last (kFaultTimeBackwards)
  std::uint32_t overrun = 0;
  std::uint32_t current_fallback = 0;    // times the source left the battery current
  std::uint32_t non_finite = 0;          // NaN/inf outputs caught by sanitize()
  std::uint32_t speed_gaps_bridged = 0;  // speed gaps ended within speed.bridge_max_s
  std::uint32_t speed_gaps_flagged = 0;  // speed gaps longer than that (distance not counted)
  std::uint32_t frames_lost = 0;         // received frames lost (note_frames_lost), saturating
};

template <typename T>
class FaultHandler {
 public:
  static constexpr double kMaxDt_s = 1.0;  // a longer gap is not integrated beyond this
  // A tick more than this after the last is a gap in time (a replayed log's gap, a clock
  // jump), not a late tick: counted (time_gaps) and flagged as a timing fault
  // (kFaultTimeBackwards, the Est_Status FaultTimeBackwards bit). The replay loop jumps over
  // such a gap to the log's next frame (hal::ReplayOptions::max_gap_us, the same 60 s).
  static constexpr double kMaxTimeGap_s = 60.0;

  explicit constexpr FaultHandler(const FaultConfig& c) {
    for (std::size_t i = 0; i < kSignalCount; ++i) {
      monitors_[i] = SignalMonitor<T>(c.signals[i], signal_unit<T>(static_cast<Signal>(i)));
    }
  }

  // Starts a tick: dt (< 0 or NaN is time going backwards: 0 is integrated; more than
  // kMaxTimeGap_s is a gap; capped at kMaxDt_s) and every signal's checks. Returns the dt to integrate.
  T begin_tick(const EstimatorInputs<T>& in, T dt_s) {
    faults_ = sticky_;
    T dt = dt_s;
    if (!(dt >= T(0))) {  // also NaN
      ++counters_.time_backwards;
      faults_ |= kFaultTimeBackwards;
      dt = T(0);
    } else if (dt > T(kMaxTimeGap_s)) {
      ++counters_.time_gaps;
      faults_ |= kFaultTimeBackwards;
    }
    dt = numerics::min(dt, T(kMaxDt_s));
    if (overrun_pending_) {
      faults_ |= kFaultOverrun;
      overrun_pending_ = false;
    }
    if (frames_lost_pending_) {
      faults_ |= kFaultFramesLost;
      frames_lost_pending_ = false;
    }
    for (std::size_t i = 0; i < kSignalCount; ++i) {
      SignalMonitor<T>& m = monitors_[i];
      m.update(in.signals[i], dt);
      const auto s = static_cast<Signal>(i);
      if (m.stale()) faults_ |= fault_bit(s, SignalFault::kStale);
      if (m.range_fault()) faults_ |= fault_bit(s, SignalFault::kRange);
      if (m.jump_fault()) faults_ |= fault_bit(s, SignalFault::kJump);
    }
    return dt;
  }

  // The current source chosen this tick: leaving the battery current is a fault.
  void note_source(CurrentSource s) {
    const bool fallback = s != CurrentSource::kBattery;
    if (fallback) {
      faults_ |= kFaultCurrentFallback;
      if (!on_fallback_) ++counters_.current_fallback;
    }
    on_fallback_ = fallback;
  }
  void note_overrun() {
    ++counters_.overrun;
    overrun_pending_ = true;
  }
  // n received frames were lost before the estimator saw them (the task counts them): the
  // inputs carry no alive counter, so only the bus or the task can tell. Flags the next tick.
  void note_frames_lost(std::uint32_t n) {
    if (n == 0) return;
    counters_.frames_lost = n > 0xFFFFFFFFu - counters_.frames_lost ? 0xFFFFFFFFu : counters_.frames_lost + n;
    frames_lost_pending_ = true;
  }
  void note_nv_invalid() { sticky_ |= kFaultNvInvalid; }
  void note_speed_gap(bool flagged_now, bool bridged_ended, bool in_long_gap) {
    if (bridged_ended) ++counters_.speed_gaps_bridged;
    if (flagged_now) ++counters_.speed_gaps_flagged;
    if (in_long_gap) faults_ |= kFaultSpeedGap;
  }
  // n NaN/inf outputs were caught this tick; `held`: a held output caught earlier is still
  // out (flagged again, not counted again).
  void note_non_finite(std::uint32_t n, bool held = false) {
    counters_.non_finite += n;
    if (n != 0 || held) faults_ |= kFaultNonFinite;
  }

  const SignalMonitor<T>& monitor(Signal s) const { return monitors_[index(s)]; }
  std::uint32_t faults() const { return faults_; }
  // The monitors' counts are copied in when the counters are read (a few times a second),
  // not every tick.
  const FaultCounters& counters() const {
    for (std::size_t i = 0; i < kSignalCount; ++i) {
      for (std::size_t f = 0; f < kSignalFaultCount; ++f) {
        counters_.signal[i][f] = monitors_[i].count(static_cast<SignalFault>(f));
      }
    }
    return counters_;
  }

 private:
  std::array<SignalMonitor<T>, kSignalCount> monitors_{};
  mutable FaultCounters counters_{};  // signal[][]: copied from the monitors by counters()
  std::uint32_t faults_ = 0;
  std::uint32_t sticky_ = 0;
  bool overrun_pending_ = false;
  bool frames_lost_pending_ = false;
  bool on_fallback_ = false;
};

namespace detail {
// Clamps v into [lo, hi]; a NaN or inf is counted in `caught` and becomes `lo`.
// Inlined: sanitize() runs it on every output every tick, and the call cost more than the check.
template <typename T>
[[gnu::always_inline]] constexpr T checked(T v, T lo, T hi, std::uint32_t& caught) {
  if (!(v - v == T(0))) {  // NaN and +-inf (inf - inf is NaN)
    ++caught;
    return lo;
  }
  return numerics::clamp(v, lo, hi);
}
}  // namespace detail

// The last line: every output into a finite, plausible range, the band around the range.
// OutputGuard::pass(raw, out, range_fresh) writes the parts' outputs `raw` into `out`, each
// value checked (detail::checked); the range group (the range, its band, its rates and
// energies: what RangePredictor gives, held between predictions) only when `range_fresh`,
// else `out` keeps the values checked when it was predicted. Returns how many NaN/inf values
// it caught; a caught range makes range_valid false until the next prediction.
template <typename T>
class OutputGuard {
 public:
  std::uint32_t pass(const EstimatorOutputs<T>& raw, EstimatorOutputs<T>& out, bool range_fresh) {
    using detail::checked;
    std::uint32_t n = 0;
    out.soc = checked(raw.soc, T(0), T(1), n);
    out.soc_valid = raw.soc_valid;
    out.soc_model = checked(raw.soc_model, T(0), T(1), n);
    out.capacity_Ah = checked(raw.capacity_Ah, T(0), capped<T>(10000.0f), n);
    out.soh = checked(raw.soh, T(0), T(2), n);
    out.soc_uncertainty = checked(raw.soc_uncertainty, T(0), T(1), n);
    out.resting = raw.resting;
    out.ocv_correcting = raw.ocv_correcting;
    out.battery_current_A = checked(raw.battery_current_A, -kCurrentLimit, kCurrentLimit, n);
    out.current_source = raw.current_source;
    out.model_current_A = checked(raw.model_current_A, -kCurrentLimit, kCurrentLimit, n);
    out.battery_voltage_V = checked(raw.battery_voltage_V, T(0), kVoltageLimit, n);
    out.accel_m_s2 = checked(raw.accel_m_s2, T(-20), T(20), n);
    out.consumed_kWh = checked(raw.consumed_kWh, T(0), capped<T>(1e7f), n);
    out.regenerated_kWh = checked(raw.regenerated_kWh, T(0), capped<T>(1e7f), n);
    out.distance_km = checked(raw.distance_km, T(0), capped<T>(1e7f), n);
    out.heater_on = raw.heater_on;
    if (range_fresh) {
      const std::uint32_t before = n;
      out.trip_kWh_per_km = checked(raw.trip_kWh_per_km, T(0), T(10), n);
      out.window_kWh_per_km = checked(raw.window_kWh_per_km, T(0), T(10), n);
      out.model_kWh_per_km = checked(raw.model_kWh_per_km, T(0), T(10), n);
      out.expected_kWh_per_km = checked(raw.expected_kWh_per_km, T(0), T(10), n);
      out.regen_clipped_kWh_per_km = checked(raw.regen_clipped_kWh_per_km, T(0), T(10), n);
      out.regen_clip_ratio = checked(raw.regen_clip_ratio, T(0), T(10), n);
      out.heater_remaining_kWh = checked(raw.heater_remaining_kWh, T(0), capped<T>(10000.0f), n);
      out.heater_cycle_kW = checked(raw.heater_cycle_kW, T(0), T(1000), n);
      out.usable_kWh = checked(raw.usable_kWh, T(0), capped<T>(10000.0f), n);
      const std::uint32_t before_range = n;
      out.range_km = checked(raw.range_km, T(0), T(5000), n);
      out.range_low_km = checked(raw.range_low_km, T(0), out.range_km, n);
      out.range_high_km = checked(raw.range_high_km, out.range_km, T(5000), n);
      out.range_basis = raw.range_basis;
      range_caught_ = n != before_range;
      range_group_caught_ = n != before;
    }
    out.range_valid = raw.range_valid && !range_caught_;
    out.route_valid = raw.route_valid;
    out.route_can_complete = raw.route_can_complete;
    out.route_end_soc = checked(raw.route_end_soc, T(0), T(1), n);
    out.route_energy_kWh = checked(raw.route_energy_kWh, -capped<T>(10000.0f), capped<T>(10000.0f), n);
    out.route_lookback = raw.route_lookback;
    out.route_ratio = checked(raw.route_ratio, T(0), T(10), n);
    out.faults = raw.faults;
    return n;
  }

  // The range group that `out` holds had a NaN/inf caught when it was predicted.
  bool holding_caught() const { return range_group_caught_; }

 private:
  // The current and the voltage in T's tick units (hA and daV for Fixed): 3,000 A, 2,000 V.
  static constexpr T kCurrentLimit = literal<T>(3000.0f, EstimatorUnits<T>::kCurrent_A);
  static constexpr T kVoltageLimit = literal<T>(2000.0f, EstimatorUnits<T>::kVoltage_V);

  bool range_caught_ = false;        // in the range or its band: range_valid false
  bool range_group_caught_ = false;  // anywhere in the group
};
// OutputGuard::pass copies field by field: a new EstimatorOutputs field must be added there.
static_assert(sizeof(EstimatorOutputs<float>) == 34 * sizeof(float), "a new EstimatorOutputs field: add it to OutputGuard::pass");

// Every output checked in place (tests, host tools). Returns the NaN/inf values caught.
template <typename T>
std::uint32_t sanitize(EstimatorOutputs<T>& o) {
  return OutputGuard<T>{}.pass(o, o, true);
}

}  // namespace busrange::estimator
