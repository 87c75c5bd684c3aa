// What the ECU self-tests share: a line of text (firmware/target/text_line.hpp: standard output on
// the host, semihosting on the ECU), and FNV-1a over the bytes
// of a value, so that the host's and the ECU's lines can be compared as text.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/target/text_line.hpp"

using busrange::target::Line;
using busrange::target::write_text;

inline std::uint32_t fnv1a(std::uint32_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 16777619u;
  return h;
}

template <typename T>
std::uint32_t hash_value(std::uint32_t h, T v) {
  return fnv1a(h, &v, sizeof v);
}
