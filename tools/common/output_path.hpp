// Output paths of the host tools: an output must never destroy an input. Refused before
// anything is opened: an output that is one of the inputs (the same file by any name), and
// an output that exists but is not a regular file (a device node or a folder: writing or
// renaming over it would replace or corrupt it). "-" (standard output) and an empty path
// (no output) pass.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <string>

namespace busrange::cli {

// Returns true if `output` may be written; otherwise false with `error` set to what is wrong.
inline bool output_path_is_safe(const std::string& output, std::initializer_list<std::string> inputs,
                                std::string& error) {
  if (output.empty() || output == "-") return true;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(output, ec);
  if (!fs::exists(st)) return true;  // a new file (a missing folder is the writer's error)
  if (!fs::is_regular_file(st)) {
    error = output + ": exists and is not a regular file; refusing to write over it";
    return false;
  }
  for (const std::string& input : inputs) {
    if (input.empty() || input == "-") continue;
    std::error_code same_ec;
    if (fs::equivalent(output, input, same_ec)) {
      error = output + ": is also an input (" + input + "); refusing to overwrite it";
      return false;
    }
  }
  return true;
}

}  // namespace busrange::cli
