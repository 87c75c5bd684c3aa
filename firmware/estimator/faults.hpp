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
    for (std::size_t i = 0; i < kSignalCount; ++i) monitors_[i] = SignalMonitor<T>(c.signals[i]);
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
  // n NaN/inf outputs were caught this tick.
  void note_non_finite(std::uint32_t n) {
    if (n == 0) return;
    counters_.non_finite += n;
    faults_ |= kFaultNonFinite;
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
// Returns how many NaN/inf values it caught (a caught range makes range_valid false).
template <typename T>
std::uint32_t sanitize(EstimatorOutputs<T>& o) {
  using detail::checked;
  std::uint32_t n = 0;
  o.soc = checked(o.soc, T(0), T(1), n);
  o.soc_model = checked(o.soc_model, T(0), T(1), n);
  o.capacity_Ah = checked(o.capacity_Ah, T(0), T(10000), n);
  o.soh = checked(o.soh, T(0), T(2), n);
  o.soc_uncertainty = checked(o.soc_uncertainty, T(0), T(1), n);
  o.battery_current_A = checked(o.battery_current_A, T(-3000), T(3000), n);
  o.model_current_A = checked(o.model_current_A, T(-3000), T(3000), n);
  o.battery_voltage_V = checked(o.battery_voltage_V, T(0), T(2000), n);
  o.accel_m_s2 = checked(o.accel_m_s2, T(-20), T(20), n);
  o.consumed_kWh = checked(o.consumed_kWh, T(0), T(1e7f), n);
  o.regenerated_kWh = checked(o.regenerated_kWh, T(0), T(1e7f), n);
  o.distance_km = checked(o.distance_km, T(0), T(1e7f), n);
  o.trip_kWh_per_km = checked(o.trip_kWh_per_km, T(0), T(10), n);
  o.window_kWh_per_km = checked(o.window_kWh_per_km, T(0), T(10), n);
  o.model_kWh_per_km = checked(o.model_kWh_per_km, T(0), T(10), n);
  o.expected_kWh_per_km = checked(o.expected_kWh_per_km, T(0), T(10), n);
  o.regen_clipped_kWh_per_km = checked(o.regen_clipped_kWh_per_km, T(0), T(10), n);
  o.regen_clip_ratio = checked(o.regen_clip_ratio, T(0), T(10), n);
  o.heater_remaining_kWh = checked(o.heater_remaining_kWh, T(0), T(10000), n);
  o.heater_cycle_kW = checked(o.heater_cycle_kW, T(0), T(1000), n);
  o.usable_kWh = checked(o.usable_kWh, T(0), T(10000), n);
  const std::uint32_t before_range = n;
  o.range_km = checked(o.range_km, T(0), T(5000), n);
  o.range_low_km = checked(o.range_low_km, T(0), o.range_km, n);
  o.range_high_km = checked(o.range_high_km, o.range_km, T(5000), n);
  if (n != before_range) o.range_valid = false;
  o.route_end_soc = checked(o.route_end_soc, T(0), T(1), n);
  o.route_energy_kWh = checked(o.route_energy_kWh, T(-10000), T(10000), n);
  o.route_ratio = checked(o.route_ratio, T(0), T(10), n);
  return n;
}

}  // namespace busrange::estimator
