// Start-up for the Cortex-M4F: vector table, reset handler (copy .data, zero .bss,
// enable the FPU, run the static constructors), then ecu_main() (C++ may not call
// main); its return value leaves through semihosting (test images under QEMU).
#include <cstdint>

#include "firmware/target/semihosting.hpp"

extern "C" {
extern std::uint32_t _stack_top, _data_start, _data_end, _data_load, _bss_start, _bss_end;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int ecu_main();
void Reset_Handler();
void Default_Handler();
}

void Default_Handler() { busrange::target::semihost_exit(100); }  // any fault: a failing status

void Reset_Handler() {
  for (std::uint32_t *src = &_data_load, *dst = &_data_start; dst < &_data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &_bss_start; dst < &_bss_end;) *dst++ = 0;
  // CPACR: full access to CP10 and CP11 (the FPU) before any floating-point instruction.
  volatile std::uint32_t* const cpacr = reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
  *cpacr = *cpacr | (0xFu << 20);
  asm volatile("dsb\n isb" ::: "memory");
  for (auto fn = __init_array_start; fn < __init_array_end; ++fn) (*fn)();
  busrange::target::semihost_exit(ecu_main());
}

// Initial stack pointer, reset, then the fault handlers (NMI .. SysTick).
__attribute__((section(".vectors"), used)) void (*const kVectorTable[16])() = {
    reinterpret_cast<void (*)()>(&_stack_top), Reset_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, nullptr, nullptr, nullptr, nullptr,
    Default_Handler, Default_Handler, nullptr, Default_Handler, Default_Handler};
