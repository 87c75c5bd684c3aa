#include "hal/replay/replay_can_bus.hpp"

#include <thread>

namespace busrange::hal {

Status ReplayCanBus::open(const std::string& path, const ReplayOptions& options) {
  if (options.speed < 0.0) return Status::kInvalidArgument;
  options_ = options;
  open_ = false;
  next_status_ = Status::kUnavailable;
  const Status s = reader_.open(path);
  if (s != Status::kOk) return s;
  open_ = true;
  next_status_ = fetch_next();
  clock_.now_us = next_status_ == Status::kOk ? next_.timestamp_us : 0;
  pace_origin_virtual_us_ = clock_.now_us;
  pace_origin_real_ = std::chrono::steady_clock::now();
  return Status::kOk;
}

Status ReplayCanBus::fetch_next() {
  std::string_view interface;
  for (;;) {
    const Status s = reader_.next(next_, interface);
    if (s != Status::kOk) return s;
    if (options_.interface.empty() || interface == options_.interface) return Status::kOk;
  }
}

void ReplayCanBus::advance_to(std::int64_t now_us) {
  if (now_us > clock_.now_us) {
    clock_.now_us = now_us;
    pace_to(now_us);
  }
}

std::int64_t ReplayCanBus::next_tick_us(std::int64_t planned_us) {
  if (next_status_ != Status::kOk) return planned_us;
  const std::int64_t next_us = next_.timestamp_us;
  const bool gap = next_us - planned_us > options_.max_gap_us;
  const bool back = next_is_from_before(clock_.now_us);
  if (!gap && !back) return planned_us;
  if (gap) ++gaps_;
  if (back) ++steps_back_;
  clock_.now_us = next_us;
  pace_origin_virtual_us_ = next_us;
  pace_origin_real_ = std::chrono::steady_clock::now();
  return next_us;
}

void ReplayCanBus::pace_to(std::int64_t virtual_us) {
  if (options_.speed <= 0.0) return;
  const double real_us = static_cast<double>(virtual_us - pace_origin_virtual_us_) / options_.speed;
  std::this_thread::sleep_until(pace_origin_real_ +
                                std::chrono::microseconds(static_cast<std::int64_t>(real_us)));
}

Status ReplayCanBus::do_receive(CanFrame& frame, std::uint32_t timeout_us) {
  const std::int64_t deadline_us = clock_.now_us + timeout_us;
  for (;;) {
    if (next_status_ != Status::kOk) {
      // End of the log or a read error: said at once, a replay has nothing to wait for.
      return next_status_;
    }
    // Logs are not always in time order (merged captures): a frame from the past is
    // delivered now, time does not go back.
    if (next_.timestamp_us > deadline_us || next_is_from_before(clock_.now_us)) {
      advance_to(deadline_us);
      return timeout_us == 0 ? Status::kWouldBlock : Status::kTimeout;
    }
    advance_to(next_.timestamp_us);
    const CanFrame candidate = next_;
    next_status_ = fetch_next();
    if (filters_.accepts(candidate)) {
      frame = candidate;
      return frame.error ? Status::kBusError : Status::kOk;
    }
  }
}

Status ReplayCanBus::do_send(const CanFrame& frame) {
  if (!open_) return Status::kUnavailable;
  if (options_.transmit_log != nullptr) {
    CanFrame stamped = frame;
    stamped.timestamp_us = clock_.now_us;
    const Status s = options_.transmit_log->write(stamped, options_.transmit_interface);
    if (s != Status::kOk) return s == Status::kInvalidArgument ? s : Status::kIoError;
  }
  ++sent_;
  return Status::kOk;
}

}  // namespace busrange::hal
