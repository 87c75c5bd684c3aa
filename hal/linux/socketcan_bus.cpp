#include "hal/linux/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace busrange::hal {

Status SocketCanBus::fail(Status status, const char* call) {
  const int err = errno;
  error_ = std::string(call) + " on " + interface_ + ": " + std::strerror(err);
  if (status == Status::kUnavailable) error_ = "no CAN in this kernel: " + error_;
  close();
  return status;
}

void SocketCanBus::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  fd_frames_ = false;
}

Status SocketCanBus::open(const std::string& interface) {
  close();
  interface_ = interface;
  error_.clear();
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    error_ = "bad interface name '" + interface + "'";
    return Status::kInvalidArgument;
  }

  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    const bool no_can = errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT || errno == ENOPROTOOPT;
    return fail(no_can ? Status::kUnavailable : Status::kIoError, "socket(PF_CAN, SOCK_RAW, CAN_RAW)");
  }

  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
    return fail(errno == ENODEV ? Status::kNotFound : Status::kIoError, "ioctl(SIOCGIFINDEX)");
  }
  const int ifindex = ifr.ifr_ifindex;

  // CAN FD only where the interface carries it; a classic socket refuses FD frames.
  if (::ioctl(fd_, SIOCGIFMTU, &ifr) < 0) return fail(Status::kIoError, "ioctl(SIOCGIFMTU)");
  if (ifr.ifr_mtu == CANFD_MTU) {
    const int on = 1;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0) {
      return fail(Status::kIoError, "setsockopt(CAN_RAW_FD_FRAMES)");
    }
    fd_frames_ = true;
  }

  const can_err_mask_t all_errors = CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &all_errors, sizeof all_errors) < 0) {
    return fail(Status::kIoError, "setsockopt(CAN_RAW_ERR_FILTER)");
  }
  const int on = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) {
    return fail(Status::kIoError, "setsockopt(SO_TIMESTAMP)");
  }
  // The kernel's count of frames dropped because this socket's receive queue was full,
  // delivered with each frame received after it (SO_RXQ_OVFL, Linux 2.6.33 on).
  kernel_drops_ = 0;
  if (::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    return fail(Status::kIoError, "setsockopt(SO_RXQ_OVFL)");
  }

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    return fail(Status::kIoError, "bind");
  }
  return Status::kOk;
}

Status SocketCanBus::do_send(const CanFrame& frame) {
  if (fd_ < 0) return Status::kUnavailable;
  if (frame.fd && !fd_frames_) return Status::kUnavailable;

  canfd_frame raw{};
  raw.can_id = frame.id;
  if (frame.extended) raw.can_id |= CAN_EFF_FLAG;
  if (frame.remote) raw.can_id |= CAN_RTR_FLAG;
  raw.len = frame.length;
  std::size_t size = CAN_MTU;
  if (frame.fd) {
    size = CANFD_MTU;
    raw.flags = static_cast<__u8>((frame.bit_rate_switch ? CANFD_BRS : 0) | (frame.error_passive ? CANFD_ESI : 0));
  }
  if (!frame.remote) std::memcpy(raw.data, frame.data.data(), frame.length);

  for (;;) {
    const ssize_t n = ::write(fd_, &raw, size);
    if (n == static_cast<ssize_t>(size)) return Status::kOk;
    if (n >= 0) {
      error_ = "short write on " + interface_;
      return Status::kIoError;
    }
    if (errno == EINTR) continue;
    // The interface's queue is full (ENOBUFS on CAN, EAGAIN when non-blocking).
    if (errno == ENOBUFS || errno == EAGAIN) return Status::kFull;
    error_ = "write on " + interface_ + ": " + std::strerror(errno);
    return errno == ENETDOWN ? Status::kUnavailable : Status::kIoError;
  }
}

