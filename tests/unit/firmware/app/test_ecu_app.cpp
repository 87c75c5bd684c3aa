// The 10 ms task on a loopback bus: input frames encoded with the generated DBC code go
// in, the Est_* frames come out at their cycle times with alive counter and checksum.
#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <vector>

#include "dbc/busrange_dbc_bus.hpp"
#include "dbc/runtime.hpp"
#include "firmware/app/ecu_app.hpp"
#include "hal/loopback/loopback_can_bus.hpp"
#include "hal/nv_storage.hpp"
#include "tests/support/bus_frames.hpp"

namespace busrange::app {
namespace {

namespace bus = dbc::bus;

template <typename M>
hal::CanFrame frame_of(const M& m) {
  Status encoded = Status::kOk;
  const hal::CanFrame f = busrange::testing::frame_of(m, &encoded);
  EXPECT_EQ(encoded, Status::kOk);
  return f;
}

struct Rig {
  hal::LoopbackCanBus<512> ecu_side;
  hal::LoopbackCanBus<8192> test_side;
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  std::int64_t now_us = 1'700'000'000'000'000;
  std::int64_t tick_count = 0;
  // What the simulated nodes send
  float current_A = 100.0f;
  float voltage_V = 600.0f;
  float speed_kph = 36.0f;
  std::uint8_t key = 2;
  bool send_current = true;
  bool send_speed = true;
  std::vector<hal::CanFrame> out;

  Rig() { ecu_side.connect_to(test_side); }

