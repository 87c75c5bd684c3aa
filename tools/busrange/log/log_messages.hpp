// A runtime table of the bus DBC's messages, built from the generated code
// (dbc/busrange_dbc_bus.hpp and its reflection header), for the `busrange log` tools:
// lookup by id, raw signal values in and out of frames, validity, and the text of a
// signal value in a CSV cell. Host-only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dbc/runtime.hpp"

namespace busrange::logtool {

inline constexpr std::size_t kMaxSignals = 16;  // most signals of any bus message (checked)

struct SignalDesc {
  std::string name;
  std::uint8_t bit_size = 0;
  bool is_signed = false;
  double factor = 1;
  double offset = 0;
  std::uint64_t raw_min = 0, raw_max = 0;  // valid raw range (unsigned signals)
  std::int64_t raw_min_s = 0, raw_max_s = 0;  // valid raw range (signed signals)
  // First raw of the J1939 "not available" / "error" ranges, if the signal has them
  // (found through the generated decode's validity).
  bool has_not_available = false, has_error = false;
  std::uint64_t not_available = 0, error = 0;
};

struct Decoded {
  std::uint64_t raw[kMaxSignals];
  dbc::Validity validity[kMaxSignals];
};

struct MessageDesc {
  std::string name;
  std::uint32_t id = 0;
  bool extended = true;
  std::size_t length = 0;
  std::uint32_t cycle_time_ms = 0;  // 0: not cyclic
  std::vector<SignalDesc> signals;
  // Generated unpack + from_raw: raw bits and validity of every signal (data holds length bytes).
  void (*decode)(const std::uint8_t* data, Decoded& out) = nullptr;
  // Generated pack of the raw values (unused bits get the DBC's fill).
  void (*encode)(const std::uint64_t* raw, std::uint8_t* out) = nullptr;
  // Generated validity of one signal's raw value (the others at 0).
  dbc::Validity (*validity_of)(std::size_t signal, std::uint64_t raw) = nullptr;
};

// Microseconds as "seconds.micros" (candump's own precision; no rounding through double).
std::string time_text(std::int64_t us);

// Every message of the bus DBC, in DBC order.
const std::vector<MessageDesc>& bus_messages();
// The message with this id and format, or nullptr.
const MessageDesc* find_message(std::uint32_t id, bool extended);
const MessageDesc* find_message(std::string_view name);

// The CSV text of a signal's raw value: the physical value (raw x factor + offset, in
// double, shortest of up to 12 significant digits) when valid; otherwise "NA", "ERR" or
// "OOR" (J1939 not available, error, above the DBC range) with ":0x<raw>" unless the raw
// is the first of its reserved range. Appends to `out`.
void format_value(const SignalDesc& s, std::uint64_t raw, dbc::Validity validity, std::string& out);

// The raw value of a CSV cell written by format_value (or by hand). Returns false with
// `why` set if the text is no number, the value is outside the DBC range (by more than
// the rounding of half a raw step), or a token does not name a raw of its kind.
bool parse_value(const MessageDesc& m, std::size_t signal, std::string_view text, std::uint64_t& raw,
                 std::string& why);

}  // namespace busrange::logtool
