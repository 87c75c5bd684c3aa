#include "hal/log/candump_writer.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>

#include "hal/log/candump_format.hpp"

namespace busrange::hal {
namespace {
constexpr std::size_t kBufferSize = 64u * 1024u;

bool EndsWith(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}
}  // namespace

struct CandumpWriter::Sink {
  int fd = -1;
  gzFile gz = nullptr;  // set for ".gz" paths; owns fd then
};

CandumpWriter::CandumpWriter() : buffer_(new char[kBufferSize]) {}

CandumpWriter::~CandumpWriter() { (void)close(); }

bool CandumpWriter::is_open() const { return sink_ != nullptr; }

Status CandumpWriter::open(const std::string& path) {
  (void)close();  // a previous log's close error was the caller's to fetch
  path_ = path;
  error_.clear();
  frames_ = 0;
  bytes_ = 0;
  const int fd = path == "-" ? dup(STDOUT_FILENO)
                             : ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    error_ = path + ": " + std::strerror(err);
    return err == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  auto sink = std::make_unique<Sink>();
  sink->fd = fd;
  if (EndsWith(path, ".gz")) {
    sink->gz = gzdopen(fd, "wb6");
    if (sink->gz == nullptr) {
      ::close(fd);
      error_ = path + ": cannot start compressing";
      return Status::kIoError;
    }
  }
  sink_ = std::move(sink);
  return Status::kOk;
}

Status CandumpWriter::write(const CanFrame& frame, std::string_view interface) {
  if (sink_ == nullptr) return Status::kUnavailable;
  if (kBufferSize - used_ < candump::kMaxLineLength) {
    const Status s = flush();
    if (s != Status::kOk) return s;
  }
  const std::size_t n = candump::format_line(frame, interface, buffer_.get() + used_, kBufferSize - used_);
  if (n == 0) return Status::kInvalidArgument;
  if (bytes_ + n > max_bytes_) {
    error_ = path_ + ": the log would exceed " + std::to_string(max_bytes_) + " bytes (" +
             std::to_string(max_bytes_ >> 30) + " GiB): stopped (the tools' limit on a log)";
    return Status::kIoError;
  }
  bytes_ += n;
  used_ += n;
  ++frames_;
  return Status::kOk;
}

Status CandumpWriter::flush() {
  if (sink_ == nullptr) return Status::kUnavailable;
  const char* p = buffer_.get();
  std::size_t left = used_;
  used_ = 0;
  if (sink_->gz != nullptr) {
    if (left > 0 && gzwrite(sink_->gz, p, static_cast<unsigned>(left)) != static_cast<int>(left)) {
      int code = 0;
      error_ = path_ + ": " + gzerror(sink_->gz, &code);
      return Status::kIoError;
    }
    return Status::kOk;
  }
  while (left > 0) {
    const ssize_t n = ::write(sink_->fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      error_ = path_ + ": " + std::strerror(errno);
      return Status::kIoError;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return Status::kOk;
}

Status CandumpWriter::close() {
  if (sink_ == nullptr) return Status::kOk;
  Status s = flush();
  if (sink_->gz != nullptr) {
    if (gzclose(sink_->gz) != Z_OK && s == Status::kOk) {
      error_ = path_ + ": closing the gzip stream failed";
      s = Status::kIoError;
    }
  } else if (::close(sink_->fd) != 0 && s == Status::kOk) {
    error_ = path_ + ": " + std::strerror(errno);
    s = Status::kIoError;
  }
  sink_.reset();
  return s;
}

}  // namespace busrange::hal