  // One 10 ms tick: inputs due at this tick, the app's tick, the outputs collected.
  void tick(EcuApp& app) {
    if (send_current) {
      bus::BMS_BattCurrent c{};
      c.BattCurrent_A = current_A;
      EXPECT_EQ(test_side.send(frame_of(c)), Status::kOk);
    }
    bus::DcDc_Voltage v{};
    v.DcDcVoltage_V = voltage_V;
    EXPECT_EQ(test_side.send(frame_of(v)), Status::kOk);
    if (tick_count % 10 == 0) {
      if (send_speed) {
        bus::VehicleSpeed s{};
        s.VehicleSpeed_kph = speed_kph;
        EXPECT_EQ(test_side.send(frame_of(s)), Status::kOk);
      }
      bus::Body_Status b{};
      b.KeyState = key;
      b.AmbientTemp_degC = 20.0f;
      EXPECT_EQ(test_side.send(frame_of(b)), Status::kOk);
    }
    EXPECT_EQ(app.tick(now_us), Status::kOk);
    hal::CanFrame f;
    while (test_side.try_receive(f) == Status::kOk) out.push_back(f);
    now_us += kTickPeriod_us;
    ++tick_count;
  }
  template <typename M>
  std::vector<M> received() const {
    std::vector<M> r;
    for (const auto& f : out) {
      if (f.id != M::kId) continue;
      M m{};
      EXPECT_EQ(bus::decode(Span<const std::uint8_t>(f.data.data(), f.length), m), Status::kOk);
      r.push_back(m);
    }
    return r;
  }
};

void store_soc(hal::NvStorage& nv, double soc) {
  estimator::PersistentState s;
  s.soc = soc;
  s.capacity_As = kXcelsiorCharge40.capacity_As();
  std::array<std::uint8_t, estimator::kNvRecordSize> buf{};
  ASSERT_TRUE(estimator::encode_nv_record(s, buf).ok());
  ASSERT_EQ(nv.write(Span<const std::uint8_t>(buf.data(), buf.size())), Status::kOk);
}

TEST(EcuApp, OutputsAtTheirCycleTimesWithAliveCounterAndChecksum) {
  Rig rig;
  store_soc(rig.nv, 0.8);
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  for (int k = 0; k < 200; ++k) rig.tick(app);  // 2 s
  const auto soc = rig.received<bus::Est_Soc>();
  ASSERT_EQ(soc.size(), 20u);  // 100 ms
  EXPECT_EQ(rig.received<bus::Est_Range>().size(), 2u);  // 1 s
  EXPECT_EQ(rig.received<bus::Est_Status>().size(), 20u);
  for (std::size_t i = 0; i < soc.size(); ++i) EXPECT_EQ(soc[i].AliveCounter, i % 16) << i;
  for (const auto& f : rig.out) {
    EXPECT_EQ(f.data[7], dbc::frame_checksum(f.id, f.data.data(), 8)) << std::hex << f.id;
  }
  // 100 A for 2 s (the first tick has dt = 0): by hand, in the frame's 0.0025 % steps.
  const double expected_pct = (0.8 - 100.0 * 1.99 / kXcelsiorCharge40.capacity_As()) * 100.0;
  EXPECT_NEAR(soc.back().SocMeasured_pct, expected_pct, 0.0025);
  EXPECT_EQ(rig.received<bus::Est_Status>().back().CurrentSource, 0u);
  EXPECT_EQ(rig.received<bus::Est_Status>().back().StaleSignalMask & 0x4Fu, 0x06u);  // no inverter frames
  const auto energy = rig.received<bus::Est_Energy>();
  ASSERT_FALSE(energy.empty());
  EXPECT_NEAR(energy.back().TripDistance_km, 10.0 * 0.99 / 1000.0, 0.05);
}

// A range the estimator cannot compute (a configuration without a consumption floor: inf)
// goes out as NotAvailable, never as a valid 0 km, and Est_Diag counts what sanitize caught;
// Est_Version carries the hash of the configuration, Est_Diag where it came from.
TEST(EcuApp, ANonFiniteRangeIsNotAvailableAndCountedInEstDiag) {
  Rig rig;
  store_soc(rig.nv, 0.8);
  estimator::EstimatorConfig c;
  c.window.min_consumption_J_m = 0.0;
  c.window.default_consumption_J_m = 0.0;
  EcuApp app(kXcelsiorCharge40, c, rig.ecu_side, rig.nv, ConfigSource::kFile);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  for (int k = 0; k < 200; ++k) rig.tick(app);
  const auto ranges = rig.received<bus::Est_Range>();
  ASSERT_EQ(ranges.size(), 2u);
  for (const auto& f : rig.out) {
    if (f.id != bus::Est_Range::kId) continue;
    bus::Est_Range m{};
    bus::Est_Range::Validity v{};
    ASSERT_EQ(bus::decode(Span<const std::uint8_t>(f.data.data(), f.length), m, &v), Status::kOk);
    EXPECT_EQ(v.RangeRemaining_km, dbc::Validity::kNotAvailable);
    EXPECT_EQ(v.RangeLow_km, dbc::Validity::kNotAvailable);
    EXPECT_EQ(v.RangeHigh_km, dbc::Validity::kNotAvailable);
  }
  const auto diag = rig.received<bus::Est_Diag>();
  ASSERT_EQ(diag.size(), 2u);
  // 3 a prediction (range, low, high), once a second: the last Est_Diag went out before the second.
  EXPECT_EQ(diag.back().NonFiniteCount, 3u);
  EXPECT_EQ(diag.back().ConfigSource, 2u);
  EXPECT_EQ(rig.received<bus::Est_Version>().back().ParamHash,
            estimator::loaded_hash(kXcelsiorCharge40, dbc_estimator_config(c)));
  EXPECT_EQ(app.param_hash(), estimator::loaded_hash(kXcelsiorCharge40, dbc_estimator_config(c)));
  // The built-in defaults: a valid range, nothing caught, source 0, another hash.
  Rig ok;
  store_soc(ok.nv, 0.8);
  EcuApp good(kXcelsiorCharge40, ok.ecu_side, ok.nv);
  ASSERT_EQ(good.power_up(ok.now_us), Status::kOk);
  for (int k = 0; k < 200; ++k) ok.tick(good);
  EXPECT_GT(ok.received<bus::Est_Range>().back().RangeRemaining_km, 100.0f);
  EXPECT_EQ(ok.received<bus::Est_Diag>().back().NonFiniteCount, 0u);
  EXPECT_EQ(ok.received<bus::Est_Diag>().back().ConfigSource, 0u);
  EXPECT_NE(ok.received<bus::Est_Version>().back().ParamHash, app.param_hash());
}

TEST(EcuApp, StaleSpeedAndLostCurrentShowInTheStatus) {
  Rig rig;
  store_soc(rig.nv, 0.8);
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  for (int k = 0; k < 100; ++k) rig.tick(app);
  rig.send_speed = false;
  rig.send_current = false;
  rig.out.clear();
  for (int k = 0; k < 50; ++k) rig.tick(app);  // 500 ms > 4 speed cycles
  const auto st = rig.received<bus::Est_Status>().back();
  EXPECT_EQ(st.FaultStale, 1u);
  EXPECT_NE(st.StaleSignalMask & (1u << 6), 0u);  // VehicleSpeed
  EXPECT_NE(st.StaleSignalMask & (1u << 0), 0u);  // BattCurrent
  EXPECT_EQ(st.CurrentSource, 2u);  // no inverter currents either: the model
  for (const auto& f : rig.out) EXPECT_EQ(f.data[7], dbc::frame_checksum(f.id, f.data.data(), 8));
}

// RouteId 0 means "no route" (docs/can.md): not a fault, and Est_Route says NotAvailable.
TEST(EcuApp, NoRouteIsNotAFault) {
  Rig rig;
  store_soc(rig.nv, 0.8);
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  for (int k = 0; k < 300; ++k) {
    if (k % 100 == 0) {
      bus::Route_Command r{};
      r.RouteId = 0;
      r.RouteDistanceToGo_km = 0.0f;
      EXPECT_EQ(rig.test_side.send(frame_of(r)), Status::kOk);
    }
    rig.tick(app);
  }
  const auto st = rig.received<bus::Est_Status>().back();
  EXPECT_EQ(st.FaultOutOfRange, 0u);
  EXPECT_EQ(st.OutOfRangeSignalMask & 0x80u, 0u);  // bit 7: route and the other inputs
  EXPECT_EQ(st.StaleSignalMask & 0x80u, 0u);
  const hal::CanFrame* route = nullptr;
  for (const auto& f : rig.out) {
    if (f.id == bus::Est_Route::kId) route = &f;
  }
  ASSERT_NE(route, nullptr);
  bus::Est_Route::Raw raw{};
  ASSERT_EQ(bus::unpack(Span<const std::uint8_t>(route->data.data(), route->length), raw), Status::kOk);
  EXPECT_EQ(raw.RouteCanComplete, bus::Est_Route::Meta::RouteCanComplete::kNotAvailable);
}

TEST(EcuApp, KeyOffWritesTheRecordAndKeyOnRestoresIt) {
  Rig rig;
  store_soc(rig.nv, 0.6);
  double soc_at_key_off = 0;
  {
    EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
    ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
    for (int k = 0; k < 300; ++k) rig.tick(app);
    rig.key = 0;
    for (int k = 0; k < 20; ++k) rig.tick(app);
    EXPECT_EQ(app.counters().nv_writes, 1u);
    soc_at_key_off = static_cast<double>(app.estimator().outputs().soc);
  }
  std::array<std::uint8_t, estimator::kNvStorageSize> buf{};
  std::size_t n = 0;
  ASSERT_EQ(rig.nv.read(Span<std::uint8_t>(buf.data(), buf.size()), n), Status::kOk);
  const auto rec = estimator::decode_nv_record(Span<const std::uint8_t>(buf.data(), n));
  ASSERT_TRUE(rec.ok());
  // Saved at the key-off tick; 19 more ticks at 100 A followed (19 As = 6.3e-6 of SoC).
  EXPECT_NEAR(rec.value().soc, soc_at_key_off + 19.0 / kXcelsiorCharge40.capacity_As(), 1e-6);
  EXPECT_LT(rec.value().soc, 0.6);
  // Key-on 8 h later: the pack rested, its voltage says 0.55 (10 A for 5 s moves it 2e-5). From the link voltage alone
  // (sigma 3 V, 3.3 pp here) the OCV and the record's count are blended by their variances:
  // the SoC moves most of the way to the OCV, and no further.
  rig.now_us += 8LL * 3600 * 1'000'000;
  rig.current_A = 10.0f;
  rig.voltage_V = static_cast<float>(kXcelsiorCharge40.pack_ocv_V(0.55) - 10.0 * 1.5e-3);
  rig.key = 2;
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  // The snap waits soc.init_refine_s (5 s) for a pack meter, then takes the link voltage.
  for (int k = 0; k < 510; ++k) rig.tick(app);
  const double soc = app.estimator().outputs().soc;
  EXPECT_LT(std::abs(soc - 0.55), 0.5 * std::abs(rec.value().soc - 0.55)) << soc;
  EXPECT_GT(soc, 0.55);
}

// The depot charger (KeyState 4 Charging, the ECU awake): Run -> Charging ends the drive and
// saves; Charging -> Off saves the counted charge again; the charge adds no regen to the trip.
TEST(EcuApp, ChargingIsAKeyOffAndItsEndSavesTheCharge) {
  Rig rig;
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  EXPECT_EQ(app.power_up(rig.now_us), Status::kNotFound);
  for (int k = 0; k < 100; ++k) rig.tick(app);
  EXPECT_EQ(app.counters().nv_writes, 0u);
  rig.key = 4;
  rig.speed_kph = 0.0f;
  rig.current_A = -200.0f;
  for (int k = 0; k < 20; ++k) rig.tick(app);
  EXPECT_EQ(app.counters().nv_writes, 1u);
  const double regen_before = app.estimator().outputs().regenerated_kWh;
  for (int k = 0; k < 3000; ++k) rig.tick(app);
  EXPECT_NEAR(app.estimator().outputs().regenerated_kWh, regen_before, 1e-9);
  rig.key = 0;
  for (int k = 0; k < 20; ++k) rig.tick(app);
  EXPECT_EQ(app.counters().nv_writes, 2u);
  std::array<std::uint8_t, estimator::kNvStorageSize> buf{};
  std::size_t n = 0;
  ASSERT_EQ(rig.nv.read(Span<std::uint8_t>(buf.data(), buf.size()), n), Status::kOk);
  const auto rec = estimator::decode_nv_record(Span<const std::uint8_t>(buf.data(), n));
  ASSERT_TRUE(rec.ok());
  EXPECT_NEAR(rec.value().soc, app.estimator().outputs().soc, 1e-6);
}

// The power latch: shut_down() saves even when no key-off frame came.
TEST(EcuApp, ShutDownSavesWithoutAKeyOffFrame) {
  Rig rig;
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  (void)app.power_up(rig.now_us);
  for (int k = 0; k < 100; ++k) rig.tick(app);
  EXPECT_EQ(app.counters().nv_writes, 0u);
  EXPECT_EQ(app.shut_down(rig.now_us), Status::kOk);
  EXPECT_EQ(app.counters().nv_writes, 1u);
}

TEST(EcuApp, WrongLengthAndUnknownFramesAreCounted) {
  Rig rig;
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  EXPECT_EQ(app.power_up(rig.now_us), Status::kNotFound);
  hal::CanFrame f = frame_of(bus::BMS_BattCurrent{});
  f.length = 4;
  EXPECT_EQ(rig.test_side.send(f), Status::kOk);
  hal::CanFrame other;
  other.id = 0x123;
  other.length = 8;
  EXPECT_EQ(rig.test_side.send(other), Status::kOk);
  rig.tick(app);
  EXPECT_EQ(app.counters().decode_errors, 1u);
  EXPECT_EQ(app.counters().frames_unknown, 1u);
}

TEST(EcuApp, FramesOverTheTickBudgetAreDroppedAndCountedNotLeftForTheNextTick) {
  Rig rig;
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  EXPECT_EQ(app.power_up(rig.now_us), Status::kNotFound);
  rig.tick(app);  // 4 inputs
  const std::uint64_t before = app.counters().frames_received;
  EXPECT_EQ(app.counters().frames_dropped, 0u);
  EXPECT_EQ(app.estimator().counters().overrun, 0u);
  hal::CanFrame other;
  other.id = 0x123;
  other.length = 8;
  for (std::size_t i = 0; i < kMaxFramesPerTick + 44; ++i) ASSERT_EQ(rig.test_side.send(other), Status::kOk);
  rig.tick(app);  // + 2 inputs (current, voltage): 302 frames, 256 taken
  EXPECT_EQ(app.counters().frames_received - before, kMaxFramesPerTick + 46);
  EXPECT_EQ(app.counters().frames_dropped, 46u);
  EXPECT_EQ(app.counters().frames_unknown, kMaxFramesPerTick);  // the inputs came last: dropped
  EXPECT_EQ(app.estimator().counters().overrun, 1u);
  EXPECT_NE(app.estimator().outputs().faults & estimator::kFaultOverrun, 0u);
  rig.tick(app);  // nothing left over: only this tick's 2 inputs
  EXPECT_EQ(app.counters().frames_received - before, kMaxFramesPerTick + 48);
  EXPECT_EQ(app.counters().frames_dropped, 46u);
  EXPECT_EQ(app.estimator().outputs().faults & estimator::kFaultOverrun, 0u);
  for (int i = 0; i < 10; ++i) rig.tick(app);
  const auto status = rig.received<bus::Est_Status>();
  ASSERT_FALSE(status.empty());
  EXPECT_EQ(status.back().TickOverrunCount, 1u);
}

TEST(EcuApp, OverTheBudgetAFrameFromBeforeTheTickIsHeldForTheNext) {
  Rig rig;
  rig.send_current = false;
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  hal::CanFrame other;
  other.id = 0x123;
  other.length = 8;
  for (std::size_t i = 0; i < kMaxFramesPerTick; ++i) ASSERT_EQ(rig.test_side.send(other), Status::kOk);
  other.timestamp_us = rig.now_us - 1'000'000;  // the bus's time went back a second
  ASSERT_EQ(rig.test_side.send(other), Status::kOk);
  ASSERT_EQ(rig.test_side.send(other), Status::kOk);
  rig.tick(app);
  EXPECT_EQ(app.counters().frames_unknown, kMaxFramesPerTick);
  EXPECT_EQ(app.counters().frames_dropped, 0u);
  rig.tick(app);  // the held frame first, then the rest
  EXPECT_EQ(app.counters().frames_unknown, kMaxFramesPerTick + 2);
  EXPECT_EQ(app.counters().frames_dropped, 0u);
}

// A remote frame (candump ID#R8: the requested DLC, no data) is no sample: a speed sent only
// as RTR goes stale as if absent, instead of reading as a valid 0 km/h.
TEST(EcuApp, RemoteAndErrorFramesAreCountedNeverDecoded) {
  Rig rig;
  store_soc(rig.nv, 0.8);
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  for (int k = 0; k < 100; ++k) rig.tick(app);
  EXPECT_FALSE(app.estimator().monitor(estimator::Signal::kVehicleSpeed).stale());
  rig.send_speed = false;
  for (int k = 0; k < 50; ++k) {
    if (k % 10 == 0) {
      hal::CanFrame rtr = frame_of(bus::VehicleSpeed{});
      rtr.remote = true;
      rtr.data = {};
      ASSERT_EQ(rig.test_side.send(rtr), Status::kOk);
    }
    rig.tick(app);
  }
  EXPECT_EQ(app.counters().frames_remote, 5u);
  EXPECT_EQ(app.counters().decode_errors, 0u);
  EXPECT_TRUE(app.estimator().monitor(estimator::Signal::kVehicleSpeed).stale());
  EXPECT_NE(app.estimator().outputs().faults & estimator::fault_bit(estimator::Signal::kVehicleSpeed,
                                                                     estimator::SignalFault::kStale),
            0u);
  hal::CanFrame err;
  err.error = true;
  err.id = hal::can_error::kBusOff;
  err.length = 8;
  ASSERT_EQ(rig.ecu_side.inject_received(err), Status::kOk);
  rig.tick(app);
  EXPECT_EQ(app.counters().frames_error, 1u);
  EXPECT_EQ(app.counters().decode_errors, 1u);
}

// A tick that comes late (the task stalled) takes a frame older than one period: its age is
// its own, so a sender silent for more than 3 cycle times is stale at once (issue 16: with the
// age clamped to one period, a 100 ms old frame counted as 10 ms and nothing was flagged).
TEST(EcuApp, AFrameTakenLateKeepsItsAge) {
  Rig rig;
  store_soc(rig.nv, 0.8);
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  for (int k = 0; k < 50; ++k) rig.tick(app);
  const auto battery_stale = estimator::fault_bit(estimator::Signal::kBatteryCurrent, estimator::SignalFault::kStale);
  ASSERT_EQ(app.estimator().outputs().faults & battery_stale, 0u);
  // The current's last frame, stamped 80 ms before the next tick, which comes 80 ms late.
  bus::BMS_BattCurrent c{};
  c.BattCurrent_A = 100.0f;
  hal::CanFrame f = frame_of(c);
  f.timestamp_us = rig.now_us;
  ASSERT_EQ(rig.test_side.send(f), Status::kOk);
  rig.now_us += 80'000;
  rig.send_current = false;
  rig.tick(app);
  EXPECT_NEAR(app.estimator().monitor(estimator::Signal::kBatteryCurrent).age_s(), 0.080f, 1e-6f);
  EXPECT_NE(app.estimator().outputs().faults & battery_stale, 0u);
  // A receive clock far off the tick clock's: the age is capped (stale, and finite).
  f.timestamp_us = rig.now_us - 3'600'000'000;
  ASSERT_EQ(rig.test_side.send(f), Status::kOk);
  rig.tick(app);
  EXPECT_NEAR(app.estimator().monitor(estimator::Signal::kBatteryCurrent).age_s(),
              static_cast<float>(kMaxFrameAge_us) * 1e-6f, 1e-6f);
}

// A bus that reports frames it lost (as SocketCAN reports the kernel's drops, SO_RXQ_OVFL).
class LossyBus final : public hal::CanBus {
 public:
  explicit LossyBus(hal::CanBus& in) : in_(in) {}
  std::uint32_t lost = 0;

