// SocketCanBus: a Linux raw CAN socket (PF_CAN, CAN_RAW) bound to one interface. All the
// system calls are in socketcan_bus.cpp; each is checked and a failed Open closes the
// socket (Zephyr's can_native_linux_adapt.c habit). Receives CAN FD frames when the
// interface carries them (CAN_RAW_FD_FRAMES) and every error frame (CAN_RAW_ERR_FILTER),
// which Receive returns as kBusError. Frame timestamps are the kernel's receive times
// (SO_TIMESTAMP, microseconds since the Unix epoch, like candump). Frames the kernel dropped
// because the socket's receive queue was full are counted (SO_RXQ_OVFL): kernel_drops(), as of
// the last frame received (the kernel reports the count with the next frame it delivers).
// Host-only.
#pragma once

#include <cstdint>
#include <string>

#include "hal/can_bus.hpp"

namespace busrange::hal {

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus() = default;
  ~SocketCanBus() { close(); }
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  // Opens a socket on `interface` (e.g. "vcan0"); closes any socket open before.
  // Returns:
  //   kOk
  //   kUnavailable     no CAN in this kernel (socket() fails with EAFNOSUPPORT...)
  //   kNotFound        no such interface
  //   kInvalidArgument the name is empty or longer than 15 characters
  //   kIoError         another system call failed
  // error() says which call failed and why.
  Status open(const std::string& interface);
  void close();

  bool is_open() const { return fd_ >= 0; }
  bool fd_enabled() const { return fd_frames_; }  // the interface's MTU is CAN FD's
  // Frames the kernel dropped for this socket (its receive queue full) since open(), as
  // reported with the last frame received: drops after it show with the next frame.
  std::uint32_t kernel_drops() const { return kernel_drops_; }
  const std::string& error() const { return error_; }

 private:
  Status do_send(const CanFrame& frame) override;
  Status do_receive(CanFrame& frame, std::uint32_t timeout_us) override;
  Status do_set_filters(Span<const CanFilter> filters) override;
  std::uint32_t do_frames_lost() const override { return kernel_drops_; }

  Status fail(Status status, const char* call);  // records error_, closes, returns status

  int fd_ = -1;
  bool fd_frames_ = false;
  std::uint32_t kernel_drops_ = 0;
  std::string interface_;
  std::string error_;
};

}  // namespace busrange::hal
