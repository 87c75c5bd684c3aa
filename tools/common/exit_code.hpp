// Exit codes of the project's programs (busrange and busrange-ecu), as the README's table
// lists them. One definition, so that the two programs and their docs cannot drift apart.
#pragma once

#include <cstdio>

#include "firmware/common/status.hpp"

namespace busrange::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitFailed = 1,    // the job ran and its result is a failure (a check did not pass)
  kExitUsage = 2,     // bad command line
  kExitBadInput = 3,  // malformed input data (the message names the file and line)
  kExitIo = 4,        // a file or device could not be found, opened, read or written
};

// The exit code for a failed load: a file that cannot be found or read is an I/O error,
// anything else is malformed input.
constexpr ExitCode exit_code_for(Status s) {
  switch (s) {
    case Status::kOk: return kExitOk;
    case Status::kNotFound:
    case Status::kIoError:
    case Status::kUnavailable: return kExitIo;
    default: return kExitBadInput;
  }
}

// The exit code once standard output is flushed: a result that could not be written (a full
// disk, a closed pipe) is an I/O error, not a success.
inline int with_stdout_flushed(int code) {
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fputs("busrange: cannot write standard output\n", stderr);
    return code == kExitOk ? kExitIo : code;
  }
  return code;
}

}  // namespace busrange::cli
