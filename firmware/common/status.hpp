// Status and Result: how every fallible function of the core reports errors.
// No exceptions in the core: errors are return values, and each function's header
// lists the Status values it can return.
#pragma once

#include <cstdint>

namespace busrange {

// [[nodiscard]]: a Status that is ignored is a bug; discard one on purpose with
// `static_cast<void>(...)` and a comment that says why. Each code below says who returns it.
enum class [[nodiscard]] Status : std::uint8_t {
  kOk = 0,
  kWouldBlock,       // CanBus::try_receive: nothing waiting (non-blocking read); try again later
  kTimeout,          // CanBus::receive: waited the given time, nothing arrived
  kEndOfStream,      // a finite source (candump reader, replay bus, EcuApp::tick) has no more frames
  kInvalidArgument,  // the caller passed something the function cannot take (an invalid CAN
                     // frame, too many filters, a route point out of order, an empty write)
  kOutOfRange,       // generated DBC encode: a signal was saturated to its range (frame still valid)
  kWrongLength,      // generated DBC decode/dispatch: frame length differs from the message's
  kUnknownId,        // generated DBC dispatch: the id is not in the database
  kParseError,       // malformed input: a candump line, an NV record (magic, version, length, CRC)
  kUnavailable,      // the backend or resource is not there or not open (no CAN in the kernel,
                     // interface down, CAN FD not enabled, reader/writer not open)
  kIoError,          // a system call, file or device failed (the backend's error() says which)
  kBufferTooSmall,   // the caller's or the storage's buffer cannot hold the data
  kBusError,         // CanBus::receive: an error frame (the controller's report) is in `frame`
  kNotFound,         // a named thing does not exist: file, folder, CAN interface, NV record
  kFull,             // a fixed-capacity queue or table is full; the item was not stored
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kWouldBlock: return "would block";
    case Status::kTimeout: return "timeout";
    case Status::kEndOfStream: return "end of stream";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kOutOfRange: return "out of range";
    case Status::kWrongLength: return "wrong length";
    case Status::kUnknownId: return "unknown id";
    case Status::kParseError: return "parse error";
    case Status::kUnavailable: return "unavailable";
    case Status::kIoError: return "I/O error";
    case Status::kBufferTooSmall: return "buffer too small";
    case Status::kBusError: return "bus error";
    case Status::kNotFound: return "not found";
    case Status::kFull: return "full";
  }
  return "unknown status";
}

// A value or the reason there is none. T must be default-constructible and trivially
// copyable enough for the core (no heap).
template <typename T>
class [[nodiscard]] Result {
 public:
  constexpr Result(T value) : value_(value), status_(Status::kOk) {}  // NOLINT: implicit by design
  constexpr Result(Status status) : value_(), status_(status) {}      // NOLINT: implicit by design

  constexpr bool ok() const { return status_ == Status::kOk; }
  constexpr Status status() const { return status_; }
  constexpr const T& value() const { return value_; }
  constexpr T& value() { return value_; }
  constexpr T value_or(T fallback) const { return ok() ? value_ : fallback; }

 private:
  T value_;
  Status status_;
};

}  // namespace busrange
