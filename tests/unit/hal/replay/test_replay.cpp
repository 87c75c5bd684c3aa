// ReplayCanBus: virtual time from the log, timeouts that move time, interface selection,
// the transmit log, and real-time pacing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>

#include "hal/log/candump_reader.hpp"
#include "hal/replay/replay_can_bus.hpp"

namespace busrange::hal {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "busrange_replay_" + std::to_string(getpid()) + "_" + name;
}

class Replay : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = TempPath("r.log");
    std::ofstream(path_) << "(100.000000) can0 100#01\n"
                            "(100.010000) can1 200#02\n"
                            "(100.020000) can0 101#03\n"
                            "(100.020000) can0 20000040#0000000000000000\n"
                            "(100.500000) can0 102#04\n";
  }
  void TearDown() override { std::remove(path_.c_str()); }
  std::string path_;
};

TEST_F(Replay, TimeStartsAtTheFirstFrameAndFollowsTheLog) {
  ReplayCanBus bus;
  ASSERT_EQ(bus.open(path_), Status::kOk);
  EXPECT_EQ(bus.clock().now_us(), 100'000'000);
  CanFrame f;
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  EXPECT_EQ(f.id, 0x100u);
  EXPECT_EQ(bus.try_receive(f), Status::kWouldBlock);  // next frame is 10 ms later
  ASSERT_EQ(bus.receive(f, 5'000), Status::kTimeout);
  EXPECT_EQ(bus.clock().now_us(), 100'005'000);     // the timeout passed in virtual time
  ASSERT_EQ(bus.receive(f, 1'000'000), Status::kOk);
  EXPECT_EQ(f.id, 0x200u);
  EXPECT_EQ(bus.clock().now_us(), 100'010'000);     // time jumped to the frame
  bus.advance_to(100'020'000);
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  EXPECT_EQ(f.id, 0x101u);
  ASSERT_EQ(bus.try_receive(f), Status::kBusError);
  EXPECT_EQ(f.id, can_error::kBusOff);
  ASSERT_EQ(bus.receive(f, 1'000'000), Status::kOk);
  EXPECT_EQ(f.id, 0x102u);
  EXPECT_EQ(bus.receive(f, 1'000'000), Status::kEndOfStream);
  EXPECT_EQ(bus.clock().now_us(), 100'500'000);
}

TEST_F(Replay, SelectsOneInterface) {
  ReplayCanBus bus;
  ReplayOptions options;
  options.interface = "can1";
  ASSERT_EQ(bus.open(path_, options), Status::kOk);
  EXPECT_EQ(bus.clock().now_us(), 100'010'000);
  CanFrame f;
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  EXPECT_EQ(f.id, 0x200u);
  EXPECT_EQ(bus.try_receive(f), Status::kEndOfStream);
}

TEST_F(Replay, SentFramesGoToTheTransmitLogInReplayTime) {
  const std::string tx_path = TempPath("tx.log");
  CandumpWriter tx;
  ASSERT_EQ(tx.open(tx_path), Status::kOk);
  ReplayOptions options;
  options.transmit_log = &tx;
  options.transmit_interface = "vcan9";
  ReplayCanBus bus;
  CanFrame f;
  EXPECT_EQ(bus.send(f), Status::kUnavailable);  // not open yet
  ASSERT_EQ(bus.open(path_, options), Status::kOk);
  ASSERT_EQ(bus.receive(f, 20'000), Status::kOk);
  f.id = 0x7AB;
  bus.advance_to(100'001'234);
  ASSERT_EQ(bus.send(f), Status::kOk);
  EXPECT_EQ(bus.sent(), 1u);
  ASSERT_EQ(tx.close(), Status::kOk);
  std::ifstream in(tx_path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "(0000000100.001234) vcan9 7AB#01");
  std::remove(tx_path.c_str());
}

TEST_F(Replay, PacedReplayWaitsInRealTime) {
  ReplayCanBus bus;
  ReplayOptions options;
  options.speed = 10.0;  // 500 ms of log in about 50 ms
  ASSERT_EQ(bus.open(path_, options), Status::kOk);
  const auto start = std::chrono::steady_clock::now();
  CanFrame f;
  int frames = 0;
  Status s;
  while ((s = bus.receive(f, 1'000'000)) == Status::kOk || s == Status::kBusError) ++frames;
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(frames, 5);
  EXPECT_GE(took, std::chrono::milliseconds(45));
  EXPECT_LT(took, std::chrono::milliseconds(1000));
}

TEST(ReplayErrors, MissingLogAndBadOptions) {
  ReplayCanBus bus;
  CanFrame f;
  EXPECT_EQ(bus.try_receive(f), Status::kUnavailable);
  EXPECT_EQ(bus.open(TempPath("missing.log")), Status::kNotFound);
  ReplayOptions options;
  options.speed = -1.0;
  EXPECT_EQ(bus.open(TempPath("missing.log"), options), Status::kInvalidArgument);
}

// A gap longer than max_gap_us: the next tick is at the next frame, not 1e14 ticks later.
// The log's time going back (with max_reorder_us): the frame is held until the tick goes back.
TEST(ReplayTicks, AGapAndTimeGoingBackReanchorTheTick) {
  const std::string path = TempPath("gap.log");
  std::ofstream(path) << "(1700000000.000000) can0 100#01\n"
                         "(1700000000.005000) can0 100#02\n"
                         "(999999999999.000000) can0 100#03\n"
                         "(1700000000.500000) can0 100#04\n"
                         "(1700000000.550000) can0 100#05\n";
  ReplayCanBus bus;
  ReplayOptions options;
  options.max_reorder_us = ReplayOptions::kDefaultMaxReorder_us;
  ASSERT_EQ(bus.open(path, options), Status::kOk);
  std::int64_t t = bus.clock().now_us();
  CanFrame f;
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  EXPECT_EQ(bus.try_receive(f), Status::kWouldBlock);
  t = bus.next_tick_us(t + 10'000);  // the next frame is due within the limit: as planned
  EXPECT_EQ(t, 1'700'000'000'010'000);
  bus.advance_to(t);
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  EXPECT_EQ(f.data[0], 0x02);
  EXPECT_EQ(bus.try_receive(f), Status::kWouldBlock);
  t = bus.next_tick_us(t + 10'000);  // a gap of 1e12 s: the tick jumps to the frame
  EXPECT_EQ(t, 999'999'999'999'000'000);
  EXPECT_EQ(bus.clock().now_us(), t);
  EXPECT_EQ(bus.gaps(), 1u);
  bus.advance_to(t);
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  EXPECT_EQ(f.data[0], 0x03);
  // The next frame is from a day... long ago: held, not delivered in this tick.
  EXPECT_EQ(bus.try_receive(f), Status::kWouldBlock);
  t = bus.next_tick_us(t + 10'000);
  EXPECT_EQ(t, 1'700'000'000'500'000);
  EXPECT_EQ(bus.clock().now_us(), t);
  EXPECT_EQ(bus.steps_back(), 1u);
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  EXPECT_EQ(f.data[0], 0x04);
  EXPECT_EQ(bus.try_receive(f), Status::kWouldBlock);  // 0x05 is 50 ms later: ticked to
  EXPECT_EQ(bus.next_tick_us(t + 10'000), t + 10'000);
  EXPECT_EQ(bus.gaps(), 1u);
  EXPECT_EQ(bus.steps_back(), 1u);
  std::remove(path.c_str());
}

TEST(ReplayTicks, WithoutMaxReorderAFrameFromThePastIsDeliveredAtOnce) {
  const std::string path = TempPath("back.log");
  std::ofstream(path) << "(1000.000000) can0 100#01\n(900.000000) can0 100#02\n";
  ReplayCanBus bus;
  ASSERT_EQ(bus.open(path), Status::kOk);
  CanFrame f;
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  ASSERT_EQ(bus.try_receive(f), Status::kOk);
  EXPECT_EQ(f.data[0], 0x02);
  EXPECT_EQ(bus.clock().now_us(), 1'000'000'000);  // time does not go back
  std::remove(path.c_str());
}

}  // namespace
}  // namespace busrange::hal
