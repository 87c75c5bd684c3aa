// SocketCAN against can-utils on the same vcan: frames written by `cansend` read by our
// backend, and ours captured by `candump -L` parse back identically. Needs real CAN
// (tests/system/hil runs it inside User-Mode Linux); skipped elsewhere like the contract.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "hal/linux/socketcan_bus.hpp"
#include "hal/log/candump_format.hpp"
#include "hal/log/candump_reader.hpp"
#include "tests/unit/hal/contract/contract_backend.hpp"

extern char** environ;

namespace busrange::hal {
namespace {

// Frames as cansend takes them (the frame part of a candump line).
const char* const kFrames[] = {
    "123#DEADBEEF", "7FF#", "1F334455#1122334455667788", "00000001#00", "321#R", "321#R3",
    "100##1000102030405060708090A0B", "101##2", "18DAF110##3" "00112233445566778899AABBCCDDEEFF",
};

CanFrame FromText(const std::string& text) {
  CanFrame f;
  std::string_view name;
  const char* reason = "";
  const std::string line = "(0000000000.000000) " + contract::CanInterface() + " " + text;
  EXPECT_EQ(candump::parse_line(line, f, name, reason), Status::kOk) << text << ": " << reason;
  return f;
}

class SocketCanInterop : public ::testing::Test {
 protected:
  void SetUp() override {
    if (bus_.open(contract::CanInterface()) != Status::kOk) {
      if (std::getenv("BUSRANGE_REQUIRE_CAN") != nullptr) FAIL() << bus_.error();
      GTEST_SKIP() << bus_.error();
    }
    if (access("/usr/bin/cansend", X_OK) != 0) GTEST_SKIP() << "can-utils not installed";
  }

  static int Run(std::vector<std::string> args, const char* stdout_path, pid_t* background) {
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (stdout_path != nullptr) {
      posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    }
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return -1;
    if (background != nullptr) {
      *background = pid;
      return 0;
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  SocketCanBus bus_;
};

TEST_F(SocketCanInterop, CansendFramesAreReadIntact) {
  for (const char* text : kFrames) {
    const CanFrame want = FromText(text);
    if (want.fd && !bus_.fd_enabled()) continue;
    ASSERT_EQ(Run({"/usr/bin/cansend", contract::CanInterface(), text}, nullptr, nullptr), 0) << text;
    CanFrame got;
    ASSERT_EQ(bus_.receive(got, 2'000'000), Status::kOk) << text;
    EXPECT_TRUE(same_content(got, want)) << text << ": got id " << std::hex << got.id << " length "
                                        << std::dec << int(got.length);
    EXPECT_GT(got.timestamp_us, 1'000'000'000'000'000) << "kernel timestamp missing";
  }
}

TEST_F(SocketCanInterop, CandumpCapturesOurFramesExactly) {
  const std::string log = ::testing::TempDir() + "busrange_interop_candump.log";
  pid_t candump = -1;
  ASSERT_EQ(Run({"/usr/bin/candump", "-L", contract::CanInterface()}, log.c_str(), &candump), 0);
  // candump's file output is block-buffered, so we cannot watch it come up: give it time
  // to bind, then check that the sync frame sent first made it into the log.
  CanFrame sync;
  sync.id = 0x7FE;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(bus_.send(sync), Status::kOk);
  std::vector<CanFrame> sent;
  for (const char* text : kFrames) {
    const CanFrame f = FromText(text);
    if (f.fd && !bus_.fd_enabled()) continue;
    ASSERT_EQ(bus_.send(f), Status::kOk) << text;
    sent.push_back(f);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(candump, SIGINT);  // candump flushes and exits on SIGINT
  int status = 0;
  waitpid(candump, &status, 0);

  CandumpReader reader;
  ASSERT_EQ(reader.open(log), Status::kOk) << reader.error();
  CanFrame got;
  ASSERT_EQ(reader.next(got), Status::kOk) << "candump logged nothing (started too late?)";
  EXPECT_EQ(got.id, 0x7FEu);
  for (const CanFrame& want : sent) {
    ASSERT_EQ(reader.next(got), Status::kOk);
    EXPECT_TRUE(same_content(got, want)) << "id " << std::hex << want.id;
  }
  EXPECT_EQ(reader.next(got), Status::kEndOfStream);
  EXPECT_EQ(reader.counters().malformed, 0u);
}

// Frames the kernel drops because our receive queue is full are counted (SO_RXQ_OVFL,
// issue 16): a burst far beyond the queue from a second socket while we read nothing, then
// everything read; the count comes with the next frame, so a marker is sent after the
// drain. Every frame sent is either received or counted as dropped.
TEST_F(SocketCanInterop, KernelDropsAreCounted) {
  SocketCanBus sender;
  ASSERT_EQ(sender.open(contract::CanInterface()), Status::kOk) << sender.error();
  EXPECT_EQ(bus_.kernel_drops(), 0u);
  CanFrame f;
  f.id = 0x123;
  f.length = 8;
  std::uint64_t sent = 0;
  for (int i = 0; i < 20000; ++i) {
    f.data[0] = static_cast<std::uint8_t>(i);
    Status st = sender.send(f);
    for (int retry = 0; st == Status::kFull && retry < 1000; ++retry) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      st = sender.send(f);
    }
    ASSERT_EQ(st, Status::kOk) << "frame " << i;
    ++sent;
  }
  std::uint64_t received = 0;
  CanFrame got;
  while (bus_.receive(got, 200'000) == Status::kOk) ++received;
  CanFrame marker;
  marker.id = 0x7FD;
  ASSERT_EQ(sender.send(marker), Status::kOk);
  ASSERT_EQ(bus_.receive(got, 2'000'000), Status::kOk);
  EXPECT_EQ(got.id, 0x7FDu);
  EXPECT_GT(bus_.kernel_drops(), 0u) << "the burst did not overflow the receive queue";
  EXPECT_EQ(received + bus_.kernel_drops(), sent) << received << " received, " << bus_.kernel_drops() << " dropped";
}

}  // namespace
}  // namespace busrange::hal
