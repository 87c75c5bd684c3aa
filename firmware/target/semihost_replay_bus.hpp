// SemihostReplayBus: the ECU HAL backend for emulation. A CanBus that replays a candump log
// read from the host through semihosting (SYS_OPEN/SYS_READ) in virtual time, and writes
// the frames sent back to a host file in candump format (SYS_WRITE). Its time semantics are
// hal::ReplayCanBus's as busrange-ecu --replay sets it up (max_gap_us 60 s = app::kMaxTickGap_us,
// max_reorder_us 100 ms): advance_to(), next_tick_us() and a non-blocking receive give the same
// frames at the same ticks, so the outputs compare bit for bit with busrange-ecu's.
//
// What a real ECU does not do is kept out of the tick: prefetch(now) parses the log text of
// the frames due by `now` into a receive queue before the tick (the tick takes them from the
// queue, like a CAN controller's RX FIFO), and the frames the tick sends wait in a transmit
// queue until flush() formats and writes them after it. Either queue overflowing falls back
// to doing that work inside the tick (counted in inline_parses / inline_flushes).
//
// Plain text logs only (no gzip: the host side unpacks). A line longer than
// candump::kMaxLineLength is malformed (the host reader would try to parse it and fail the
// same way, unless it were padded with blanks). No heap, no exceptions; target only.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/can_bus.hpp"
#include "hal/log/candump_format.hpp"

namespace busrange::target {

class SemihostReplayBus final : public hal::CanBus {
 public:
  static constexpr std::int64_t kMaxGap_us = 60'000'000;   // hal::ReplayOptions::max_gap_us as busrange-ecu sets it
  static constexpr std::int64_t kMaxReorder_us = 100'000;  // hal::ReplayOptions::kDefaultMaxReorder_us
  static constexpr std::size_t kRxQueue = 12;              // frames parsed ahead (the demo logs: <= 11 due a tick)
  static constexpr std::size_t kTxQueue = 9;               // frames sent, waiting for flush(): the 9 Est_*

  struct Counters {
    std::uint32_t lines = 0;
    std::uint32_t frames = 0;
    std::uint32_t malformed = 0;
    std::uint32_t sent = 0;
    std::uint32_t inline_parses = 0;   // log lines parsed inside receive (the RX queue ran dry)
    std::uint32_t inline_flushes = 0;  // transmit queue full inside a tick
  };

  // Opens the log (read) and the output log (written, "" for none). Returns: kOk;
  // kNotFound (the log cannot be opened); kIoError (the output cannot be opened or the log
  // read). Virtual time starts at the log's first frame.
  Status open(const char* log_path, const char* out_path);
  // Flushes and closes both files. Returns kOk or kIoError (a write failed).
  Status close();

  std::int64_t now_us() const { return now_us_; }
  void advance_to(std::int64_t now_us) {
    if (now_us > now_us_) now_us_ = now_us;
  }
  // hal::ReplayCanBus::next_tick_us with the options above.
  std::int64_t next_tick_us(std::int64_t planned_us);

  // Before a tick at `now_us`: parses the log until the frames due by then (and the one after)
  // are queued, or the queue is full.
  void prefetch(std::int64_t now_us);
  // After a tick: writes the queued output frames. Returns kOk or kIoError.
  Status flush();

  // The stream's end: kEndOfStream at the log's end, kIoError if a read failed.
  bool read_failed() const { return read_failed_; }
  const Counters& counters() const { return counters_; }

 private:
  Status do_send(const hal::CanFrame& frame) override;
  Status do_receive(hal::CanFrame& frame, std::uint32_t timeout_us) override;
  Status do_set_filters(Span<const hal::CanFilter> filters) override { return filters_.set(filters); }

  // The frame to deliver next: the ring's head (valid while next_status_ is kOk).
  const hal::CanFrame& next() const { return ring_[head_]; }
  bool next_is_from_before(std::int64_t now_us) const { return now_us - next().timestamp_us > kMaxReorder_us; }
  // Moves next() on: to the first queued frame, else to one parsed now. kOk, kEndOfStream or
  // kIoError. No frame is copied: a copy is a memcpy call of 88 B, counted in the tick.
  Status fetch_next();
  // Parses log lines until one frame is in `frame`. kOk, kEndOfStream or kIoError.
  Status parse_frame(hal::CanFrame& frame);
  // One byte of the log: 0..255, -1 at the end, -2 on a read error.
  int get_byte();

  int log_ = -1;
  int out_ = -1;
  bool open_ = false;
  bool read_failed_ = false;
  std::int64_t now_us_ = 0;
  hal::FilterSet filters_;
  Status next_status_ = Status::kUnavailable;
  Status source_status_ = Status::kOk;  // of the log after the queued frames
  // next() at head_, then rx_count_ frames parsed ahead.
  hal::CanFrame ring_[kRxQueue + 1] = {};
  std::size_t head_ = 0;
  std::size_t rx_count_ = 0;
  hal::CanFrame tx_[kTxQueue] = {};
  std::size_t tx_count_ = 0;
  bool tx_failed_ = false;
  char in_[256] = {};
  std::size_t in_begin_ = 0;
  std::size_t in_end_ = 0;
  bool in_eof_ = false;
  char line_[hal::candump::kMaxLineLength] = {};  // a log line read, or (flush) one written
  Counters counters_{};
};

}  // namespace busrange::target
