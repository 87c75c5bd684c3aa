// A failing NV storage: the key-off save's Status reaches no caller, so the app counts it
// (nv_errors and key_off_save_errors); a save() the caller asked for is counted in nv_errors and
// returned.
#include <gtest/gtest.h>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/app/ecu_app.hpp"
#include "hal/loopback/loopback_can_bus.hpp"
#include "hal/nv_storage.hpp"

namespace busrange::app {
namespace {

namespace bus = dbc::bus;

class FailingNvStorage final : public hal::NvStorage {
 private:
  Status do_read(Span<std::uint8_t>, std::size_t&) override { return Status::kNotFound; }
  Status do_write(Span<const std::uint8_t>) override { return Status::kIoError; }
};

hal::CanFrame key_frame(std::uint8_t key_state) {
  bus::Body_Status m{};
  m.KeyState = key_state;
  m.AmbientTemp_degC = 20.0f;
  hal::CanFrame f;
  f.id = bus::Body_Status::kId;
  f.extended = true;
  f.length = 8;
  EXPECT_EQ(bus::encode(m, Span<std::uint8_t>(f.data.data(), 8)), Status::kOk);
  return f;
}

TEST(AppNvErrors, FailedKeyOffSaveIsCounted) {
  hal::LoopbackCanBus<64> ecu_side;
  hal::LoopbackCanBus<4096> test_side;
  ecu_side.connect_to(test_side);
  FailingNvStorage nv;
  EcuApp app(kXcelsiorCharge40, ecu_side, nv);
  EXPECT_EQ(app.power_up(0), Status::kNotFound);
  std::int64_t now_us = 1'000'000;
  for (std::uint8_t key : {std::uint8_t{2}, std::uint8_t{2}, std::uint8_t{0}, std::uint8_t{0}}) {
    ASSERT_EQ(test_side.send(key_frame(key)), Status::kOk);
    EXPECT_EQ(app.tick(now_us), Status::kOk);
    now_us += kTickPeriod_us;
  }
  EXPECT_EQ(app.counters().nv_writes, 0u);
  EXPECT_EQ(app.counters().nv_errors, 1u);
  EXPECT_EQ(app.counters().key_off_save_errors, 1u);

  EXPECT_EQ(app.save(now_us), Status::kIoError);
  EXPECT_EQ(app.counters().nv_errors, 2u);
  EXPECT_EQ(app.counters().key_off_save_errors, 1u);  // the caller has this one's Status
}

}  // namespace
}  // namespace busrange::app
