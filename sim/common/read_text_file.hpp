// Reads a whole text file (host tools: cycles, vehicle and plant files).
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "firmware/common/status.hpp"

namespace busrange::sim {

// What a text file may hold unless its reader says less (a truth CSV of days at a row a second
// is tens of MB): /dev/zero, a FIFO that never ends or a mistaken binary stops here instead of
// filling memory.
inline constexpr std::size_t kTextFileMaxBytes = std::size_t{1} << 30;

// Returns: kOk; kNotFound (no such file); kIoError (cannot open or read it, or it is a
// folder: an ifstream reads one as empty, which would pass for a file of defaults);
// kParseError (it holds more than `max_bytes`; what was read is not kept). On failure sets
// `error` to "path: cannot open: <reason>", "path: cannot read" or "path: file larger than
// N MiB, the limit for this kind of file".
inline Status read_text_file(const std::string& path, std::string& text, std::string& error,
                             std::size_t max_bytes = kTextFileMaxBytes) {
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
  std::string content;
  char chunk[1 << 16];
  while (file.read(chunk, sizeof chunk) || file.gcount() > 0) {
    const auto got = static_cast<std::size_t>(file.gcount());
    if (content.size() + got > max_bytes) {
      error = path + ": file larger than " + std::to_string(max_bytes >> 20) + " MiB, the limit for this kind of file";
      return Status::kParseError;
    }
    content.append(chunk, got);
    if (file.eof()) break;
  }
  if (file.bad()) {
    error = path + ": cannot read";
    return Status::kIoError;
  }
  text = std::move(content);
  return Status::kOk;
}

}  // namespace busrange::sim
