#include "hal/linux/file_nv_storage.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace busrange::hal {

Status FileNvStorage::do_read(Span<std::uint8_t> buffer, std::size_t& length) {
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return Status::kNotFound;
    error_ = path_ + ": " + std::strerror(errno);
    return Status::kIoError;
  }
  // Read one byte more than fits, to tell "fits exactly" from "too large".
  std::size_t total = 0;
  std::uint8_t extra = 0;
  Status status = Status::kOk;
  for (;;) {
    std::uint8_t* dst = total < buffer.size() ? buffer.data() + total : &extra;
    const std::size_t want = total < buffer.size() ? buffer.size() - total : 1;
    const ssize_t n = ::read(fd, dst, want);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error_ = path_ + ": " + std::strerror(errno);
      status = Status::kIoError;
      break;
    }
    if (n == 0) break;
    if (total >= buffer.size()) {
      status = Status::kBufferTooSmall;
      break;
    }
    total += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (status == Status::kOk) length = total;
  return status;
}

Status FileNvStorage::do_write(Span<const std::uint8_t> blob) {
  if (blob.size() > capacity_) return Status::kBufferTooSmall;
  const std::string tmp = path_ + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error_ = tmp + ": " + std::strerror(errno);
    return Status::kIoError;
  }
  std::size_t done = 0;
  while (done < blob.size()) {
    const ssize_t n = ::write(fd, blob.data() + done, blob.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error_ = tmp + ": " + std::strerror(errno);
      ::close(fd);
      std::remove(tmp.c_str());
      return Status::kIoError;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    error_ = tmp + ": " + std::strerror(errno);
    std::remove(tmp.c_str());
    return Status::kIoError;
  }
  if (std::rename(tmp.c_str(), path_.c_str()) != 0) {
    error_ = path_ + ": " + std::strerror(errno);
    std::remove(tmp.c_str());
    return Status::kIoError;
  }
  return Status::kOk;
}

}  // namespace busrange::hal
