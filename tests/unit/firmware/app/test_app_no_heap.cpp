// No heap at run time, app level: with allocations counted (tests/support), checks that EcuApp ticking with frames flowing allocates nothing
// after initialisation: (1) on a loopback wire, a simulated node sending the inputs at
// their DBC rates (key-off and key-on included, so the NV record is written), the test
// side draining the Est_* frames; (2) on a replayed demo log held in memory.
#include <gtest/gtest.h>

#include <cstdlib>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/app/ecu_app.hpp"
#include "hal/loopback/loopback_can_bus.hpp"
#include "hal/nv_storage.hpp"
#include "tests/support/bus_frames.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/system/replay/replay_harness.hpp"

namespace busrange::app {
namespace {

namespace bus = dbc::bus;

template <typename M>
void send(hal::CanBus& b, const M& m) {
  ASSERT_EQ(busrange::testing::send(b, m), Status::kOk);
}

TEST(AppNoHeap, CountingWorks) {
  const long before = busrange::testing::allocations();
  int* volatile p = new int(3);  // volatile: the pair may not be elided
  delete p;
  void* volatile q = std::malloc(16);
  std::free(q);
  EXPECT_EQ(busrange::testing::allocations() - before, 2);
}

TEST(AppNoHeap, TicksOnALoopbackWireAllocateNothing) {
  auto* ecu_side = new hal::LoopbackCanBus<512>();
  auto* node_side = new hal::LoopbackCanBus<512>();
  ecu_side->connect_to(*node_side);
  auto* nv = new hal::MemoryNvStorage<estimator::kNvStorageSize>();
  auto* app = new EcuApp(kXcelsiorCharge40, *ecu_side, *nv);
  std::int64_t now = 1'700'000'000'000'000;
  EXPECT_EQ(app->power_up(now), Status::kNotFound);  // an empty NV store
  std::uint64_t received = 0;
  const long before = busrange::testing::allocations();
  for (int k = 0; k < 100000; ++k) {
    const bool moving = (k / 3000) % 2 == 1;
    bus::BMS_BattCurrent c{};
    c.BattCurrent_A = moving ? 150.0f : 2.0f;
    if ((k / 20000) % 3 != 2) send(*node_side, c);  // exercise the fallback too
    bus::TractionInverter_Current m{};
    m.MotorInverterCurrent_A = moving ? 140.0f : 0.0f;
    send(*node_side, m);
    bus::AuxInverter_Current a{};
    a.AuxInverterCurrent_A = 8.0f;
    send(*node_side, a);
    bus::DcDc_Voltage v{};
    v.DcDcVoltage_V = 600.0f;
    send(*node_side, v);
    if (k % 10 == 0) {
      bus::VehicleSpeed s{};
      s.VehicleSpeed_kph = moving ? 30.0f : 0.0f;
      send(*node_side, s);
      bus::Body_Status b{};
      b.KeyState = (k / 50000) % 2 == 0 || k % 50000 > 100 ? 2 : 0;  // a key-off at 50000
      b.AmbientTemp_degC = 20.0f;
      send(*node_side, b);
    }
    if (k % 100 == 0) {
      bus::BMS_Temperature t{};
      t.BattTemp_degC = t.BattTempMin_degC = t.BattTempMax_degC = 25.0f;
      send(*node_side, t);
      bus::Route_Command r{};
      r.RouteId = 42;
      r.RouteDistanceToGo_km = 10.0f;
      send(*node_side, r);
    }
    ASSERT_EQ(app->tick(now), Status::kOk);
    hal::CanFrame f;
    while (node_side->try_receive(f) == Status::kOk) ++received;
    now += kTickPeriod_us;
  }
  EXPECT_EQ(busrange::testing::allocations() - before, 0);
  EXPECT_GT(received, 20000u);
  EXPECT_GE(app->counters().nv_writes, 1u);
  EXPECT_EQ(app->counters().send_errors, 0u);
  delete app;
  delete nv;
  delete node_side;
  delete ecu_side;
}

TEST(AppNoHeap, TicksOnAReplayedLogAllocateNothing) {
  using namespace replaytest;
  const Log log = load_log(std::string(BUSRANGE_DATA_DIR) + "/logs/drive_cbd_seed1.log.gz");
  ASSERT_GT(log.frames.size(), 100000u);
  auto* can = new VectorBus(log.frames);
  can->keep_sent = false;
  auto* nv = new hal::MemoryNvStorage<estimator::kNvStorageSize>();
  auto* app = new EcuApp(kXcelsiorCharge40, *can, *nv);
  std::int64_t t = log.t0_us;
  can->set_now(t);
  EXPECT_EQ(app->power_up(t), Status::kNotFound);  // an empty NV store
  const long before = busrange::testing::allocations();
  for (;;) {
    can->set_now(t);
    if (app->tick(t) == Status::kEndOfStream) break;
    t += kTickPeriod_us;
  }
  EXPECT_EQ(app->save(t), Status::kOk);
  EXPECT_EQ(busrange::testing::allocations() - before, 0);
  EXPECT_EQ(app->counters().frames_received, log.frames.size());
  EXPECT_GT(can->sent_count, 10000u);
  delete app;
  delete nv;
  delete can;
}

}  // namespace
}  // namespace busrange::app

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
