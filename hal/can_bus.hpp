// CanBus: send and receive CAN frames. A non-virtual public API over private virtual
// Do... functions (Pigweed style): the public functions check arguments once for every
// backend, the backends only move frames. Heap-free: builds for the ECU.
//
// Backends: LoopbackCanBus (hal/loopback, ECU and tests), SocketCanBus (hal/linux),
// ReplayCanBus (hal/replay, a candump log in virtual time).
#pragma once

#include <cstdint>

#include "firmware/common/span.hpp"
#include "firmware/common/status.hpp"
#include "hal/can_frame.hpp"

namespace busrange::hal {

class CanBus {
 public:

  // Queues one data or remote frame for transmission; does not wait.
  // Returns:
  //   kOk              queued (a loopback or replay bus: delivered or recorded)
  //   kInvalidArgument the frame fails validate_for_send (bad id, length, flags; error frame)
  //   kUnavailable     the bus is not open, or cannot carry the frame (FD on a classic bus)
  //   kFull            the transmit queue is full; try again later
  //   kIoError         the device or system call failed
  Status send(const CanFrame& frame) {
    const Status valid = validate_for_send(frame);
    return valid != Status::kOk ? valid : do_send(frame);
  }

  // Takes the next received frame that passes the filters, waiting up to timeout_us
  // (0: do not wait). `frame` is written only for kOk and kBusError.
  // Returns:
  //   kOk          a data or remote frame is in `frame`
  //   kBusError    an error frame (the controller's report) is in `frame`
  //   kWouldBlock  timeout_us == 0 and nothing is waiting
  //   kTimeout     timeout_us > 0 and nothing arrived in that time
  //   kEndOfStream a finite source (a replayed log) has no more frames
  //   kUnavailable the bus is not open
  //   kIoError     the device or system call failed
  Status receive(CanFrame& frame, std::uint32_t timeout_us) {
    return do_receive(frame, timeout_us);
  }
  Status try_receive(CanFrame& frame) { return receive(frame, 0); }

  // Replaces the acceptance filters; an empty list accepts every frame (the default).
  // Frames already received but not yet taken may still be delivered.
  // Returns:
  //   kOk              in effect
  //   kInvalidArgument more than kMaxFilters filters
  //   kUnavailable     the bus is not open
  //   kIoError         the device or system call failed
  Status set_filters(Span<const CanFilter> filters) {
    return filters.size() > kMaxFilters ? Status::kInvalidArgument : do_set_filters(filters);
  }

  // Frames that reached this bus but were lost before receive could take them (its receive
  // queue was full), since it was opened, as far as the backend can tell: SocketCAN's kernel
  // drops (SO_RXQ_OVFL). 0 for a backend that loses none. May wrap at 2^32: take differences.
  std::uint32_t frames_lost() const { return do_frames_lost(); }

 private:
  virtual std::uint32_t do_frames_lost() const { return 0; }
  virtual Status do_send(const CanFrame& frame) = 0;
  virtual Status do_receive(CanFrame& frame, std::uint32_t timeout_us) = 0;
  virtual Status do_set_filters(Span<const CanFilter> filters) = 0;

 protected:
  // Never deleted through the interface: no virtual destructor, so no deleting destructor that
  // names operator delete (the ECU links none). A backend's own destructor is public.
  ~CanBus() = default;
};

// A fixed set of filters with the CanBus semantics (empty: accept all); for backends that
// filter in software.
class FilterSet {
 public:
  // Returns: kOk; kInvalidArgument (more than kMaxFilters).
  Status set(Span<const CanFilter> filters) {
    if (filters.size() > kMaxFilters) return Status::kInvalidArgument;
    count_ = 0;
    for (const CanFilter& f : filters) filters_[count_++] = f;
    return Status::kOk;
  }
  bool accepts(const CanFrame& frame) const {
    if (count_ == 0 || frame.error) return true;
    for (std::size_t i = 0; i < count_; ++i) {
      if (matches(filters_[i], frame)) return true;
    }
    return false;
  }

 private:
  CanFilter filters_[kMaxFilters] = {};
  std::size_t count_ = 0;
};

}  // namespace busrange::hal