Status SocketCanBus::do_receive(CanFrame& frame, std::uint32_t timeout_us) {
  if (fd_ < 0) return Status::kUnavailable;

  timespec deadline{};
  ::clock_gettime(CLOCK_MONOTONIC, &deadline);
  deadline.tv_sec += static_cast<time_t>(timeout_us / 1'000'000);
  deadline.tv_nsec += static_cast<long>(timeout_us % 1'000'000) * 1000;
  if (deadline.tv_nsec >= 1'000'000'000) {
    deadline.tv_sec += 1;
    deadline.tv_nsec -= 1'000'000'000;
  }

  for (;;) {
    canfd_frame raw{};
    iovec iov{&raw, sizeof raw};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, 0);
    if (n >= 0) {
      if (n != CAN_MTU && n != CANFD_MTU) {
        error_ = "recvmsg on " + interface_ + ": " + std::to_string(n) + " bytes, not a CAN frame";
        return Status::kIoError;
      }
      CanFrame f;
      f.fd = n == CANFD_MTU;
      f.error = (raw.can_id & CAN_ERR_FLAG) != 0;
      f.extended = !f.error && (raw.can_id & CAN_EFF_FLAG) != 0;
      f.remote = !f.error && (raw.can_id & CAN_RTR_FLAG) != 0;
      f.id = raw.can_id & (f.error ? CAN_ERR_MASK : f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      f.length = raw.len > (f.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) ? (f.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN) : raw.len;
      if (f.fd) {
        f.bit_rate_switch = (raw.flags & CANFD_BRS) != 0;
        f.error_passive = (raw.flags & CANFD_ESI) != 0;
      }
      if (!f.remote) std::memcpy(f.data.data(), raw.data, f.length);
      f.timestamp_us = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMP) {
          timeval tv;
          std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
          f.timestamp_us = static_cast<std::int64_t>(tv.tv_sec) * 1'000'000 + tv.tv_usec;
        } else if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t drops = 0;  // since the socket was opened (wraps at 2^32)
          std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
          kernel_drops_ = drops;
        }
      }
      frame = f;
      return f.error ? Status::kBusError : Status::kOk;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      error_ = "recvmsg on " + interface_ + ": " + std::strerror(errno);
      return errno == ENETDOWN ? Status::kUnavailable : Status::kIoError;
    }

    // Nothing queued: wait for input until the deadline.
    if (timeout_us == 0) return Status::kWouldBlock;
    timespec now{};
    ::clock_gettime(CLOCK_MONOTONIC, &now);
    timespec left{deadline.tv_sec - now.tv_sec, deadline.tv_nsec - now.tv_nsec};
    if (left.tv_nsec < 0) {
      left.tv_sec -= 1;
      left.tv_nsec += 1'000'000'000;
    }
    if (left.tv_sec < 0) return Status::kTimeout;
    pollfd pfd{fd_, POLLIN, 0};
    const int ready = ::ppoll(&pfd, 1, &left, nullptr);
    if (ready == 0) return Status::kTimeout;
    if (ready < 0 && errno != EINTR) {
      error_ = "ppoll on " + interface_ + ": " + std::strerror(errno);
      return Status::kIoError;
    }
    if (ready > 0 && (pfd.revents & (POLLERR | POLLNVAL)) != 0) {
      error_ = "ppoll on " + interface_ + ": socket error";
      return Status::kIoError;
    }
  }
}

Status SocketCanBus::do_set_filters(Span<const CanFilter> filters) {
  if (fd_ < 0) return Status::kUnavailable;
  can_filter raw[kMaxFilters];
  std::size_t count = 0;
  // The EFF flag in every mask makes the id format part of the match, as CanFilter says.
  for (const CanFilter& f : filters) {
    raw[count].can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0);
    raw[count].can_mask = f.mask | CAN_EFF_FLAG;
    ++count;
  }
  if (count == 0) {  // no filters in the kernel receives nothing: accept all instead
    raw[0].can_id = 0;
    raw[0].can_mask = 0;
    count = 1;
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, raw,
                   static_cast<socklen_t>(count * sizeof(can_filter))) < 0) {
    error_ = "setsockopt(CAN_RAW_FILTER) on " + interface_ + ": " + std::strerror(errno);
    return Status::kIoError;
  }
  return Status::kOk;
}

}  // namespace busrange::hal
