// Clock: monotonic time in microseconds. Heap-free: builds for the ECU.
#pragma once

#include <cstdint>

namespace busrange::hal {

class Clock {
 public:
  // Microseconds since an arbitrary origin; never goes backwards.
  std::int64_t now_us() { return do_now_us(); }

 private:
  virtual std::int64_t do_now_us() = 0;

 protected:
  // Never deleted through the interface: no virtual destructor, so no deleting destructor that
  // names operator delete (the ECU links none). A backend's own destructor is public.
  ~Clock() = default;
};

// A clock that moves only when told: unit tests and simulations in virtual time.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t start_us = 0) : now_us_(start_us) {}
  // Moves time forward; a time in the past is ignored (the clock stays monotonic).
  void set(std::int64_t now_us) {
    if (now_us > now_us_) now_us_ = now_us;
  }
  void advance(std::int64_t delta_us) {
    if (delta_us > 0) now_us_ += delta_us;
  }

 private:
  std::int64_t do_now_us() override { return now_us_; }
  std::int64_t now_us_;
};

}  // namespace busrange::hal
