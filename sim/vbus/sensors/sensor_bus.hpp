// SensorBus: the virtual bus's CAN side. Samples the plant's truth through the sensor
// models (sensor_params.hpp) at the DBC cycle times and encodes the frames with the
// generated DBC code (dbc/busrange.dbc), which quantises them to the DBC scaling.
//
// Messages (docs/can.md): BMS_BattCurrent, TractionInverter_Current, AuxInverter_Current,
// DcDc_Voltage (10 ms); VehicleSpeed, BMS_Limits, Body_Status (100 ms); PackMeter_Measure,
// BMS_Temperature, Route_Command (1 s). With the key off only Body_Status is sent, and
// on the depot charger (charging current, or KeyState Charging) the BMS and the pack meter too.
//
// Two modes:
//  - dyno: every frame on time (frames of one tick 250 us apart, in DBC order), clean;
//  - drive: like the thesis's DRIVE data: timestamp jitter, periods that wander, dropped
//    frames, gaps of seconds per source, and sources that sample their value late.
// Frames come out in timestamp order. The same seed gives the same frames.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "hal/can_frame.hpp"
#include "sim/vbus/plant/virtual_bus.hpp"
#include "sim/vbus/sensors/random.hpp"
#include "sim/vbus/sensors/sensor_params.hpp"

namespace busrange::sim {

enum class LogMode { kDyno, kDrive };

// Body_Status.KeyState as the body controller reports it (dbc/busrange.dbc VAL_).
enum class KeyState : std::uint8_t { kOff = 0, kAccessory = 1, kRun = 2, kStart = 3, kCharging = 4 };

struct RouteInfo {
  std::uint16_t route_id = 0;
  double distance_to_go_m = 0;
  bool trip_reset = false;
};

class SensorBus {
 public:
  static constexpr int kSources = 10;

  // step_s: the plant step (truth comes every step); epoch_us: the log time of t = 0.
  SensorBus(const SensorParams& p, LogMode mode, std::uint64_t seed, double step_s, std::int64_t epoch_us);

  // After each plant step, with its truth; Body_Status reports Run with the key on, else Off.
  void sample(const PlantState& truth, const RouteInfo& route) {
    sample(truth, route, truth.key_on ? KeyState::kRun : KeyState::kOff);
  }
  // The same with the key state given (Charging: on the depot charger with the ECU awake;
  // the BMS and the pack meter transmit for as long as it is reported).
  void sample(const PlantState& truth, const RouteInfo& route, KeyState key);
  // A state held over `steps` plant steps (a coarse plant step from t_before_s to truth.time_s):
  // the same frames as sample() at each step_s with the state held, and fast where nothing is due.
  void sample_held(const PlantState& truth, const RouteInfo& route, KeyState key, int steps, double t_before_s);
  // Passes the frames that can no longer be overtaken (or all) to sink, in time order.
  template <typename Sink>
  void drain(bool all, Sink&& sink);

  std::uint64_t frames_sent(int source) const { return sent_[source]; }
  std::uint64_t frames_dropped() const { return dropped_; }
  std::uint64_t encode_saturations() const { return saturations_; }
  double reading(const SensorChannelParams& c, double truth) { return truth * (1.0 + c.gain_error) + c.offset + c.noise_std * rng_.normal(); }

 private:
  struct Source {
    double period_s;
    double next_due_s = 0;
    double latency_s = 0;
    double gap_until_s = -1;
  };
  struct Pending {
    hal::CanFrame frame;
    std::uint64_t seq;
  };
  template <typename Msg>
  void emit(const Msg& msg, int order, double t_s);
  void run_sources(const PlantState& truth, const RouteInfo& route, KeyState key);  // at now_s_
  bool transmits(int source, const PlantState& now, KeyState key) const;
  std::size_t delayed(double latency_s) const;  // index into history_ of the state latency_s ago

  SensorParams p_;
  LogMode mode_;
  Pcg32 rng_;
  double step_s_;
  std::int64_t epoch_us_;
  Source sources_[kSources];
  std::vector<PlantState> history_;  // ring of recent truth, for late-sampling sources
  std::vector<KeyState> key_history_;  // the key state reported with each
  std::uint64_t steps_ = 0;
  std::vector<Pending> heap_;        // min-heap on (timestamp, seq)
  std::uint64_t seq_ = 0;
  double now_s_ = 0;
  double next_due_s_ = 0;            // the earliest source's next_due_s
  std::uint64_t sent_[kSources] = {};
  std::uint64_t dropped_ = 0;
  std::uint64_t saturations_ = 0;
};

// Jitter is at most 6 sigma (Irwin-Hall): frames older than that are final.
template <typename Sink>
void SensorBus::drain(bool all, Sink&& sink) {
  const double horizon_s = 6.0 * p_.drive.jitter_std_ms * 1e-3 + 2 * step_s_;
  const auto limit_us = epoch_us_ + static_cast<std::int64_t>((now_s_ - horizon_s) * 1e6);
  const auto later = [](const Pending& a, const Pending& b) {
    return a.frame.timestamp_us != b.frame.timestamp_us ? a.frame.timestamp_us > b.frame.timestamp_us : a.seq > b.seq;
  };
  while (!heap_.empty() && (all || heap_.front().frame.timestamp_us < limit_us)) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    sink(heap_.back().frame);
    heap_.pop_back();
  }
}

}  // namespace busrange::sim
