// QueueCanBus: a CanBus fed in process, frame by frame, in virtual time. A frame is received
// once the cursor has reached its timestamp; sent frames (the app's Est_* outputs) are
// counted and dropped. For runs streamed from the virtual bus straight into the app, with no
// log on disk (busrange demo's range run, the accuracy, matrix and soak harnesses). Host only.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <utility>

#include "hal/can_bus.hpp"

namespace busrange::hal {

class QueueCanBus final : public CanBus {
 public:
  void push(const CanFrame& f) { queue_.push_back(f); }
  void set_cursor(std::int64_t now_us) { cursor_us_ = now_us; }
  std::size_t pending() const { return queue_.size(); }
  void drop_front() { queue_.pop_front(); }
  std::uint64_t sent() const { return sent_; }
  // Called with each frame the app receives (it must not allocate: it runs inside the tick).
  void set_on_delivered(std::function<void(const CanFrame&)> f) { on_delivered_ = std::move(f); }

 private:
  Status do_send(const CanFrame&) override {
    ++sent_;
    return Status::kOk;
  }
  Status do_receive(CanFrame& f, std::uint32_t) override {
    if (queue_.empty() || queue_.front().timestamp_us > cursor_us_) return Status::kWouldBlock;
    f = queue_.front();
    queue_.pop_front();
    if (on_delivered_) on_delivered_(f);
    return Status::kOk;
  }
  Status do_set_filters(Span<const CanFilter>) override { return Status::kOk; }

  std::deque<CanFrame> queue_;
  std::function<void(const CanFrame&)> on_delivered_;
  std::int64_t cursor_us_ = 0;
  std::uint64_t sent_ = 0;
};

}  // namespace busrange::hal
