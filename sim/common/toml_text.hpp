// What the TOML file loaders (vehicle, estimator configuration, plant) share: parsing a
// text within the limits of toml_limits.hpp, "file:line:col" locations, type names for
// messages, and writing a double so that it reads back the same. Host only (toml++).
#pragma once

#include <toml++/toml.h>

#include <charconv>
#include <string>

#include "sim/common/toml_limits.hpp"

namespace busrange::sim {

inline std::string location(const std::string& source, const toml::source_region& where) {
  return source + ":" + std::to_string(where.begin.line) + ":" + std::to_string(where.begin.column);
}

inline const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
  }
}

// Parses `text` into `root`; false with `error` = "source:line:col: what" on a text beyond
// the limits or malformed TOML.
inline bool parse_toml_text(const std::string& text, const std::string& source_name, toml::table& root,
                            std::string& error) {
  if (!toml_within_limits(text, source_name, error)) return false;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    error = location(source_name, e.source()) + ": " + std::string(e.description());
    return false;
  }
  return true;
}

// Shortest text that parses back to the same double, always with a '.' or an exponent so
// that TOML reads a float ("nan" and "inf" stay as they are).
inline std::string toml_float(double v) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  std::string s(buf, end);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

}  // namespace busrange::sim
