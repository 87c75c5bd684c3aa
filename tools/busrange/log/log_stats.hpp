// `busrange log stats`: per-message counts, rates against the DBC cycle time, intervals
// and the largest gaps of a candump log; unknown ids, wrong lengths and malformed lines
// counted. Host-only.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "hal/can_frame.hpp"
#include "log_messages.hpp"

namespace busrange::logtool {

inline constexpr std::size_t kGapsKept = 3;  // largest gaps reported per message

struct Gap {
  std::int64_t at_us = 0;      // timestamp of the frame before the gap
  std::int64_t length_us = 0;  // time to the next frame of the message
};

struct MessageStats {
  const MessageDesc* message = nullptr;
  std::uint64_t count = 0;         // frames of the DBC length
  std::uint64_t wrong_length = 0;  // frames of this id with another length (not in count)
  std::int64_t first_us = 0, last_us = 0;
  std::int64_t min_interval_us = 0, max_interval_us = 0;  // negative: time went backwards
  std::uint64_t backwards = 0;                            // intervals < 0
  std::array<Gap, kGapsKept> gaps{};                      // largest first
  std::size_t gap_count = 0;

  double span_s() const { return static_cast<double>(last_us - first_us) * 1e-6; }
  // Mean over the count - 1 intervals; 0 with fewer than 2 frames.
  double mean_interval_s() const { return count > 1 ? span_s() / static_cast<double>(count - 1) : 0.0; }
  double rate_hz() const { return count > 1 && last_us > first_us ? 1.0 / mean_interval_s() : 0.0; }
  double expected_hz() const {
    return message->cycle_time_ms > 0 ? 1000.0 / message->cycle_time_ms : 0.0;
  }
};

struct LogStats {
  std::string path;
  std::uint64_t lines = 0, frames = 0, malformed_lines = 0;
  std::uint64_t unknown_id_frames = 0, wrong_length_frames = 0;
  std::uint64_t error_frames = 0, remote_frames = 0;
  std::int64_t first_us = 0, last_us = 0;
  std::vector<MessageStats> messages;  // one per DBC message, DBC order
  std::map<std::pair<std::uint32_t, bool>, std::uint64_t> unknown_ids;  // (id, extended) -> frames
};

class StatsAccumulator {
 public:
  StatsAccumulator();
  void add(const hal::CanFrame& frame);
  // Takes the reader's line counters into the result.
  LogStats finish(const std::string& path, std::uint64_t lines, std::uint64_t malformed);

 private:
  LogStats stats_;
};

void print_stats_text(const LogStats& s, std::FILE* out);
std::string stats_json(const LogStats& s);

}  // namespace busrange::logtool
