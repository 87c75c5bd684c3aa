#include "hal/loopback/loopback_can_bus.hpp"

namespace busrange::hal {

Status LoopbackCanBusBase::Enqueue(const CanFrame& frame) {
  // Filters act on arrival, as in a controller or the kernel: a rejected frame never
  // takes queue space.
  if (!filters_.Accepts(frame)) return Status::kOk;
  if (count_ == capacity_) {
    ++overruns_;
    return Status::kFull;
  }
  queue_[(head_ + count_) % capacity_] = frame;
  ++count_;
  return Status::kOk;
}

Status LoopbackCanBusBase::InjectReceived(const CanFrame& frame) { return Enqueue(frame); }

Status LoopbackCanBusBase::DoSend(const CanFrame& frame) {
  CanFrame stamped = frame;
  if (clock_ != nullptr) stamped.timestamp_us = clock_->NowMicros();
  return peer_->Enqueue(stamped);
}

Status LoopbackCanBusBase::DoReceive(CanFrame& frame, std::uint32_t timeout_us) {
  if (count_ == 0) return timeout_us == 0 ? Status::kWouldBlock : Status::kTimeout;
  frame = queue_[head_];
  head_ = (head_ + 1) % capacity_;
  --count_;
  return frame.error ? Status::kBusError : Status::kOk;
}

}  // namespace busrange::hal
