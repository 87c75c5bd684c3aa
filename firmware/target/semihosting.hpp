// ARM semihosting: console output, exit status and host files for images run under QEMU.
// For test and emulation images only: on silicon without a debugger `bkpt 0xAB` is a
// HardFault, so the firmware proper never calls this (the real-time image has none of it).
#pragma once

#include <cstddef>
#include <cstdint>

namespace busrange::target {

void semihost_write(const char* text);
[[noreturn]] void semihost_exit(int status);

// Host files (SYS_OPEN, SYS_READ, SYS_WRITE, SYS_CLOSE). semihost_open returns a handle or
// -1; mode is the ISO C fopen mode index (0 "r", 1 "rb", 4 "w", 5 "wb").
inline constexpr std::uint32_t kOpenReadBinary = 1;
inline constexpr std::uint32_t kOpenWriteBinary = 5;
int semihost_open(const char* path, std::uint32_t mode);
// Bytes read (0 at the end of the file), or -1 on an error.
int semihost_read(int handle, void* buffer, std::size_t size);
// True if every byte was written.
bool semihost_write_file(int handle, const void* data, std::size_t size);
bool semihost_close(int handle);
// The command line QEMU was given (-semihosting-config ...,arg=A,arg=B: "A B"), NUL-terminated
// in `buffer`. False if there is none or it does not fit.
bool semihost_command_line(char* buffer, std::size_t size);

}  // namespace busrange::target
