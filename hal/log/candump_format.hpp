// The candump log line (can-utils `candump -L`, read by `canplayer` and `log2asc`):
//   (1436509052.249713) can0 123#DEADBEEF        classic, 3 hex digits: standard id
//   (1436509052.249713) can0 1F334455#11.22      8 hex digits: extended id ('.' optional)
//   (1436509052.249713) can0 123#R  / 123#R5     remote frame, optional requested length
//   (1436509052.249713) can0 123##1112233        CAN FD: flags nibble (1 BRS, 2 ESI, 4 FDF)
//   (1436509052.249713) can0 20000080#0000...    error frame: CAN_ERR_FLAG in the id
// Parsing is hand-written (no sscanf, no allocation): the reader's hot path. Heap-free: it also
// builds for the ECU (the emulated ECU's replay backend, firmware/target/semihost_replay_bus).
#pragma once

#include <cstddef>
#include <string_view>

#include "firmware/common/status.hpp"
#include "hal/can_frame.hpp"

namespace busrange::hal::candump {

// Longest line format_line writes: "(" 20 "." 6 ") " + 15-char name + " " + 8 + "##" + 1 +
// 128 hex digits + "\n"; rounded up.
inline constexpr std::size_t kMaxLineLength = 256;
inline constexpr std::size_t kMaxInterfaceLength = 15;  // IFNAMSIZ - 1

// Parses one line, without its '\n' (a trailing '\r' or blanks are ignored). On success
// `frame` holds the frame and `interface` points into `line`.
// Returns: kOk; kParseError with `reason` set to a static description.
Status parse_line(std::string_view line, CanFrame& frame, std::string_view& interface,
                 const char*& reason);

// Writes the line for `frame` (with '\n') as candump -L would, into `out`.
// Returns the number of characters written, or 0 if `out` is too small, the timestamp is
// negative, the interface name is empty or too long, or the frame cannot exist (see
// validate_for_send; error frames are written).
std::size_t format_line(const CanFrame& frame, std::string_view interface, char* out,
                       std::size_t capacity);

}  // namespace busrange::hal::candump
