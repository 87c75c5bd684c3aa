// ReplayCanBus: the frames of a candump log delivered in virtual time. Its clock() reads
// the log's own timestamps: Receive with a timeout moves time to the next frame (or by
// the timeout, if the next frame is later), so a replay is deterministic and runs as fast
// as the caller consumes it. With speed > 0 it also waits in real time (1.0: as recorded).
// Frames sent go to an optional transmit log, stamped with the replay time. A task loop
// takes its tick times from next_tick_us(), which jumps over a gap in the log (more than
// 60 s) and follows the log's time back. Host-only.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "hal/can_bus.hpp"
#include "hal/clock.hpp"
#include "hal/log/candump_reader.hpp"
#include "hal/log/candump_writer.hpp"

namespace busrange::hal {

struct ReplayOptions {
  std::string interface;                  // replay only this interface's frames; empty: all
  double speed = 0.0;                     // 0: as fast as possible; 1: real time; 2: twice as fast
  CandumpWriter* transmit_log = nullptr;  // where Send writes; null: sent frames are counted only
  std::string transmit_interface = "can0";
  // next_tick_us() re-anchors the task's tick time to the log's next frame when that frame is
  // more than max_gap_us after the planned tick (a gap in the log): a gap is never filled tick
  // by tick. max_reorder_us > 0 (0: off) also follows the log's time back: a frame stamped more
  // than that before the replay's time is held (receive: kWouldBlock/kTimeout) until
  // next_tick_us() moves the time back to it; a task that sets it must take its tick times
  // from next_tick_us(). Off, such a frame is delivered at once (merged captures).
  std::int64_t max_gap_us = kDefaultMaxGap_us;
  std::int64_t max_reorder_us = 0;
  static constexpr std::int64_t kDefaultMaxGap_us = 60'000'000;   // 60 s
  static constexpr std::int64_t kDefaultMaxReorder_us = 100'000;  // 100 ms: merged captures
};

class ReplayCanBus final : public CanBus {
 public:
  // Opens the log; virtual time starts at its first frame. Filters set before stay.
  // Returns: kOk; kNotFound; kIoError (see reader().error()); kInvalidArgument (speed < 0).
  Status open(const std::string& path, const ReplayOptions& options = {});

  // The replay's time: the log's timestamps, microseconds since the Unix epoch.
  Clock& clock() { return clock_; }
  // Moves virtual time forward (never back): frames up to `now_us` become receivable
  // without waiting. For a 10 ms task loop driven by the replay.
  void advance_to(std::int64_t now_us);
  // The time of a task's next tick, planned at `planned_us` (the last tick + its period):
  // `planned_us`, or the next frame's timestamp if that frame is more than
  // options.max_gap_us after `planned_us` or (if options.max_reorder_us > 0) more than that
  // before the replay's time; then the replay's time is set there (also back; real-time pacing starts
  // again from it) and gaps() or steps_back() counts it.
  std::int64_t next_tick_us(std::int64_t planned_us);
  std::uint64_t gaps() const { return gaps_; }
  std::uint64_t steps_back() const { return steps_back_; }

  const CandumpReader& reader() const { return reader_; }
  CandumpReader& reader() { return reader_; }
  std::uint64_t sent() const { return sent_; }

 private:
  class ReplayClock final : public Clock {
   public:
    std::int64_t now_us = 0;

   private:
    std::int64_t do_now_us() override { return now_us; }
  };

  Status do_send(const CanFrame& frame) override;
  Status do_receive(CanFrame& frame, std::uint32_t timeout_us) override;
  Status do_set_filters(Span<const CanFilter> filters) override { return filters_.set(filters); }

  // Reads ahead to the next frame of the chosen interface (filters apply on delivery, as
  // they may change while a frame waits). Returns kOk, kEndOfStream or kIoError.
  Status fetch_next();
  void pace_to(std::int64_t virtual_us);
  bool next_is_from_before(std::int64_t now_us) const {  // held: the log's time went back
    return options_.max_reorder_us > 0 && now_us - next_.timestamp_us > options_.max_reorder_us;
  }

  CandumpReader reader_;
  ReplayOptions options_;
  ReplayClock clock_;
  FilterSet filters_;
  CanFrame next_;
  Status next_status_ = Status::kUnavailable;  // of next_: kOk, kEndOfStream, kIoError
  bool open_ = false;
  std::uint64_t sent_ = 0;
  std::uint64_t gaps_ = 0;
  std::uint64_t steps_back_ = 0;
  std::int64_t pace_origin_virtual_us_ = 0;
  std::chrono::steady_clock::time_point pace_origin_real_;
};

}  // namespace busrange::hal
