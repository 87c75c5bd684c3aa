// What the ECU self-tests share: a line of text to standard output on the host and through
// semihosting on the ECU (no printf: it reaches malloc on newlib), and FNV-1a over the bytes
// of a value, so that the host's and the ECU's lines can be compared as text.
#pragma once

#include <cstddef>
#include <cstdint>

#if defined(__arm__)
#include "firmware/target/semihosting.hpp"
inline void write_text(const char* s) { busrange::target::semihost_write(s); }
#else
#include <cstdio>
inline void write_text(const char* s) { std::fputs(s, stdout); }
#endif

inline std::uint32_t fnv1a(std::uint32_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 16777619u;
  return h;
}

template <typename T>
std::uint32_t hash_value(std::uint32_t h, T v) {
  return fnv1a(h, &v, sizeof v);
}

// Appends text or an unsigned number (decimal or 8 hex digits) to a line.
class Line {
 public:
  Line& text(const char* s) {
    while (*s != '\0' && n_ + 1 < sizeof buffer_) buffer_[n_++] = *s++;
    buffer_[n_] = '\0';
    return *this;
  }
  Line& decimal(std::uint32_t v) {
    char digits[10];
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
  char buffer_[128] = {};
  std::size_t n_ = 0;
};
