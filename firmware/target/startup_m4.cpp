// Start-up for the Cortex-M4F: vector table, reset handler (copy .data, zero .bss,
// enable the FPU, run the static constructors), then ecu_main() (C++ may not call
// main); its return value leaves through semihosting (test images under QEMU). The stack is
// painted first (stack_paint.hpp).
#include <cstdint>

#include "firmware/target/semihosting.hpp"
#include "firmware/target/stack_paint.hpp"

extern "C" {
extern std::uint32_t _stack_top, _data_start, _data_end, _data_load, _bss_start, _bss_end;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int ecu_main();
void Reset_Handler();
void Default_Handler();
// The real-time image's 10 ms interrupt (realtime_main.cpp); elsewhere SysTick never interrupts.
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));
}

void Default_Handler() { busrange::target::semihost_exit(100); }  // any fault: a failing status

void Reset_Handler() {
  // Paint from the end of .bss to 32 bytes below this frame's stack pointer. The loop runs
  // before .bss is zeroed, but paints above it only.
  {
    std::uint32_t sp = 0;
    asm volatile("mov %0, sp" : "=r"(sp));
    for (volatile std::uint32_t* p = &_bss_end; reinterpret_cast<std::uint32_t>(p) + 32u < sp;) *p++ = busrange::target::kStackPaint;
  }
  for (std::uint32_t *src = &_data_load, *dst = &_data_start; dst < &_data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &_bss_start; dst < &_bss_end;) *dst++ = 0;
#if defined(__ARM_FP)
  // CPACR: full access to CP10 and CP11 (the FPU) before any floating-point instruction.
  // (A core without an FPU, the M3 of the arm-m3 preset, has no CPACR.)
  volatile std::uint32_t* const cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  *cpacr = *cpacr | (0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");
#endif
  for (auto fn = __init_array_start; fn < __init_array_end; ++fn) (*fn)();
  busrange::target::semihost_exit(ecu_main());
}

busrange::target::StackReport busrange::target::stack_report() {
  StackReport r;
  const auto bottom = reinterpret_cast<std::uint32_t>(&_bss_end);
  const auto top = reinterpret_cast<std::uint32_t>(&_stack_top);
  r.size_bytes = top - bottom;
  r.static_ram_bytes = bottom - reinterpret_cast<std::uint32_t>(&_data_start);
  const volatile std::uint32_t* p = &_bss_end;
  while (reinterpret_cast<std::uint32_t>(p) < top && *p == kStackPaint) ++p;
  r.overflowed = p == &_bss_end;
  r.used_bytes = top - reinterpret_cast<std::uint32_t>(p);
  return r;
}

__attribute__((noinline)) void busrange::target::stack_repaint() {
  std::uint32_t sp = 0;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile std::uint32_t* p = &_bss_end; reinterpret_cast<std::uint32_t>(p) + 32u < sp;) *p++ = kStackPaint;
}

// Initial stack pointer, reset, then the fault handlers (NMI .. PendSV) and SysTick.
__attribute__((section(".vectors"), used)) void (*const kVectorTable[16])() = {
    reinterpret_cast<void (*)()>(&_stack_top), Reset_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, nullptr, nullptr, nullptr, nullptr,
    Default_Handler, Default_Handler, nullptr, Default_Handler, SysTick_Handler};
