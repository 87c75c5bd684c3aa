// SteadyClock: CLOCK_MONOTONIC, the Clock of programs that run in real time on Linux.
// Host-only.
#pragma once

#include <time.h>

#include "hal/clock.hpp"

namespace busrange::hal {

class SteadyClock final : public Clock {
 private:
  std::int64_t do_now_us() override {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);  // cannot fail for CLOCK_MONOTONIC
    return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
  }
};

}  // namespace busrange::hal
