// Instructions of a call on the ECU, for the self-tests' measure builds (the ECU only, under
// qemu-system-arm -icount shift=10): with -icount QEMU's clock follows the executed
// instructions, so SysTick's 24-bit down-counter (ARMv7-M: CSR, RVR, CVR) counts them, a
// calibrated number of ticks each. Calibrated against an empty call and one of 1000 nops more.
// The mean is taken without a 64-bit divide (no __aeabi_uldivmod in a fixed-point image).
#pragma once

#include <cstdint>

namespace selftest {

class InstructionMeter {
 public:
  // Starts SysTick and calibrates it with `empty(i)` and `thousand_nops(i)`. False: SysTick does
  // not count (not run under -icount).
  template <typename Empty, typename Nops>
  bool calibrate(Empty empty, Nops thousand_nops) {
    kSysTick[1] = kMask;  // reload
    kSysTick[2] = 0u;     // clear the current value
    kSysTick[0] = 5u;     // enable, processor clock, no interrupt
    overhead_ = 0xFFFFFFFFu;
    per_1000_ = 0xFFFFFFFFu;
    for (int i = 0; i < 16; ++i) {
      const std::uint32_t e = ticks([&] { empty(i); });
      const std::uint32_t n = ticks([&] { thousand_nops(i); });
      overhead_ = e < overhead_ ? e : overhead_;
      per_1000_ = n - e < per_1000_ ? n - e : per_1000_;
    }
    return per_1000_ != 0u && per_1000_ != 0xFFFFFFFFu;
  }

  // The instructions `call()` executes, the measuring overhead taken off.
  template <typename Call>
  std::uint32_t instructions(Call call) const {
    const std::uint32_t t = ticks(call);
    const std::uint32_t net = t > overhead_ ? t - overhead_ : 0u;
    return (net * 1000u + per_1000_ / 2u) / per_1000_;  // 32-bit: net < 2^22
  }

  std::uint32_t per_1000() const { return per_1000_; }
  std::uint32_t overhead() const { return overhead_; }

 private:
  static inline volatile std::uint32_t* const kSysTick = reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
  static constexpr std::uint32_t kMask = 0x00FFFFFFu;

  template <typename Call>
  static std::uint32_t ticks(Call call) {
    const std::uint32_t t0 = kSysTick[2];
    call();
    const std::uint32_t t1 = kSysTick[2];
    return (t0 - t1) & kMask;
  }

  std::uint32_t overhead_ = 0;
  std::uint32_t per_1000_ = 1;
};

// Mean and max of a run of counts.
struct MeanMax {
  std::uint64_t sum = 0;
  std::uint32_t n = 0;
  std::uint32_t max = 0;
  void add(std::uint32_t v) {
    sum += v;
    ++n;
    max = v > max ? v : max;
  }
  // Both divided by 8 first: 32-bit operands (up to 2^35 summed instructions; exact for a
  // count that 8 divides).
  std::uint32_t mean() const { return n < 8 ? 0u : static_cast<std::uint32_t>(sum >> 3) / (n >> 3); }
};

}  // namespace selftest
