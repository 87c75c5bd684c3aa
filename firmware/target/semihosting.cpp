#include "firmware/target/semihosting.hpp"

#include <cstdint>

namespace busrange::target {
namespace {

constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysExitExtended = 0x20;  // AArch32 SYS_EXIT only gives 0 or 1
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

std::uint32_t semihost_call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void semihost_write(const char* text) { semihost_call(kSysWrite0, text); }

void semihost_exit(int status) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  semihost_call(kSysExitExtended, block);
  for (;;) {
  }
}

}  // namespace busrange::target
