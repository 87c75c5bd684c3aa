#include "firmware/target/semihost_replay_bus.hpp"

#include <cstddef>
#include <cstring>
#include <type_traits>
#include <string_view>

#include "firmware/target/semihosting.hpp"

namespace busrange::target {

namespace {
// The frame without the unused part of its 64-byte FD buffer: the header and a classic frame's
// 8 bytes are fixed-size copies the compiler inlines, where the whole 88-byte struct is a memcpy
// call (~90 instructions on the M4F, for each frame, in the counted tick). Bytes past `length`
// are left as they were: a decoder reads only [0, length).
static_assert(std::is_trivially_copyable_v<hal::CanFrame> && std::is_standard_layout_v<hal::CanFrame>,
              "CanFrame is copied as bytes");
constexpr std::size_t kHeaderBytes = offsetof(hal::CanFrame, data);  // every field before the payload
static_assert(sizeof(hal::CanFrame) - (kHeaderBytes + hal::kMaxFdLength) < alignof(hal::CanFrame),
              "the payload is CanFrame's last field (nothing but padding after it)");
void copy_frame(hal::CanFrame& to, const hal::CanFrame& from) {
  std::memcpy(static_cast<void*>(&to), &from, kHeaderBytes);
  std::memcpy(to.data.data(), from.data.data(), hal::kMaxClassicLength);
  if (from.length > hal::kMaxClassicLength) {
    std::memcpy(to.data.data() + hal::kMaxClassicLength, from.data.data() + hal::kMaxClassicLength,
                static_cast<std::size_t>(from.length) - hal::kMaxClassicLength);
  }
}
}  // namespace

Status SemihostReplayBus::open(const char* log_path, const char* out_path) {
  log_ = semihost_open(log_path, kOpenReadBinary);
  if (log_ < 0) return Status::kNotFound;
  if (out_path != nullptr && out_path[0] != '\0') {
    out_ = semihost_open(out_path, kOpenWriteBinary);
    if (out_ < 0) return Status::kIoError;
  }
  open_ = true;
  next_status_ = fetch_next();
  if (next_status_ == Status::kIoError) return Status::kIoError;
  now_us_ = next_status_ == Status::kOk ? next().timestamp_us : 0;
  return Status::kOk;
}

Status SemihostReplayBus::close() {
  Status s = flush();
  if (out_ >= 0 && !semihost_close(out_)) s = Status::kIoError;
  if (log_ >= 0) static_cast<void>(semihost_close(log_));  // read only: nothing to lose
  out_ = log_ = -1;
  open_ = false;
  return s;
}

std::int64_t SemihostReplayBus::next_tick_us(std::int64_t planned_us) {
  if (next_status_ != Status::kOk) return planned_us;
  const std::int64_t next_us = next().timestamp_us;
  const bool gap = next_us - planned_us > kMaxGap_us;
  const bool back = next_is_from_before(now_us_);
  if (!gap && !back) return planned_us;
  now_us_ = next_us;
  return next_us;
}

int SemihostReplayBus::get_byte() {
  if (in_begin_ == in_end_) {
    if (in_eof_) return -1;
    const int n = semihost_read(log_, in_, sizeof in_);
    if (n < 0) {
      in_eof_ = true;
      read_failed_ = true;
      return -2;
    }
    if (n == 0) {
      in_eof_ = true;
      return -1;
    }
    in_begin_ = 0;
    in_end_ = static_cast<std::size_t>(n);
  }
  return static_cast<unsigned char>(in_[in_begin_++]);
}

// As hal::CandumpReader::next: blank lines skipped, malformed lines counted and skipped, the
// last line may lack its '\n'.
Status SemihostReplayBus::parse_frame(hal::CanFrame& frame) {
  if (source_status_ != Status::kOk) return source_status_;
  for (;;) {
    std::size_t n = 0;
    bool too_long = false;
    int c = 0;
    while ((c = get_byte()) >= 0 && c != '\n') {
      if (n < sizeof line_) {
        line_[n++] = static_cast<char>(c);
      } else {
        too_long = true;
      }
    }
    if (c == -2) return source_status_ = Status::kIoError;  // the line it cut is no frame
    if (c == -1 && n == 0 && !too_long) return source_status_ = Status::kEndOfStream;
    ++counters_.lines;
    const std::string_view line(line_, n);
    if (!too_long && (line.empty() || line == "\r")) continue;
    std::string_view interface;
    const char* reason = nullptr;
    if (!too_long && hal::candump::parse_line(line, frame, interface, reason) == Status::kOk) {
      ++counters_.frames;
      return Status::kOk;
    }
    ++counters_.malformed;
  }
}

Status SemihostReplayBus::fetch_next() {
  constexpr std::size_t kRing = kRxQueue + 1;
  head_ = (head_ + 1) % kRing;
  if (rx_count_ > 0) {
    --rx_count_;
    return Status::kOk;
  }
  return parse_frame(ring_[head_]);
}

void SemihostReplayBus::prefetch(std::int64_t now_us) {
  constexpr std::size_t kRing = kRxQueue + 1;
  if (next_status_ != Status::kOk) return;
  while (rx_count_ < kRxQueue && source_status_ == Status::kOk) {
    const hal::CanFrame& last = ring_[(head_ + rx_count_) % kRing];
    if (last.timestamp_us > now_us) return;  // the frame after the due ones is queued
    hal::CanFrame& slot = ring_[(head_ + rx_count_ + 1) % kRing];
    if (parse_frame(slot) != Status::kOk) return;
    ++rx_count_;
  }
}

// hal::ReplayCanBus::do_receive.
Status SemihostReplayBus::do_receive(hal::CanFrame& frame, std::uint32_t timeout_us) {
  if (!open_) return Status::kUnavailable;
  const std::int64_t deadline_us = now_us_ + timeout_us;
  for (;;) {
    if (next_status_ != Status::kOk) return next_status_;
    if (next().timestamp_us > deadline_us || next_is_from_before(now_us_)) {
      advance_to(deadline_us);
      return timeout_us == 0 ? Status::kWouldBlock : Status::kTimeout;
    }
    advance_to(next().timestamp_us);
    // One copy of the frame, into the caller's.
    const bool accepted = filters_.accepts(next());
    if (accepted) copy_frame(frame, next());
    if (rx_count_ == 0 && source_status_ == Status::kOk) ++counters_.inline_parses;
    next_status_ = fetch_next();
    if (accepted) return frame.error ? Status::kBusError : Status::kOk;
  }
}

// Stamped with the replay's time, as hal::ReplayCanBus with a transmit log ("can0").
Status SemihostReplayBus::do_send(const hal::CanFrame& frame) {
  if (!open_) return Status::kUnavailable;
  if (out_ >= 0) {
    if (tx_count_ == kTxQueue) {
      ++counters_.inline_flushes;
      if (flush() != Status::kOk) return Status::kIoError;
    }
    hal::CanFrame& slot = tx_[tx_count_++];
    slot = frame;
    slot.timestamp_us = now_us_;
  }
  ++counters_.sent;
  return Status::kOk;
}

Status SemihostReplayBus::flush() {
  for (std::size_t i = 0; i < tx_count_; ++i) {
    const std::size_t n = hal::candump::format_line(tx_[i], "can0", line_, sizeof line_);
    if (n == 0 || !semihost_write_file(out_, line_, n)) tx_failed_ = true;
  }
  tx_count_ = 0;
  return tx_failed_ ? Status::kIoError : Status::kOk;
}

}  // namespace busrange::target
