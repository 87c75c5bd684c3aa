// The estimator's input signals and their plausibility checks.
//
// Each signal arrives as a sample (value, fresh: a frame carried it since the last tick,
// valid: the decoder found it inside its DBC range and not "not available"/"error").
// SignalMonitor keeps the last accepted value and raises three faults, each with its own
// counter:
//   stale     no accepted sample for more than 3 cycle times, counted from the accepted
//             frame's own timestamp (sample age_s), so flagged within 4 cycle times of the
//             last good frame at any rate down to the tick period (also: never received,
//             unless the signal is optional); counted once per episode
//   range     a sample the decoder marked invalid or outside [min, max]; counted per sample
//   jump      a sample more than max_jump from the last accepted one; counted per sample.
//             Rejected, unless kJumpAcceptAfter samples in a row jump: then the signal has
//             really moved (e.g. a sensor restart) and the changed level is taken.
// A rejected sample does not refresh the age, so a signal that keeps failing goes stale.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

enum class Signal : std::uint8_t {
  kVehicleSpeed = 0,        // m/s
  kBatteryCurrent,          // A, > 0 discharge
  kBatteryVoltage,          // V, pack terminal
  kBatteryTemperature,      // degC
  kMotorInverterCurrent,    // A, DC side, > 0 traction
  kAuxInverterCurrent,      // A, DC side
  kRouteDistanceToGo,       // m, from the route command message
  kPackVoltage,             // V, pack terminal from the precise pack meter (optional)
  kCount
};
inline constexpr std::size_t kSignalCount = static_cast<std::size_t>(Signal::kCount);
constexpr std::size_t index(Signal s) { return static_cast<std::size_t>(s); }

constexpr const char* to_string(Signal s) {
  switch (s) {
    case Signal::kVehicleSpeed: return "vehicle_speed";
    case Signal::kBatteryCurrent: return "battery_current";
    case Signal::kBatteryVoltage: return "battery_voltage";
    case Signal::kBatteryTemperature: return "battery_temperature";
    case Signal::kMotorInverterCurrent: return "motor_inverter_current";
    case Signal::kAuxInverterCurrent: return "aux_inverter_current";
    case Signal::kRouteDistanceToGo: return "route_distance_to_go";
    case Signal::kPackVoltage: return "pack_voltage";
    case Signal::kCount: break;
  }
  return "unknown";
}

enum class SignalFault : std::uint8_t { kStale = 0, kRange, kJump, kCount };
inline constexpr std::size_t kSignalFaultCount = static_cast<std::size_t>(SignalFault::kCount);

// Bit of a signal fault in EstimatorOutputs::faults: 3 bits per signal, in Signal order.
constexpr std::uint32_t fault_bit(Signal s, SignalFault f) {
  return 1u << (index(s) * kSignalFaultCount + static_cast<std::size_t>(f));
}

// What the DBC says about a signal (cycle time, range) plus a plausibility limit.
struct SignalLimits {
  double cycle_s;   // DBC cycle time (GenMsgCycleTime)
  double min;       // DBC range
  double max;
  double max_jump;  // largest plausible change between two samples; 0: no check
  bool optional = false;  // a bus may not have it: never received is not stale
};

template <typename T>
struct SignalSample {
  T value = T(0);
  bool fresh = false;  // a frame carried this signal since the last tick
  bool valid = true;   // the decoder accepted it (in DBC range, not NA/error)
  T age_s = T(0);      // how old the frame was when the tick took it (now - frame timestamp, >= 0):
                       // the signal's age starts from the frame's own time, not the tick's
};

template <typename T>
class SignalMonitor {
 public:
  static constexpr int kJumpAcceptAfter = 3;
  static constexpr int kStaleCycles = 3;

  SignalMonitor() = default;
  // A missing signal's age is held here, to stay finite (EstimatorUnits::kMaxAge_s: Fixed's
  // Q14.18 holds 8,192 s).
  static constexpr float kMaxAge_s = std::is_floating_point_v<T> ? 1.0e6f : 8000.0f;

  // l in SI; `unit`: the SI value of one unit of the signal's T (estimator/units.hpp).
  explicit constexpr SignalMonitor(const SignalLimits& l, double unit = 1.0)
      : min_(numerics::from_double<T>(l.min / unit)),
        max_(numerics::from_double<T>(l.max / unit)),
        max_jump_(numerics::from_double<T>(l.max_jump / unit)),
        stale_after_s_(numerics::from_double<T>(l.cycle_s * kStaleCycles)),
        optional_(l.optional) {}

  // One tick: dt_s >= 0 since the last call.
  void update(const SignalSample<T>& s, T dt_s) {
    accepted_ = false;
    age_s_ = numerics::min(age_s_ + dt_s, T(kMaxAge_s));
    if (s.fresh) {
      if (!s.valid || !(s.value >= min_ && s.value <= max_)) {  // NaN fails here too
        range_ = true;
        ++counters_[static_cast<std::size_t>(SignalFault::kRange)];
      } else if (has_value_ && max_jump_ > T(0) && numerics::abs(s.value - value_) > max_jump_ &&
                 ++jumps_in_row_ < kJumpAcceptAfter) {
        jump_ = true;
        ++counters_[static_cast<std::size_t>(SignalFault::kJump)];
      } else {
        value_ = s.value;
        has_value_ = true;
        accepted_ = true;
        // Age from the frame's timestamp (it waited up to a tick for the task).
        age_s_ = s.age_s > T(0) ? numerics::min(s.age_s, T(kMaxAge_s)) : T(0);
        range_ = false;
        jump_ = false;
        jumps_in_row_ = 0;
      }
    }
    const bool stale_now = age_s_ > stale_after_s_ && (has_value_ || !optional_);
    if (stale_now && !stale_) ++counters_[static_cast<std::size_t>(SignalFault::kStale)];
    stale_ = stale_now;
  }

  // The last accepted value is fit for use: received and not stale.
  bool usable() const { return has_value_ && !stale_; }
  // A sample was accepted in this tick.
  bool accepted() const { return accepted_; }
  T value() const { return value_; }
  T age_s() const { return age_s_; }
  bool stale() const { return stale_; }
  bool range_fault() const { return range_; }
  bool jump_fault() const { return jump_; }
  std::uint32_t count(SignalFault f) const { return counters_[static_cast<std::size_t>(f)]; }

 private:
  T min_ = T(0);
  T max_ = T(0);
  T max_jump_ = T(0);
  T stale_after_s_ = T(0);
  bool optional_ = false;
  T value_ = T(0);
  T age_s_ = T(0);  // a signal never received goes stale 3 cycles after power-up
  bool has_value_ = false;
  bool accepted_ = false;
  bool stale_ = false;
  bool range_ = false;
  bool jump_ = false;
  int jumps_in_row_ = 0;
  std::array<std::uint32_t, kSignalFaultCount> counters_{};
};

}  // namespace busrange::estimator
