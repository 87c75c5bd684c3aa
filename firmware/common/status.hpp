// Status and Result: how every fallible function of the core reports errors.
// No exceptions in the core: errors are return values, and each function's header
// lists the Status values it can return.
#pragma once

#include <cstdint>

namespace busrange {

enum class Status : std::uint8_t {
  kOk = 0,
  kWouldBlock,       // nothing available now (non-blocking read); try again later
  kTimeout,          // waited the given time, nothing arrived
  kEndOfStream,      // a log or replay has no more frames
  kInvalidArgument,  // caller passed something the function cannot take
  kOutOfRange,       // a value outside its allowed range (it was saturated or rejected)
  kWrongLength,      // a CAN frame whose length does not match its message
  kUnknownId,        // a CAN id not in the database
  kParseError,       // malformed text input (log line, DBC, TOML, CSV)
  kUnavailable,      // the backend or resource does not exist here (e.g. no CAN in the kernel)
  kIoError,          // a system call or device failed
  kBufferTooSmall,   // the caller's buffer cannot hold the result
  kBusError,         // the CAN controller reported an error frame
  kNotFound,         // a named thing (interface, file, key) does not exist
  kFull,             // a fixed-capacity queue or table is full; the item was not stored
  kNotAvailable,     // a J1939 "not available" raw value was received
  kSignalError,      // a J1939 "error indicator" raw value was received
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
    case Status::kNotAvailable: return "not available";
    case Status::kSignalError: return "signal error";
  }
  return "unknown status";
}

// A value or the reason there is none. T must be default-constructible and trivially
// copyable enough for the core (no heap).
template <typename T>
class Result {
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
