// CandumpReader: streams frames from a candump log (plain or gzip-compressed, detected by
// its magic bytes), one buffer at a time: memory use does not grow with the file.
// A malformed line is reported (file:line: reason), counted and skipped; reading goes on.
// Host-only.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "firmware/common/status.hpp"
#include "hal/can_frame.hpp"

namespace busrange::hal {

class CandumpReader {
 public:
  struct Counters {
    std::uint64_t lines = 0;      // lines read, including blank and malformed ones
    std::uint64_t frames = 0;     // frames returned
    std::uint64_t malformed = 0;  // lines skipped as malformed
  };
  // Receives "path:line: reason" for each malformed line. The default prints the first
  // kDefaultReportLimit to stderr and then stays quiet (the counter keeps counting).
  using Diagnostics = std::function<void(const std::string& message)>;
  static constexpr std::uint64_t kDefaultReportLimit = 20;

  CandumpReader();
  ~CandumpReader();
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;

  // Opens a log; "-" is standard input. Closes any log open before.
  // Returns: kOk; kNotFound (no such file); kIoError (cannot open or read; see error()).
  Status open(const std::string& path);
  void close();
  bool is_open() const;

  // The next frame and the interface it was logged on (valid until the next call).
  // Returns: kOk; kEndOfStream (end of the log); kUnavailable (not open); kIoError (read
  // failed or the gzip stream is corrupt or truncated; see error()).
  Status next(CanFrame& frame, std::string_view& interface);
  Status next(CanFrame& frame) {
    std::string_view ignored;
    return next(frame, ignored);
  }

  void set_diagnostics(Diagnostics diagnostics) { diagnostics_ = std::move(diagnostics); }
  const Counters& counters() const { return counters_; }
  const std::string& path() const { return path_; }
  // Why the last kIoError/kNotFound: "path: reason" (open), "path:line: reason" (a read error:
  // the line it cut short).
  const std::string& error() const { return error_; }
  bool compressed() const { return compressed_; }

 private:
  struct Source;
  bool refill();  // false at end of input or on error (error_ set)
  void report(const char* reason);
  std::string where() const;

  std::unique_ptr<Source> source_;
  std::unique_ptr<char[]> buffer_;
  std::size_t begin_ = 0;  // first unread byte
  std::size_t end_ = 0;    // one past the last valid byte
  bool eof_ = false;
  bool skipping_long_line_ = false;
  std::size_t long_line_bytes_ = 0;  // of the line being skipped
  bool compressed_ = false;
  Counters counters_;
  std::string path_;
  std::string error_;
  Diagnostics diagnostics_;
};

}  // namespace busrange::hal
