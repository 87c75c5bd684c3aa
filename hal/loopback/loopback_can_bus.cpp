#include "hal/loopback/loopback_can_bus.hpp"

namespace busrange::hal {

Status LoopbackCanBusBase::enqueue(const CanFrame& frame) {
  // Filters act on arrival, as in a controller or the kernel: a rejected frame never
  // takes queue space.
  if (!filters_.accepts(frame)) return Status::kOk;
  if (count_ == capacity_) {
    ++overruns_;
    return Status::kFull;
  }
  queue_[(head_ + count_) % capacity_] = frame;
  ++count_;
  return Status::kOk;
}

Status LoopbackCanBusBase::inject_received(const CanFrame& frame) { return enqueue(frame); }

Status LoopbackCanBusBase::do_send(const CanFrame& frame) {
  CanFrame stamped = frame;
  if (clock_ != nullptr) stamped.timestamp_us = clock_->now_us();
  return peer_->enqueue(stamped);
}

Status LoopbackCanBusBase::do_receive(CanFrame& frame, std::uint32_t timeout_us) {
  if (count_ == 0) return timeout_us == 0 ? Status::kWouldBlock : Status::kTimeout;
  frame = queue_[head_];
  head_ = (head_ + 1) % capacity_;
  --count_;
  return frame.error ? Status::kBusError : Status::kOk;
}

}  // namespace busrange::hal
