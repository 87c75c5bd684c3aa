// A line of text with decimal and hex numbers, written through semihosting on the ECU (no
// printf: it reaches malloc on newlib) and to standard output on the host, so that the self-tests
// print the same lines on both. For emulation images and their host twins only.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__arm__)
#include "firmware/target/semihosting.hpp"
#else
#include <cstdio>
#endif

namespace busrange::target {

inline void write_text(const char* s) {
#if defined(__arm__)
  semihost_write(s);
#else
  std::fputs(s, stdout);
#endif
}

class Line {
 public:
  Line& text(const char* s) {
    while (*s != '\0' && n_ + 1 < sizeof buffer_) buffer_[n_++] = *s++;
    buffer_[n_] = '\0';
    return *this;
  }
  Line& decimal(std::uint32_t v) {
    char digits[11];
    int count = 0;
    do {
      digits[count++] = static_cast<char>('0' + v % 10u);
      v /= 10u;
    } while (v != 0u);
    char s[11];
    for (int i = 0; i < count; ++i) s[i] = digits[count - 1 - i];
    s[count] = '\0';
    return text(s);
  }
  Line& hex(std::uint32_t v) {
    char s[9];
    for (int i = 0; i < 8; ++i) s[i] = "0123456789abcdef"[(v >> (28 - 4 * i)) & 0xFu];
    s[8] = '\0';
    return text(s);
  }
  void write() {
    text("\n");
    write_text(buffer_);
    n_ = 0;
  }

 private:
  char buffer_[160] = {};
  std::size_t n_ = 0;
};

}  // namespace busrange::target
