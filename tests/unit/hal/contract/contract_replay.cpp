// The replay backend in the contract: what tx sends is written to a candump log by
// CandumpWriter; Deliver closes the log and replays it, so every contract test is also a
// writer-reader round trip.
#include <unistd.h>

#include <cstdio>
#include <string>

#include "hal/log/candump_writer.hpp"
#include "hal/replay/replay_can_bus.hpp"
#include "tests/unit/hal/contract/contract_backend.hpp"
#include <gtest/gtest.h>

namespace busrange::hal::contract {
namespace {

class LogWritingBus final : public CanBus {
 public:
  explicit LogWritingBus(CandumpWriter& writer) : writer_(writer) {}
  Status write(const CanFrame& frame) {
    CanFrame stamped = frame;
    stamped.timestamp_us = (now_us_ += 100);
    return writer_.write(stamped, "can0");
  }

 private:
  Status do_send(const CanFrame& frame) override { return write(frame); }
  Status do_receive(CanFrame&, std::uint32_t) override { return Status::kUnavailable; }
  Status do_set_filters(Span<const CanFilter>) override { return Status::kOk; }

  CandumpWriter& writer_;
  std::int64_t now_us_ = 1'600'000'000'000'000;
};

class ReplayBackend final : public Backend {
 public:
  ReplayBackend()
      : path_(::testing::TempDir() + "busrange_contract_" + std::to_string(getpid()) + ".log"),
        tx_(writer_) {
    EXPECT_EQ(writer_.open(path_), Status::kOk) << writer_.error();
  }
  ~ReplayBackend() override { std::remove(path_.c_str()); }
  CanBus& tx() override { return tx_; }
  CanBus& rx() override { return rx_; }
  void Deliver() override {
    EXPECT_EQ(writer_.close(), Status::kOk) << writer_.error();
    EXPECT_EQ(rx_.open(path_), Status::kOk) << rx_.reader().error();
  }
  void Inject(const CanFrame& frame) override { EXPECT_EQ(tx_.write(frame), Status::kOk); }
  bool finite() const override { return true; }

 private:
  std::string path_;
  CandumpWriter writer_;
  LogWritingBus tx_;
  ReplayCanBus rx_;
};

}  // namespace

std::unique_ptr<Backend> MakeReplay() { return std::make_unique<ReplayBackend>(); }

}  // namespace busrange::hal::contract
