#include "hal/linux/file_nv_area.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace busrange::hal {

Status FileNvArea::do_read(std::size_t offset, Span<std::uint8_t> out) {
  if (out.empty()) return Status::kOk;
  std::memset(out.data(), kNvErased, out.size());
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return Status::kOk;  // nothing written yet: all erased
    error_ = path_ + ": " + std::strerror(errno);
    return Status::kIoError;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    error_ = path_ + (S_ISREG(st.st_mode) ? std::string(": ") + std::strerror(errno) : ": not a regular file");
    ::close(fd);
    return Status::kIoError;
  }
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::pread(fd, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error_ = path_ + ": " + std::strerror(errno);
      ::close(fd);
      return Status::kIoError;
    }
    if (n == 0) break;  // the end of the file: the rest reads as erased
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  return Status::kOk;
}

Status FileNvArea::put(std::size_t offset, const std::uint8_t* data, std::size_t count, bool sync) {
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    error_ = path_ + ": " + std::strerror(errno);
    return Status::kIoError;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    error_ = path_ + ": not a regular file";
    ::close(fd);
    return Status::kIoError;
  }
  std::size_t done = 0;
  while (done < count) {
    const ssize_t n = ::pwrite(fd, data + done, count - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_ = path_ + ": " + std::strerror(n < 0 ? errno : EIO);
      ::close(fd);
      return Status::kIoError;
    }
    done += static_cast<std::size_t>(n);
  }
  if ((sync && ::fsync(fd) != 0) || ::close(fd) != 0) {
    error_ = path_ + ": " + std::strerror(errno);
    return Status::kIoError;
  }
  return Status::kOk;
}

Status FileNvArea::do_erase(std::size_t offset, std::size_t count) {
  // Not synced on its own: the write into the same slot that follows syncs both.
  std::uint8_t erased[256];
  std::memset(erased, kNvErased, sizeof erased);
  for (std::size_t done = 0; done < count;) {
    const std::size_t n = count - done < sizeof erased ? count - done : sizeof erased;
    if (const Status s = put(offset + done, erased, n, false); s != Status::kOk) return s;
    done += n;
  }
  return Status::kOk;
}

Status FileNvArea::do_write(std::size_t offset, Span<const std::uint8_t> bytes) {
  return put(offset, bytes.data(), bytes.size(), true);
}

}  // namespace busrange::hal