 private:
  Status do_send(const hal::CanFrame& f) override { return in_.send(f); }
  Status do_receive(hal::CanFrame& f, std::uint32_t timeout_us) override { return in_.receive(f, timeout_us); }
  Status do_set_filters(Span<const hal::CanFilter> filters) override { return in_.set_filters(filters); }
  std::uint32_t do_frames_lost() const override { return lost; }
  hal::CanBus& in_;
};

// Frames lost before the app could take them (the kernel's drops) and those over the tick's
// budget are flagged in the next Est_Status (FaultFramesLost) and counted in Est_Diag: the
// inputs carry no alive counter, so nothing else would show them.
TEST(EcuApp, LostFramesAreFlaggedInTheStatusAndCountedInEstDiag) {
  Rig rig;
  store_soc(rig.nv, 0.8);
  LossyBus lossy(rig.ecu_side);
  EcuApp app(kXcelsiorCharge40, lossy, rig.nv);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  for (int k = 0; k < 100; ++k) rig.tick(app);
  for (const auto& s : rig.received<bus::Est_Status>()) ASSERT_EQ(s.FaultFramesLost, 0u);
  ASSERT_EQ(rig.received<bus::Est_Diag>().back().FramesLostCount, 0u);
  const bus::Est_Status before = rig.received<bus::Est_Status>().back();  // the rig sends no temperature: stale
  rig.out.clear();
  lossy.lost = 7;  // the kernel dropped 7 frames
  rig.tick(app);
  EXPECT_NE(app.estimator().outputs().faults & estimator::kFaultFramesLost, 0u);
  EXPECT_EQ(app.estimator().counters().frames_lost, 7u);
  rig.tick(app);  // the count has not moved: no new loss
  EXPECT_EQ(app.estimator().outputs().faults & estimator::kFaultFramesLost, 0u);
  for (int k = 0; k < 8; ++k) rig.tick(app);  // 10 ticks: one Est_Status
  auto status = rig.received<bus::Est_Status>();
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].FaultFramesLost, 1u);  // the tick's flag kept until the Est_Status
  // nothing else flagged than before the loss
  EXPECT_EQ(status[0].StaleSignalMask, before.StaleSignalMask);
  EXPECT_EQ(status[0].FaultStale, before.FaultStale);
  EXPECT_EQ(status[0].CurrentSource, before.CurrentSource);
  EXPECT_EQ(status[0].TickOverrunCount, 0u);
  rig.out.clear();
  for (int k = 0; k < 100; ++k) rig.tick(app);
  for (const auto& s : rig.received<bus::Est_Status>()) EXPECT_EQ(s.FaultFramesLost, 0u);
  EXPECT_EQ(rig.received<bus::Est_Diag>().back().FramesLostCount, 7u);

