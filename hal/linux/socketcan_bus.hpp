// SocketCanBus: a Linux raw CAN socket (PF_CAN, CAN_RAW) bound to one interface. All the
// system calls are in socketcan_bus.cpp; each is checked and a failed Open closes the
// socket (Zephyr's can_native_linux_adapt.c habit). Receives CAN FD frames when the
// interface carries them (CAN_RAW_FD_FRAMES) and every error frame (CAN_RAW_ERR_FILTER),
// which Receive returns as kBusError. Frame timestamps are the kernel's receive times
// (SO_TIMESTAMP, microseconds since the Unix epoch, like candump). Host-only.
#pragma once

#include <string>

#include "hal/can_bus.hpp"

namespace busrange::hal {

class SocketCanBus final : public CanBus {
 public:
  SocketCanBus() = default;
  ~SocketCanBus() override { close(); }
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
  const std::string& error() const { return error_; }

 private:
  Status do_send(const CanFrame& frame) override;
  Status do_receive(CanFrame& frame, std::uint32_t timeout_us) override;
  Status do_set_filters(Span<const CanFilter> filters) override;

  Status fail(Status status, const char* call);  // records error_, closes, returns status

  int fd_ = -1;
  bool fd_frames_ = false;
  std::string interface_;
  std::string error_;
};

}  // namespace busrange::hal
