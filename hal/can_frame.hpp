// CanFrame: one classic CAN or CAN FD frame, as every backend delivers and accepts it.
// Heap-free and exception-free: builds for the ECU.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/common/status.hpp"

namespace busrange::hal {

inline constexpr std::uint32_t kStandardIdMask = 0x7FFu;       // 11-bit identifier
inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFu;  // 29-bit identifier
inline constexpr std::size_t kMaxClassicLength = 8;
inline constexpr std::size_t kMaxFdLength = 64;

// Error classes carried in CanFrame::id of an error frame (the bits of Linux's
// <linux/can/error.h>, so SocketCAN and candump logs map one to one).
namespace can_error {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;   // data[1]: rx/tx warning, passive, overflow
inline constexpr std::uint32_t kProtocol = 0x008;     // data[2..3]: violation type and location
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
}  // namespace can_error

struct CanFrame {
  // Receive time in microseconds, in the backend's time base: SocketCAN and candump logs
  // use the Unix epoch (like candump), replay the log's own times, loopback its Clock.
  std::int64_t timestamp_us = 0;
  // 11-bit (standard) or 29-bit (extended) identifier; for an error frame, its error
  // classes (can_error::k...).
  std::uint32_t id = 0;
  // Payload bytes: 0..8 classic, 0..8/12/16/20/24/32/48/64 FD. For a remote frame, the
  // requested length (DLC 0..8); it carries no data.
  std::uint8_t length = 0;
  bool extended = false;
  bool fd = false;
  bool bit_rate_switch = false;  // FD only: data phase at the fast rate (BRS)
  bool error_passive = false;    // FD only: transmitter is error passive (ESI)
  bool remote = false;           // classic only: remote transmission request (RTR)
  bool error = false;            // an error report from the controller, not a bus frame
  std::array<std::uint8_t, kMaxFdLength> data{};
};

// True if `length` is a length a CAN FD frame can have (DLC 0..15 maps to these).
constexpr bool is_valid_fd_length(std::size_t length) {
  return length <= 8 || length == 12 || length == 16 || length == 20 || length == 24 ||
         length == 32 || length == 48 || length == 64;
}

// Checks that a frame can exist on a bus as a data or remote frame (error frames are
// reports, never transmitted).
// Returns: kOk; kInvalidArgument (id out of range, bad length, FD flags on a classic
// frame, an FD remote frame, or an error frame).
constexpr Status validate_for_send(const CanFrame& f) {
  if (f.error) return Status::kInvalidArgument;
  if (f.id > (f.extended ? kExtendedIdMask : kStandardIdMask)) return Status::kInvalidArgument;
  if (f.fd) {
    if (f.remote || !is_valid_fd_length(f.length)) return Status::kInvalidArgument;
  } else if (f.bit_rate_switch || f.error_passive || f.length > kMaxClassicLength) {
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

// Equal as frames on the bus: everything but the timestamp (remote frames carry no data).
constexpr bool same_content(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.length != b.length || a.extended != b.extended || a.fd != b.fd ||
      a.bit_rate_switch != b.bit_rate_switch || a.error_passive != b.error_passive ||
      a.remote != b.remote || a.error != b.error) {
    return false;
  }
  if (a.remote) return true;
  for (std::size_t i = 0; i < a.length && i < kMaxFdLength; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

// An acceptance filter, SocketCAN semantics: a data or remote frame passes if it has the
// same id format and (frame.id & mask) == (id & mask). Error frames are not filtered by id.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

// Most filters a backend must hold (ECU controllers have 14..28 filter banks).
inline constexpr std::size_t kMaxFilters = 16;

constexpr bool matches(const CanFilter& filter, const CanFrame& f) {
  return f.extended == filter.extended && (f.id & filter.mask) == (filter.id & filter.mask);
}

}  // namespace busrange::hal