  // Over the tick's budget: the app's drops (8 + this tick's inputs) counted with the bus's 3 more.
  hal::CanFrame other;
  other.id = 0x123;
  other.length = 8;
  for (std::size_t i = 0; i < kMaxFramesPerTick + 8; ++i) ASSERT_EQ(rig.test_side.send(other), Status::kOk);
  lossy.lost = 10;
  rig.out.clear();
  rig.tick(app);
  const std::uint64_t dropped = app.counters().frames_dropped;
  EXPECT_GE(dropped, 10u);
  EXPECT_EQ(app.estimator().counters().frames_lost, 10u + dropped);
  for (int k = 0; k < 100; ++k) rig.tick(app);
  status = rig.received<bus::Est_Status>();
  ASSERT_FALSE(status.empty());
  EXPECT_EQ(status.front().FaultFramesLost, 1u);
  EXPECT_EQ(rig.received<bus::Est_Diag>().back().FramesLostCount, 10u + dropped);
  // Est_Diag's count saturates below the J1939 NotAvailable raw values.
  lossy.lost = 10 + 70000;
  for (int k = 0; k < 100; ++k) rig.tick(app);
  EXPECT_EQ(app.estimator().counters().frames_lost, 70010u + dropped);
  EXPECT_EQ(rig.received<bus::Est_Diag>().back().FramesLostCount, 64255u);  // saturated below NotAvailable
}

