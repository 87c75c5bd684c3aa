// A minimal JSON object writer for --json summaries (nested objects and arrays of
// numbers, strings and booleans). Numbers are written with 10 significant digits;
// non-finite numbers become null, so the output always parses.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace busrange::cli {

class JsonWriter {
 public:
  JsonWriter& begin(const char* key = nullptr) {
    comma_and_key(key);
    out_ += '{';
    first_ = true;
    return *this;
  }
  JsonWriter& end() {
    out_ += '}';
    first_ = false;
    return *this;
  }
  JsonWriter& num(const char* key, double v) {
    comma_and_key(key);
    if (!std::isfinite(v)) {
      out_ += "null";
    } else {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.10g", v);
      out_ += buf;
    }
    return *this;
  }
  JsonWriter& str(const char* key, const std::string& v) {
    comma_and_key(key);
    out_ += '"';
    for (char c : v) {
      if (c == '"' || c == '\\') {
        out_ += '\\';
        out_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        out_ += buf;
      } else {
        out_ += c;
      }
    }
    out_ += '"';
    return *this;
  }
  JsonWriter& boolean(const char* key, bool v) {
    comma_and_key(key);
    out_ += v ? "true" : "false";
    return *this;
  }
  JsonWriter& begin_array(const char* key = nullptr) {
    comma_and_key(key);
    out_ += '[';
    first_ = true;
    return *this;
  }
  JsonWriter& end_array() {
    out_ += ']';
    first_ = false;
    return *this;
  }
  // A value already written as JSON (another writer's text()).
  JsonWriter& raw(const char* key, const std::string& json) {
    comma_and_key(key);
    out_ += json;
    return *this;
  }
  const std::string& text() const { return out_; }

 private:
  void comma_and_key(const char* key) {
    if (!first_) out_ += ',';
    first_ = false;
    if (key) {
      out_ += '"';
      out_ += key;  // keys are identifiers chosen in code: no escaping needed
      out_ += "\":";
    }
  }
  std::string out_;
  bool first_ = true;
};

}  // namespace busrange::cli
