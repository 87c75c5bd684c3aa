// Stack painting: Reset_Handler (startup_m4.cpp) fills the stack, from the end of .bss to just
// below its own frame, with kStackPaint before anything else runs; stack_report() finds the
// lowest word no longer painted: the stack's high-water mark since reset. The only interrupt
// (SysTick, in the real-time image) runs on the same stack, so its frames are in the mark too.
#pragma once

#include <cstdint>

namespace busrange::target {

inline constexpr std::uint32_t kStackPaint = 0xDEADBEEFu;

struct StackReport {
  std::uint32_t size_bytes = 0;        // the stack's room: RAM top - end of .bss
  std::uint32_t used_bytes = 0;        // high-water mark (RAM top - lowest written word)
  std::uint32_t static_ram_bytes = 0;  // .data + .bss
  bool overflowed = false;             // not a painted word left: the stack reached .bss
};

StackReport stack_report();
// Paints the stack again below the caller's frame: a later stack_report() then gives the
// high-water mark of what ran after this call (e.g. the ticks, apart from the start-up).
void stack_repaint();

}  // namespace busrange::target
