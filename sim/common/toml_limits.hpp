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
  // The nesting at a point: the brackets open there (across lines: multi-line arrays) plus the
  // dotted-key separators of the keys that lead to it, in a header, a top-level key or a key of
  // an inline table at any depth ({a.b.c = 1} nests as deep as [a.b.c]; a 32,700-segment one
  // crashed the parser on a 1 MiB stack). Beyond kTomlMaxDepth the text is refused, so the
  // stack of open brackets never holds more.
  struct Open {
    char bracket;  // '[' or '{'
    int dots;      // `dots` when it opened: what its elements and keys start from
  };
  Open stack[kTomlMaxDepth + 1] = {};
  int open = 0;
  std::size_t line_no = 1, line_start = 0;
  char quote = 0;
  bool comment = false;
  int dots = 0;           // dotted-key separators of the keys leading here
  bool header = false;    // the line is a [table] header
  bool in_key = true;     // in a key, not a value (a number's '.' is not a key separator)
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
      dots = open > 0 ? stack[open - 1].dots : 0;
      in_key = open == 0 || stack[open - 1].bracket == '{';
      header = line_begun = false;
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
      case '{':
        stack[open++] = Open{c, dots};
        in_key = c == '{' || header;
        break;
      case ']':
      case '}':
        if (open > 0) dots = stack[--open].dots;
        in_key = header && open > 0;
        break;
      case ',':
        if (open > 0) {
          dots = stack[open - 1].dots;  // the next element or key starts afresh
          in_key = stack[open - 1].bracket == '{';
        }
        break;
      case '=': in_key = false; break;
      case '.':
        if (in_key) ++dots;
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
