// ARM semihosting: console output and exit status for images run under QEMU.
// For test images only: on silicon without a debugger `bkpt 0xAB` is a HardFault, so
// the firmware proper never calls this.
#pragma once

namespace busrange::target {

void semihost_write(const char* text);
[[noreturn]] void semihost_exit(int status);

}  // namespace busrange::target
