// The CanBus contract: one suite, run against every backend (Zephyr's tests/drivers/can/api
// habit). A backend that cannot run here (SocketCAN on a kernel without CAN) is skipped
// with the reason; tests/system/hil runs it for real inside User-Mode Linux.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "tests/unit/hal/contract/contract_backend.hpp"

namespace busrange::hal::contract {
namespace {

constexpr std::uint32_t kWaitUs = 1'000'000;  // generous: only a broken backend waits it out

CanFrame Classic(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.length = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

CanFrame Fd(std::uint32_t id, std::uint8_t length, bool brs, bool esi) {
  CanFrame f;
  f.id = id;
  f.fd = true;
  f.bit_rate_switch = brs;
  f.error_passive = esi;
  f.length = length;
  for (std::size_t i = 0; i < length; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  return f;
}

class CanBusContract : public ::testing::TestWithParam<BackendParam> {
 protected:
  void SetUp() override {
    backend_ = GetParam().make();
    const std::string why = backend_->Unavailable();
    if (!why.empty()) {
      if (std::getenv("BUSRANGE_REQUIRE_CAN") != nullptr) FAIL() << why;
      GTEST_SKIP() << why;
    }
  }

  void SendAll(const std::vector<CanFrame>& frames) {
    for (const CanFrame& f : frames) ASSERT_EQ(backend_->tx().send(f), Status::kOk) << f.id;
  }

  // Receives frames.size() frames and checks each against the expectation, in order.
  void ExpectReceived(const std::vector<CanFrame>& frames) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      CanFrame got;
      const Status expected = frames[i].error ? Status::kBusError : Status::kOk;
      ASSERT_EQ(backend_->rx().receive(got, kWaitUs), expected) << "frame " << i;
      EXPECT_TRUE(same_content(got, frames[i]))
          << "frame " << i << ": got id " << std::hex << got.id << " length " << std::dec
          << int(got.length) << ", sent id " << std::hex << frames[i].id;
    }
  }

  // Nothing more is waiting: kWouldBlock, or kEndOfStream for a finite source.
  void ExpectNothingMore() {
    CanFrame got;
    const Status s = backend_->rx().try_receive(got);
    if (backend_->finite()) {
      EXPECT_EQ(s, Status::kEndOfStream) << "unexpected frame id " << std::hex << got.id;
    } else {
      EXPECT_EQ(s, Status::kWouldBlock) << "unexpected frame id " << std::hex << got.id;
    }
  }

  std::unique_ptr<Backend> backend_;
};

TEST_P(CanBusContract, ClassicFramesArriveIntactAndInOrder) {
  const std::vector<CanFrame> frames = {
      Classic(0x123, {0xDE, 0xAD, 0xBE, 0xEF}),
      Classic(0x000, {}),
      Classic(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8}),
      Classic(0x18FEF100, {0x11, 0x22}, true),
      Classic(0x1FFFFFFF, {0xFF, 0, 0xFF, 0, 0xFF, 0, 0xFF, 0}, true),
      Classic(0x00000001, {}, true),
  };
  SendAll(frames);
  backend_->Deliver();
  ExpectReceived(frames);
  ExpectNothingMore();
}

TEST_P(CanBusContract, RemoteFramesKeepTheirRequestedLength) {
  CanFrame r0 = Classic(0x321, {});
  r0.remote = true;
  CanFrame r5 = r0;
  r5.length = 5;
  CanFrame r8ext = Classic(0x1ABCDE00, {}, true);
  r8ext.remote = true;
  r8ext.length = 8;
  SendAll({r0, r5, r8ext});
  backend_->Deliver();
  ExpectReceived({r0, r5, r8ext});
  ExpectNothingMore();
}

TEST_P(CanBusContract, FdFramesKeepLengthAndFlags) {
  if (!backend_->supports_fd()) GTEST_SKIP() << "backend has no CAN FD";
  const std::vector<CanFrame> frames = {
      Fd(0x100, 64, true, false), Fd(0x101, 12, false, true), Fd(0x102, 0, true, true),
      Fd(0x103, 7, false, false), Classic(0x104, {9}),
  };
  CanFrame ext = Fd(0x10000000, 48, true, false);
  ext.extended = true;
  std::vector<CanFrame> all = frames;
  all.push_back(ext);
  SendAll(all);
  backend_->Deliver();
  ExpectReceived(all);
  ExpectNothingMore();
}

TEST_P(CanBusContract, BurstKeepsOrder) {
  std::vector<CanFrame> frames;
  for (std::uint32_t i = 0; i < 200; ++i) {
    frames.push_back(Classic(i % 0x800, {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8)}));
  }
  SendAll(frames);
  backend_->Deliver();
  std::int64_t last_us = INT64_MIN;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    CanFrame got;
    ASSERT_EQ(backend_->rx().receive(got, kWaitUs), Status::kOk) << i;
    ASSERT_TRUE(same_content(got, frames[i])) << i;
    EXPECT_GE(got.timestamp_us, last_us) << "timestamps go backwards at frame " << i;
    last_us = got.timestamp_us;
  }
  ExpectNothingMore();
}

