// QueueCanBus: a CanBus fed in process, frame by frame, in virtual time. A frame is received
// once the cursor has reached its timestamp; sent frames (the app's Est_* outputs) are
// counted and dropped. For runs streamed from the virtual bus straight into the app, with no
// log on disk (busrange demo's range run).
#pragma once

#include <cstdint>
#include <deque>

#include "hal/can_bus.hpp"

namespace busrange::hal {

class QueueCanBus final : public CanBus {
 public:
  void push(const CanFrame& f) { queue_.push_back(f); }
  void set_cursor(std::int64_t now_us) { cursor_us_ = now_us; }
  std::size_t pending() const { return queue_.size(); }
  std::uint64_t sent() const { return sent_; }

 private:
  Status do_send(const CanFrame&) override {
    ++sent_;
    return Status::kOk;
  }
  Status do_receive(CanFrame& f, std::uint32_t) override {
    if (queue_.empty() || queue_.front().timestamp_us > cursor_us_) return Status::kWouldBlock;
    f = queue_.front();
    queue_.pop_front();
    return Status::kOk;
  }
  Status do_set_filters(Span<const CanFilter>) override { return Status::kOk; }

  std::deque<CanFrame> queue_;
  std::int64_t cursor_us_ = 0;
  std::uint64_t sent_ = 0;
};

}  // namespace busrange::hal