// A bus whose receive fails (a replayed log that cannot be read further: a truncated gzip).
class FailingBus final : public hal::CanBus {
 public:
  int frames_before_error = 3;

 private:
  Status do_send(const hal::CanFrame&) override { return Status::kOk; }
  Status do_receive(hal::CanFrame& f, std::uint32_t) override {
    if (frames_before_error == 0) return Status::kIoError;
    --frames_before_error;
    f = hal::CanFrame{};
    f.id = 0x123;
    f.length = 8;
    return Status::kOk;
  }
  Status do_set_filters(Span<const hal::CanFilter>) override { return Status::kOk; }
};

TEST(EcuApp, AReceiveErrorEndsTheStream) {
  FailingBus can;
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  EcuApp app(kXcelsiorCharge40, can, nv);
  // The frames before the error are taken, then the tick says the stream has ended.
  EXPECT_EQ(app.tick(1'700'000'000'000'000), Status::kEndOfStream);
  EXPECT_EQ(app.counters().frames_received, 3u);
  EXPECT_EQ(app.tick(1'700'000'000'010'000), Status::kEndOfStream);
}

}  // namespace
}  // namespace busrange::app

// The tick's microseconds-to-seconds in float (issue 12: no double on the ECU's tick) gives the
// float of the double expression it replaced for every |us| <= 2^24, and beyond keeps what the
// estimator looks at: the sign, the 60 s gap limit and the 1 s cap.
TEST(EcuApp, SecondsFromMicrosecondsIsTheDoubleExpressionsFloat) {
  const auto old_way = [](std::int64_t us) { return static_cast<float>(static_cast<double>(us) * 1e-6); };
  constexpr std::int64_t kExact = std::int64_t{1} << 24;
  std::int64_t differ = 0;
  for (std::int64_t us = -kExact; us <= kExact; ++us) {
    if (busrange::app::seconds_from_us(us) != old_way(us)) ++differ;
  }
  EXPECT_EQ(differ, 0);
  const auto gap_s = static_cast<float>(busrange::estimator::FaultHandler<float>::kMaxTimeGap_s);  // as it compares
  // Beyond 2^24: a negative dt is only "< 0" to the estimator; a positive one is compared with the
  // gap limit and capped at 1 s.
  std::int64_t predicates_differ = 0;
  for (std::int64_t us = kExact + 1; us <= (std::int64_t{1} << 27); ++us) {
    const float a = busrange::app::seconds_from_us(us);
    const float b = old_way(us);
    if ((a > gap_s) != (b > gap_s) || std::min(a, 1.0f) != std::min(b, 1.0f)) ++predicates_differ;
    if (!(busrange::app::seconds_from_us(-us) < 0.0f)) ++predicates_differ;
  }
  EXPECT_EQ(predicates_differ, 0);
  EXPECT_EQ(busrange::app::seconds_from_us(busrange::app::kMaxTickGap_us), gap_s);
  EXPECT_EQ(busrange::app::seconds_from_us(busrange::app::kMaxTickGap_us + 2), old_way(busrange::app::kMaxTickGap_us + 2));
  EXPECT_GT(busrange::app::seconds_from_us(busrange::app::kMaxTickGap_us + 2), gap_s);
}

namespace busrange::app {
namespace {

// A route table and block (issue 11): RouteId 1 (3 km flat) and 2 (3 km, 4 % up) in the block
// [1, 2], and 5 (1 km flat) off it. The RouteId picks the route and its place in the block; a
// change drops the old prediction at once (Est_Route NotAvailable until the new route's pass).
TEST(EcuApp, TheRouteIdPicksTheRouteAndItsPlaceInTheBlock) {
  static const estimator::RouteSample<float> flat[] = {{0.0f, 8.0f, 0.0f}, {3000.0f, 8.0f, 0.0f}};
  static const estimator::RouteSample<float> up[] = {{0.0f, 8.0f, 0.04f}, {3000.0f, 8.0f, 0.04f}};
  static const estimator::RouteSample<float> short_flat[] = {{0.0f, 8.0f, 0.0f}, {1000.0f, 8.0f, 0.0f}};
  static const std::uint16_t ids[] = {1, 2, 5};
  static const estimator::RouteView<float> routes[] = {{flat, 2}, {up, 2}, {short_flat, 2}};
  static const std::uint16_t block_ids[] = {1, 2};
  static const estimator::RouteView<float> block[] = {{flat, 2}, {up, 2}};
  const RouteTableRef<float> table{ids, routes, 3, block_ids, block, 2};

  Rig rig;
  store_soc(rig.nv, 0.8);
  EcuApp app(kXcelsiorCharge40, rig.ecu_side, rig.nv);
  ASSERT_EQ(app.power_up(rig.now_us), Status::kOk);
  app.set_route_table(&table);
  std::uint16_t id = 1;
  float to_go_km = 4.5f;
  const auto run = [&](int ticks) {
    for (int k = 0; k < ticks; ++k) {
      if (rig.tick_count % 100 == 0) {
        bus::Route_Command r{};
        r.RouteId = id;
        r.RouteDistanceToGo_km = to_go_km;
        EXPECT_EQ(rig.test_side.send(frame_of(r)), Status::kOk);
      }
      rig.tick(app);
    }
  };
  const auto est_route_not_available = [&] {
    const hal::CanFrame* last = nullptr;
    for (const auto& f : rig.out) {
      if (f.id == bus::Est_Route::kId) last = &f;
    }
    bus::Est_Route::Raw raw{};
    EXPECT_NE(last, nullptr);
    if (last == nullptr) return false;
    EXPECT_EQ(bus::unpack(Span<const std::uint8_t>(last->data.data(), last->length), raw), Status::kOk);
    return raw.RouteCanComplete == bus::Est_Route::Meta::RouteCanComplete::kNotAvailable;
  };
  const auto& route = app.estimator().route();
  // Route 1, the first of the block: its 1.5 km left and route 2 after it (4.5 km to the block's end).
  run(1000);  // 225 steps, one every 2nd tick: the pass ends within 5 s
  EXPECT_EQ(app.route_id(), 1);
  EXPECT_EQ(route.later_routes(), 1u);
  ASSERT_TRUE(app.estimator().outputs().route_valid);
  EXPECT_NEAR(route.prediction().distance_m, 4500.0f, 1.0f);
  EXPECT_FALSE(est_route_not_available());
  const float block_J = route.prediction().traction_J;

  // RouteId 2: the block's second route, nothing after it; the old result is gone on that tick.
  id = 2;
  to_go_km = 2.5f;
  while (rig.tick_count % 100 != 0) run(1);
  run(1);
  EXPECT_EQ(app.route_id(), 2);
  EXPECT_EQ(route.later_routes(), 0u);
  EXPECT_FALSE(route.prediction().valid);
  EXPECT_FALSE(app.estimator().outputs().route_valid);
  run(150);  // Est_Route (1 s) sent since: NotAvailable, the pass not done
  EXPECT_TRUE(est_route_not_available());
  run(1000);
  ASSERT_TRUE(app.estimator().outputs().route_valid);
  EXPECT_NEAR(route.prediction().distance_m, 2500.0f, 1.0f);
  // 2.5 km uphill against 1.5 km flat + 3 km uphill: per metre more than the mix.
  EXPECT_GT(route.prediction().traction_J / 2500.0f, 1.1f * block_J / 4500.0f);

  // RouteId 5: in the table, not in the rest of the block: alone, in laps for the distance to go.
  id = 5;
  run(1000);
  EXPECT_EQ(route.later_routes(), 0u);
  ASSERT_TRUE(app.estimator().outputs().route_valid);
  EXPECT_NEAR(route.prediction().distance_m, 2500.0f, 1.0f);
  // RouteId 1 again: the block's cursor is past it (at route 2): alone as well.
  id = 1;
  run(1000);
  EXPECT_EQ(route.later_routes(), 0u);
  // An unknown RouteId: no route, nothing predicted.
  id = 9;
  run(300);
  EXPECT_FALSE(route.has_profile());
  EXPECT_FALSE(app.estimator().outputs().route_valid);
  EXPECT_TRUE(est_route_not_available());
}

}  // namespace
}  // namespace busrange::app