TEST_P(CanBusContract, EmptyBusWouldBlockOrTimesOut) {
  backend_->Deliver();
  CanFrame got;
  const Status want_try = backend_->finite() ? Status::kEndOfStream : Status::kWouldBlock;
  const Status want_wait = backend_->finite() ? Status::kEndOfStream : Status::kTimeout;
  EXPECT_EQ(backend_->rx().try_receive(got), want_try);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(backend_->rx().receive(got, 20'000), want_wait);
  const auto waited = std::chrono::steady_clock::now() - start;
  if (backend_->real_time() && !backend_->finite()) {
    EXPECT_GE(waited, std::chrono::milliseconds(19)) << "returned before the timeout";
    EXPECT_LT(waited, std::chrono::milliseconds(500)) << "waited far longer than the timeout";
  }
}

TEST_P(CanBusContract, FiltersSelectByIdMaskAndFormat) {
  const CanFilter filters[] = {
      {0x100, 0x7FF, false},             // exactly standard 0x100
      {0x18FF0000, 0x1FFF0000, true},    // extended 0x18FFxxxx
  };
  ASSERT_EQ(backend_->rx().set_filters(filters), Status::kOk);
  const CanFrame pass_std = Classic(0x100, {1});
  const CanFrame pass_ext = Classic(0x18FF1234, {2}, true);
  SendAll({Classic(0x101, {0}), Classic(0x100, {0}, true), pass_std, Classic(0x200, {0}),
           Classic(0x18FE1234, {0}, true), pass_ext});
  backend_->Deliver();
  ExpectReceived({pass_std, pass_ext});
  ExpectNothingMore();
}

TEST_P(CanBusContract, EmptyFilterListAcceptsAll) {
  const CanFilter only[] = {{0x100, 0x7FF, false}};
  ASSERT_EQ(backend_->rx().set_filters(only), Status::kOk);
  ASSERT_EQ(backend_->rx().set_filters({}), Status::kOk);
  const std::vector<CanFrame> frames = {Classic(0x200, {1}), Classic(0x1234, {2}, true)};
  SendAll(frames);
  backend_->Deliver();
  ExpectReceived(frames);
}

TEST_P(CanBusContract, TooManyFiltersAreRefused) {
  CanFilter filters[kMaxFilters + 1] = {};
  EXPECT_EQ(backend_->rx().set_filters(filters), Status::kInvalidArgument);
  EXPECT_EQ(backend_->rx().set_filters(Span<const CanFilter>(filters, kMaxFilters)), Status::kOk);
}

TEST_P(CanBusContract, InvalidFramesAreRefusedAndNotSent) {
  std::vector<CanFrame> bad;
  bad.push_back(Classic(0x800, {}));                    // standard id needs 12 bits
  bad.push_back(Classic(0x20000000, {}, true));         // extended id needs 30 bits
  CanFrame f = Classic(0x1, {});
  f.length = 9;                                         // classic frame longer than 8
  bad.push_back(f);
  f = Fd(0x1, 13, false, false);                        // no FD DLC for 13 bytes
  bad.push_back(f);
  f = Fd(0x1, 8, false, false);
  f.remote = true;                                      // FD has no remote frames
  bad.push_back(f);
  f = Classic(0x1, {});
  f.bit_rate_switch = true;                             // BRS on a classic frame
  bad.push_back(f);
  f = Classic(can_error::kBusOff, {0, 0, 0, 0, 0, 0, 0, 0});
  f.error = true;                                       // error frames are not sent
  bad.push_back(f);
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_EQ(backend_->tx().send(bad[i]), Status::kInvalidArgument) << "case " << i;
  }
  backend_->Deliver();
  ExpectNothingMore();
}

TEST_P(CanBusContract, ErrorFramesAreReportedAsBusErrorsPastFilters) {
  const CanFilter only[] = {{0x100, 0x7FF, false}};
  ASSERT_EQ(backend_->rx().set_filters(only), Status::kOk);
  CanFrame err = Classic(can_error::kController | can_error::kBusOff, {0, 0x10, 0, 0, 0, 0, 0x80, 0x7F});
  err.error = true;
  backend_->Inject(err);
  const CanFrame after = Classic(0x100, {0x42});
  SendAll({after});
  backend_->Deliver();
  ExpectReceived({err, after});
  ExpectNothingMore();
}

std::vector<BackendParam> Backends() {
  return {{"loopback", &MakeLoopback}, {"replay", &MakeReplay}, {"socketcan", &MakeSocketCan}};
}

INSTANTIATE_TEST_SUITE_P(AllBackends, CanBusContract, ::testing::ValuesIn(Backends()),
                         [](const ::testing::TestParamInfo<BackendParam>& param_info) {
                           return std::string(param_info.param.name);
                         });

}  // namespace
}  // namespace busrange::hal::contract
