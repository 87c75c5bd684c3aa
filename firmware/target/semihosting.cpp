#include "firmware/target/semihosting.hpp"

#include <cstdint>

namespace busrange::target {
namespace {

constexpr std::uint32_t kSysOpen = 0x01;
constexpr std::uint32_t kSysClose = 0x02;
constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysWrite = 0x05;
constexpr std::uint32_t kSysRead = 0x06;
constexpr std::uint32_t kSysGetCmdline = 0x15;
constexpr std::uint32_t kSysExitExtended = 0x20;  // AArch32 SYS_EXIT only gives 0 or 1
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

std::uint32_t semihost_call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

std::uint32_t length_of(const char* s) {
  std::uint32_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

}  // namespace

void semihost_write(const char* text) { semihost_call(kSysWrite0, text); }

void semihost_exit(int status) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  semihost_call(kSysExitExtended, block);
  for (;;) {
  }
}

int semihost_open(const char* path, std::uint32_t mode) {
  const std::uint32_t block[3] = {reinterpret_cast<std::uint32_t>(path), mode, length_of(path)};
  return static_cast<int>(semihost_call(kSysOpen, block));
}

int semihost_read(int handle, void* buffer, std::size_t size) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), reinterpret_cast<std::uint32_t>(buffer),
                                  static_cast<std::uint32_t>(size)};
  const std::uint32_t not_read = semihost_call(kSysRead, block);  // the bytes NOT read
  if (not_read > size) return -1;
  return static_cast<int>(size - not_read);
}

bool semihost_write_file(int handle, const void* data, std::size_t size) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), reinterpret_cast<std::uint32_t>(data),
                                  static_cast<std::uint32_t>(size)};
  return semihost_call(kSysWrite, block) == 0;  // the bytes NOT written
}

bool semihost_close(int handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return semihost_call(kSysClose, block) == 0;
}

bool semihost_command_line(char* buffer, std::size_t size) {
  std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(buffer), static_cast<std::uint32_t>(size)};
  return semihost_call(kSysGetCmdline, block) == 0;
}

}  // namespace busrange::target
