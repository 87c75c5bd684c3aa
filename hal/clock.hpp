// Clock: monotonic time in microseconds. Heap-free: builds for the ECU.
#pragma once

#include <cstdint>

namespace busrange::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  // Microseconds since an arbitrary origin; never goes backwards.
  std::int64_t NowMicros() { return DoNowMicros(); }

 private:
  virtual std::int64_t DoNowMicros() = 0;
};

// A clock that moves only when told: unit tests and simulations in virtual time.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::int64_t start_us = 0) : now_us_(start_us) {}
  // Moves time forward; a time in the past is ignored (the clock stays monotonic).
  void Set(std::int64_t now_us) {
    if (now_us > now_us_) now_us_ = now_us;
  }
  void Advance(std::int64_t delta_us) {
    if (delta_us > 0) now_us_ += delta_us;
  }

 private:
  std::int64_t DoNowMicros() override { return now_us_; }
  std::int64_t now_us_;
};

}  // namespace busrange::hal
