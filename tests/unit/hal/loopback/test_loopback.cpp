// Loopback specifics beyond the contract: capacity, overruns, self loop, clock stamps.
#include <gtest/gtest.h>

#include "hal/loopback/loopback_can_bus.hpp"
#include "hal/nv_storage.hpp"

namespace busrange::hal {
namespace {

TEST(Loopback, AloneReceivesWhatItSends) {
  LoopbackCanBus<2> bus;
  CanFrame f;
  f.id = 0x55;
  ASSERT_EQ(bus.send(f), Status::kOk);
  CanFrame got;
  ASSERT_EQ(bus.try_receive(got), Status::kOk);
  EXPECT_EQ(got.id, 0x55u);
}

TEST(Loopback, FullQueueRefusesAndCountsOverruns) {
  LoopbackCanBus<2> bus;
  CanFrame f;
  EXPECT_EQ(bus.send(f), Status::kOk);
  EXPECT_EQ(bus.send(f), Status::kOk);
  EXPECT_EQ(bus.send(f), Status::kFull);
  EXPECT_EQ(bus.overruns(), 1u);
  EXPECT_EQ(bus.pending(), 2u);
  CanFrame got;
  EXPECT_EQ(bus.try_receive(got), Status::kOk);
  EXPECT_EQ(bus.send(f), Status::kOk);  // the ring wraps
  EXPECT_EQ(bus.pending(), 2u);
}

TEST(Loopback, ConnectedBusesDoNotHearThemselves) {
  LoopbackCanBus<4> a;
  LoopbackCanBus<8> b;
  a.connect_to(b);
  CanFrame f;
  f.id = 7;
  ASSERT_EQ(a.send(f), Status::kOk);
  CanFrame got;
  EXPECT_EQ(a.try_receive(got), Status::kWouldBlock);
  ASSERT_EQ(b.try_receive(got), Status::kOk);
  EXPECT_EQ(got.id, 7u);
}

TEST(Loopback, ClockStampsSentFrames) {
  ManualClock clock(1000);
  LoopbackCanBus<4> bus(&clock);
  CanFrame f;
  f.timestamp_us = 5;
  ASSERT_EQ(bus.send(f), Status::kOk);
  clock.advance(250);
  ASSERT_EQ(bus.send(f), Status::kOk);
  CanFrame got;
  ASSERT_EQ(bus.try_receive(got), Status::kOk);
  EXPECT_EQ(got.timestamp_us, 1000);
  ASSERT_EQ(bus.try_receive(got), Status::kOk);
  EXPECT_EQ(got.timestamp_us, 1250);
}

TEST(MemoryNvStorage, RoundTripAndLimits) {
  MemoryNvStorage<8> nv;
  std::uint8_t buf[8] = {};
  std::size_t n = 99;
  EXPECT_EQ(nv.read(buf, n), Status::kNotFound);
  const std::uint8_t blob[] = {1, 2, 3};
  ASSERT_EQ(nv.write(blob), Status::kOk);
  ASSERT_EQ(nv.read(buf, n), Status::kOk);
  EXPECT_EQ(n, 3u);
  EXPECT_EQ(buf[2], 3);
  std::uint8_t small[2];
  EXPECT_EQ(nv.read(small, n), Status::kBufferTooSmall);
  const std::uint8_t big[9] = {};
  EXPECT_EQ(nv.write(big), Status::kBufferTooSmall);
}

}  // namespace
}  // namespace busrange::hal
