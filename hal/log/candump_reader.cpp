#include "hal/log/candump_reader.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "hal/log/candump_format.hpp"

namespace busrange::hal {
namespace {
// Large reads amortise the system calls and zlib's per-call cost.
constexpr std::size_t kBufferSize = 1u << 20;
// A line beyond the buffer is skipped as malformed; one beyond this ends the read: no logger
// writes it, and a stream without newlines (/dev/zero as a log) would otherwise be read forever.
constexpr std::size_t kMaxSkippedLine = 16u << 20;

// zlib's message without its "<fd:N>: " prefix (gzdopen names the file by its descriptor).
const char* zlib_message(const char* message) {
  if (std::strncmp(message, "<fd:", 4) != 0) return message;
  const char* rest = std::strstr(message, ": ");
  return rest != nullptr ? rest + 2 : message;
}
}  // namespace

// zlib's gz* functions read gzip by its magic bytes and pass other files through.
struct CandumpReader::Source {
  gzFile file = nullptr;
  ~Source() {
    if (file != nullptr) gzclose(file);
  }
};

CandumpReader::CandumpReader() : buffer_(new char[kBufferSize]) {
  diagnostics_ = [reported = std::uint64_t{0}](const std::string& message) mutable {
    if (reported < kDefaultReportLimit) std::fprintf(stderr, "%s\n", message.c_str());
    if (++reported == kDefaultReportLimit) std::fprintf(stderr, "(further malformed lines not shown)\n");
  };
}

CandumpReader::~CandumpReader() = default;

bool CandumpReader::is_open() const { return source_ != nullptr; }

void CandumpReader::close() {
  source_.reset();
  begin_ = end_ = 0;
  eof_ = false;
  skipping_long_line_ = false;
  long_line_bytes_ = 0;
}

Status CandumpReader::open(const std::string& path) {
  close();
  counters_ = Counters{};
  path_ = path;
  error_.clear();
  const int fd = path == "-" ? dup(STDIN_FILENO) : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    error_ = path + ": " + std::strerror(err);
    return err == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  auto source = std::make_unique<Source>();
  source->file = gzdopen(fd, "rb");
  if (source->file == nullptr) {
    ::close(fd);
    error_ = path + ": cannot start reading (out of memory)";
    return Status::kIoError;
  }
  gzbuffer(source->file, 256u * 1024u);
  source_ = std::move(source);
  // gzdirect answers only after the first read: look at the start of the file now.
  if (!refill() && !error_.empty()) {
    source_.reset();
    return Status::kIoError;
  }
  compressed_ = gzdirect(source_->file) == 0;
  return Status::kOk;
}

bool CandumpReader::refill() {
  if (eof_) return false;
  // Keep the unread tail (a partial line) and fill the rest of the buffer.
  const std::size_t tail = end_ - begin_;
  if (begin_ > 0 && tail > 0) std::memmove(buffer_.get(), buffer_.get() + begin_, tail);
  begin_ = 0;
  end_ = tail;
  const std::size_t room = kBufferSize - end_;
  if (room == 0) return false;
  const int n = gzread(source_->file, buffer_.get() + end_, static_cast<unsigned>(room));
  if (n < 0) {
    int code = 0;
    const char* message = gzerror(source_->file, &code);
    error_ = where() + (code == Z_ERRNO ? std::strerror(errno) : zlib_message(message));
    eof_ = true;
    return false;
  }
  if (n == 0) {
    eof_ = true;
    int code = 0;
    const char* message = gzerror(source_->file, &code);
    // A gzip log cut short (the logger was killed) ends in Z_BUF_ERROR.
    if (code != Z_OK) error_ = where() + zlib_message(message) + " (the file is truncated or corrupt)";
    return false;
  }
  end_ += static_cast<std::size_t>(n);
  return true;
}

// "path:line: " of the line being read (the one after the last complete line).
std::string CandumpReader::where() const { return path_ + ":" + std::to_string(counters_.lines + 1) + ": "; }

void CandumpReader::report(const char* reason) {
  ++counters_.malformed;
  if (diagnostics_) {
    diagnostics_(path_ + ":" + std::to_string(counters_.lines) + ": " + reason);
  }
}

Status CandumpReader::next(CanFrame& frame, std::string_view& interface) {
  if (source_ == nullptr) return Status::kUnavailable;
  for (;;) {
    const char* base = buffer_.get();
    const void* nl = std::memchr(base + begin_, '\n', end_ - begin_);
    std::string_view line;
    if (nl != nullptr) {
      const char* stop = static_cast<const char*>(nl);
      line = std::string_view(base + begin_, static_cast<std::size_t>(stop - (base + begin_)));
      begin_ = static_cast<std::size_t>(stop - base) + 1;
    } else if (!eof_) {
      if (end_ - begin_ == kBufferSize) {
        // A line longer than the whole buffer is no candump line: drop it piecewise.
        if (!skipping_long_line_) {
          ++counters_.lines;
          report("line too long");
          long_line_bytes_ = 0;
        }
        skipping_long_line_ = true;
        begin_ = end_;
        long_line_bytes_ += kBufferSize;
        if (long_line_bytes_ > kMaxSkippedLine) {
          error_ = path_ + ":" + std::to_string(counters_.lines) + ": a line longer than " +
                   std::to_string(kMaxSkippedLine >> 20) + " MiB: not a candump log";
          eof_ = true;
          begin_ = end_ = 0;
          return Status::kIoError;
        }
      }
      refill();  // at the end of input or on an error it sets eof_
      continue;
    } else if (begin_ == end_) {
      return error_.empty() ? Status::kEndOfStream : Status::kIoError;
    } else if (!error_.empty()) {
      // The last line was cut short by the read error (a truncated gzip): no frame, and no
      // "malformed" report either (a cut "123#DEADBEEF" could parse as 123#DEAD); error()
      // names this line.
      begin_ = end_;
      if (!skipping_long_line_) ++counters_.lines;
      skipping_long_line_ = false;
      return Status::kIoError;
    } else {
      line = std::string_view(base + begin_, end_ - begin_);  // last line, no '\n'
      begin_ = end_;
    }

    if (skipping_long_line_) {
      skipping_long_line_ = false;
      continue;
    }
    ++counters_.lines;
    if (line.empty() || line == "\r") continue;
    const char* reason = nullptr;
    if (candump::parse_line(line, frame, interface, reason) == Status::kOk) {
      ++counters_.frames;
      return Status::kOk;
    }
    report(reason);
  }
}

}  // namespace busrange::hal
