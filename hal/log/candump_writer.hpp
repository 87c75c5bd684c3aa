// CandumpWriter: writes frames as candump -L log lines (see candump_format.hpp), buffered;
// a path ending in ".gz" is written gzip-compressed. Host-only.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "firmware/common/status.hpp"
#include "hal/can_frame.hpp"

namespace busrange::hal {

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
  // name cannot be written, see candump::format_line); kIoError.
  Status write(const CanFrame& frame, std::string_view interface);

  // Writes out what is buffered. Returns: kOk; kUnavailable (not open); kIoError.
  Status flush();
  // Flushes and closes. Returns: kOk (also when nothing was open); kIoError.
  Status close();

  bool is_open() const;
  const std::string& error() const { return error_; }
  std::uint64_t frames() const { return frames_; }

 private:
  struct Sink;
  std::unique_ptr<Sink> sink_;
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;
  std::uint64_t frames_ = 0;
  std::string path_;
  std::string error_;
};

}  // namespace busrange::hal
