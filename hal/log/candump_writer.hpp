// CandumpWriter: writes frames as candump -L log lines (see candump_format.hpp), buffered;
// a path ending in ".gz" is written gzip-compressed. A log stops at kMaxLogBytes of text (a
// clear error, kIoError), so that no option can fill a disk (16 h of the virtual bus is ~1 GB).
// Host-only.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "firmware/common/status.hpp"
#include "hal/can_frame.hpp"

namespace busrange::hal {

inline constexpr std::uint64_t kMaxLogBytes = std::uint64_t{8} << 30;  // 8 GiB of log text

class CandumpWriter {
 public:
  CandumpWriter();
  ~CandumpWriter();  // closes (errors then go unreported: call Close to see them)
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  // Creates or truncates `path`; "-" is standard output.
  // Returns: kOk; kNotFound (the folder does not exist); kIoError (see error()).
  Status open(const std::string& path);

  // Returns: kOk; kUnavailable (not open); kInvalidArgument (the frame or the interface
  // name cannot be written, see candump::format_line); kIoError (also beyond kMaxLogBytes).
  Status write(const CanFrame& frame, std::string_view interface);

  // Writes out what is buffered. Returns: kOk; kUnavailable (not open); kIoError.
  Status flush();
  // Flushes and closes. Returns: kOk (also when nothing was open); kIoError.
  Status close();

  bool is_open() const;
  // The log's limit of text (tests set a small one); kMaxLogBytes by default.
  void set_max_bytes(std::uint64_t bytes) { max_bytes_ = bytes; }
  const std::string& error() const { return error_; }
  std::uint64_t frames() const { return frames_; }

 private:
  struct Sink;
  std::unique_ptr<Sink> sink_;
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;
  std::uint64_t frames_ = 0;
  std::uint64_t bytes_ = 0;  // log text written, before compression
  std::uint64_t max_bytes_ = kMaxLogBytes;
  std::string path_;
  std::string error_;
};

}  // namespace busrange::hal
