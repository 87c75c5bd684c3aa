// Limits on a TOML text before it reaches the parser (host tools: vehicle, plant and
// estimator files). toml++ recurses once per nesting level, so a table header nested
// 50,000 deep overflows the stack; a file of these kinds is shallow and small, so a text
// beyond these limits is refused with the line that crosses them.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace busrange::sim {

inline constexpr std::size_t kTomlMaxBytes = 4u << 20;  // 4 MiB: the biggest table file is ~10 kB
inline constexpr std::size_t kTomlMaxLineBytes = 65536;
inline constexpr int kTomlMaxDepth = 32;  // dotted-key segments plus open [ and {

// Returns true if `text` is within the limits; otherwise false with `error` set to
// "source:line: what".
inline bool toml_within_limits(const std::string& text, const std::string& source_name, std::string& error) {
  const auto fail = [&](std::size_t line, const std::string& what) {
    error = source_name + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what;
    return false;
  };
  if (text.size() > kTomlMaxBytes) {
    return fail(0, "file larger than " + std::to_string(kTomlMaxBytes >> 20) + " MiB (not a parameter file)");
  }
  int open = 0;  // [ and { open across lines (multi-line arrays)
  std::size_t line_no = 1, line_start = 0;
  char quote = 0;
  bool comment = false;
  int dots = 0;          // dotted-key separators on this line (in keys and headers only)
  bool header = false;   // the line is a [table] header
  bool in_value = false;  // after the line's '=' (a number's '.' is not a key separator)
  bool line_begun = false;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    const char c = i < text.size() ? text[i] : '\n';
    if (c == '\n') {
      if (i - line_start > kTomlMaxLineBytes) {
        return fail(line_no, "line longer than " + std::to_string(kTomlMaxLineBytes) + " bytes");
      }
      ++line_no;
      line_start = i + 1;
      comment = false;
      dots = 0;
      header = in_value = line_begun = false;
      if (quote == '"' || quote == '\'') quote = 0;  // an unterminated string: the parser says so
      continue;
    }
    if (comment) continue;
    if (!line_begun && c != ' ' && c != '\t' && c != '\r') {
      line_begun = true;
      header = c == '[' && open == 0;
    }
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;
      } else if (c == quote) {
        quote = 0;
      }
      continue;
    }
    switch (c) {
      case '#': comment = true; break;
      case '"':
      case '\'': quote = c; break;
      case '[':
      case '{': ++open; break;
      case ']':
      case '}': open = open > 0 ? open - 1 : 0; break;
      case '=': in_value = true; break;
      case '.':
        if (header || (open == 0 && !in_value)) ++dots;
        break;
      default: break;
    }
    if (open + dots > kTomlMaxDepth) {
      return fail(line_no, "nested deeper than " + std::to_string(kTomlMaxDepth) + " levels");
    }
  }
  return true;
}

}  // namespace busrange::sim
