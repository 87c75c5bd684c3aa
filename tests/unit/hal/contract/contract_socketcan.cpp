// SocketCAN in the contract: two sockets on one vcan interface ($BUSRANGE_CAN_INTERFACE,
// default vcan0). On a kernel without CAN the backend is unavailable and the tests skip;
// tests/system/hil sets BUSRANGE_REQUIRE_CAN=1 so that there they fail instead.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

#include "hal/linux/socketcan_bus.hpp"
#include "tests/unit/hal/contract/contract_backend.hpp"

namespace busrange::hal::contract {

std::string CanInterface() {
  const char* name = std::getenv("BUSRANGE_CAN_INTERFACE");
  return name != nullptr && *name != '\0' ? name : "vcan0";
}

namespace {

class SocketCanBackend final : public Backend {
 public:
  std::string Unavailable() override {
    const std::string name = CanInterface();
    if (tx_.open(name) != Status::kOk) return tx_.error();
    if (rx_.open(name) != Status::kOk) return rx_.error();
    return {};
  }
  CanBus& tx() override { return tx_; }
  CanBus& rx() override { return rx_; }
  // Error frames come from controllers, and Send refuses them: write one with a raw
  // socket, as a CAN driver would report it (vcan passes it on).
  void Inject(const CanFrame& frame) override {
    const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    ASSERT_GE(fd, 0) << std::strerror(errno);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(if_nametoindex(CanInterface().c_str()));
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << std::strerror(errno);
    can_frame raw{};
    raw.can_id = frame.id | (frame.error ? CAN_ERR_FLAG : 0);
    raw.len = frame.length;
    std::memcpy(raw.data, frame.data.data(), frame.length);
    EXPECT_EQ(::write(fd, &raw, sizeof raw), static_cast<ssize_t>(sizeof raw)) << std::strerror(errno);
    ::close(fd);
  }
  bool supports_fd() const override { return tx_.fd_enabled() && rx_.fd_enabled(); }
  bool real_time() const override { return true; }

 private:
  SocketCanBus tx_;
  SocketCanBus rx_;
};

}  // namespace

std::unique_ptr<Backend> MakeSocketCan() { return std::make_unique<SocketCanBackend>(); }

}  // namespace busrange::hal::contract
