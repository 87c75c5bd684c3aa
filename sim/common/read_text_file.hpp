// Reads a whole text file (host tools: cycles, vehicle and plant files).
#pragma once

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace busrange::sim {

// On failure returns false and sets `error` to "path: cannot open: <reason>".
inline bool read_text_file(const std::string& path, std::string& text, std::string& error) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::ostringstream buffer;
  buffer << file.rdbuf();
  text = buffer.str();
  return true;
}

}  // namespace busrange::sim
