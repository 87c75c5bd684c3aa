// A line of text with decimal and hex numbers, written through semihosting: no printf (it
// reaches malloc on newlib). For emulation images only.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/target/semihosting.hpp"

namespace busrange::target {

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
    semihost_write(buffer_);
    n_ = 0;
  }

 private:
  char buffer_[160] = {};
  std::size_t n_ = 0;
};

}  // namespace busrange::target
