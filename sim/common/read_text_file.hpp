// Reads a whole text file (host tools: cycles, vehicle and plant files).
#pragma once

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/common/status.hpp"

namespace busrange::sim {

// Returns: kOk; kNotFound (no such file); kIoError (cannot open or read it, or it is a
// folder: an ifstream reads one as empty, which would pass for a file of defaults). On
// failure sets `error` to "path: cannot open: <reason>" (or "path: cannot read").
inline Status read_text_file(const std::string& path, std::string& text, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = path + ": cannot open: it is a folder, not a file";
    return Status::kIoError;
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    const int err = errno;
    error = path + ": cannot open: " + std::strerror(err);
    return err == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  std::ostringstream buffer;
  buffer << file.rdbuf();
  if (file.bad()) {
    error = path + ": cannot read";
    return Status::kIoError;
  }
  text = buffer.str();
  return Status::kOk;
}

}  // namespace busrange::sim
