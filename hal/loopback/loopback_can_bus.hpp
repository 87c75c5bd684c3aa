// LoopbackCanBus: an in-memory CAN bus with a fixed-capacity receive queue and no heap
// (builds for the ECU). Alone, what it sends it receives; two connected with
// connect_to() form a wire, each receiving what the other sends (like two SocketCAN
// sockets on one vcan, which do not see their own frames).
//
// Single-threaded: nothing can arrive while a caller waits, so Receive with a timeout
// on an empty queue returns kTimeout at once.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hal/can_bus.hpp"
#include "hal/clock.hpp"

namespace busrange::hal {

class LoopbackCanBusBase : public CanBus {
 public:
  // Both directions: this bus's frames go to `peer` and the peer's to this bus.
  void connect_to(LoopbackCanBusBase& peer) {
    peer_ = &peer;
    peer.peer_ = this;
  }

  // Puts a frame into this bus's receive queue as if it came off the wire, without
  // the Send checks: error frames and malformed input for tests.
  // Returns: kOk; kFull (queue full, frame dropped and counted).
  Status inject_received(const CanFrame& frame);

  std::size_t pending() const { return count_; }
  // Frames lost because this bus's receive queue was full (a controller's overrun).
  std::uint32_t overruns() const { return overruns_; }

 protected:
  // `clock` (optional) stamps sent frames; without it they keep their own timestamp.
  LoopbackCanBusBase(CanFrame* storage, std::size_t capacity, Clock* clock)
      : queue_(storage), capacity_(capacity), clock_(clock), peer_(this) {}

 private:
  Status do_send(const CanFrame& frame) override;
  Status do_receive(CanFrame& frame, std::uint32_t timeout_us) override;
  Status do_set_filters(Span<const CanFilter> filters) override { return filters_.set(filters); }

  Status enqueue(const CanFrame& frame);

  CanFrame* queue_;
  std::size_t capacity_;
  Clock* clock_;
  LoopbackCanBusBase* peer_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  std::uint32_t overruns_ = 0;
  FilterSet filters_;
};

template <std::size_t kCapacity>
class LoopbackCanBus final : public LoopbackCanBusBase {
  static_assert(kCapacity > 0, "a loopback bus needs room for one frame");

 public:
  explicit LoopbackCanBus(Clock* clock = nullptr)
      : LoopbackCanBusBase(storage_, kCapacity, clock) {}

 private:
  CanFrame storage_[kCapacity];
};

}  // namespace busrange::hal
