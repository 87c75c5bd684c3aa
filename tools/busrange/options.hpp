// Option checks for the command line. CLI11's Range lets NaN through (every comparison
// with NaN is false) and its unsigned options take "-1" as 2^64-1, so numbers are checked
// here on the text, before conversion: finite, and within a stated physical range.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

namespace busrange::cli {

// A finite number in [lo, hi].
inline CLI::Validator finite_in(double lo, double hi) {
  const std::string bounds = "[" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, bounds](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end == text.c_str() || *end != '\0') return "not a number: " + text;
        if (!std::isfinite(v)) return "not a finite number: " + text;
        if (v < lo || v > hi) return text + " is outside " + bounds;
        return {};
      },
      "FINITE in " + bounds);
}

// A whole number in [lo, hi] (no sign wrap, no fraction, no exponent).
inline CLI::Validator whole_in(long long lo, long long hi) {
  const std::string bounds = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, bounds](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || end == text.c_str() || *end != '\0') return "not a whole number: " + text;
        if (errno == ERANGE || v < lo || v > hi) return text + " is outside " + bounds;
        return {};
      },
      "INT in " + bounds);
}

}  // namespace busrange::cli
