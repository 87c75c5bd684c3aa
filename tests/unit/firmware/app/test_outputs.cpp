// The Est_* frames made by firmware/app/outputs.hpp, without a bus. Expected bytes are by hand
// from docs/can.md: raw = (phys - offset) / factor, Intel byte order, unused bits 1, AliveCounter
// in its 4 bits, byte 7 = CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor 0xFF) over the id (4 bytes
// big-endian) and bytes 0..6, computed bit by bit apart from the firmware's table.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "firmware/app/outputs.hpp"

namespace busrange::app {
namespace {

using Bytes = std::array<std::uint8_t, 8>;
using estimator::Signal;
using estimator::SignalFault;

Bytes payload(const hal::CanFrame& f) {
  Bytes b{};
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = f.data[i];
  return b;
}

void expect_header(const hal::CanFrame& f, std::uint32_t id) {
  EXPECT_EQ(f.id, id);
  EXPECT_TRUE(f.extended);
  EXPECT_FALSE(f.fd);
  EXPECT_EQ(f.length, 8u);
  EXPECT_EQ(f.timestamp_us, 0);  // the sender stamps it
}

TEST(Outputs, EstSoc) {
  Outputs o{};
  o.soc = 0.8f;               // 80 % / 0.0025 = 32000 = 0x7D00
  o.soc_model = 0.5f;         // 50 % / 0.0025 = 20000 = 0x4E20
  o.model_current_A = 100.0f;  // (100 + 1600) / 0.05 = 34000 = 0x84D0
  const hal::CanFrame f = make_est_soc(o, 5);
  expect_header(f, 0x18FF2080u);
  // byte 6: AliveCounter 5 in bits 48..51, bits 52..55 unused (1)
  EXPECT_EQ(payload(f), (Bytes{0x00, 0x7D, 0x20, 0x4E, 0xD0, 0x84, 0xF5, 0x54}));
}

// A SoC nothing has given yet (no voltage, no record) is NotAvailable (raw 0xFF00), not 50 %.
TEST(Outputs, EstSocNotKnownSaysNotAvailable) {
  Outputs o{};
  o.soc = 0.5f;
  o.soc_model = 0.5f;
  o.model_current_A = 100.0f;
  o.soc_valid = false;
  const hal::CanFrame f = make_est_soc(o, 5);
  EXPECT_EQ(payload(f)[0], 0x00);
  EXPECT_EQ(payload(f)[1], 0xFF);
  EXPECT_EQ(payload(f)[2], 0x00);
  EXPECT_EQ(payload(f)[3], 0xFF);
  EXPECT_EQ(payload(f)[4], 0xD0);  // the model's current is still sent
}

TEST(Outputs, EstEnergy) {
  Outputs o{};
  o.consumed_kWh = 12.5f;    // 250 = 0x00FA
  o.regenerated_kWh = 3.0f;  // 60 = 0x003C
  o.distance_km = 42.05f;    // 841 = 0x0349
  EXPECT_EQ(payload(make_est_energy(o, 15)), (Bytes{0xFA, 0x00, 0x3C, 0x00, 0x49, 0x03, 0xFF, 0x21}));
}

// Beyond the DBC range the frame holds the nearest value it can: the maximum raw 64255, not
// the J1939 error/not-available raws above it; below it and NaN: 0.
TEST(Outputs, EstEnergySaturatesToTheDbcRange) {
  Outputs o{};
  o.consumed_kWh = 4000.0f;  // > 3212.75: 64255 = 0xFAFF
  o.regenerated_kWh = -1.0f;
  o.distance_km = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(payload(make_est_energy(o, 0)), (Bytes{0xFF, 0xFA, 0x00, 0x00, 0x00, 0x00, 0xF0, 0x3E}));
}

TEST(Outputs, EstConsumptionNegativeAndPositive) {
  Outputs o{};
  o.trip_kWh_per_km = -0.5f;    // (-0.5 + 10) / 0.001 = 9500 = 0x251C
  o.window_kWh_per_km = 1.25f;  // 11250 = 0x2BF2
  // bytes 4..5 and the high nibble of byte 6: no signal (1)
  EXPECT_EQ(payload(make_est_consumption(o, 0)), (Bytes{0x1C, 0x25, 0xF2, 0x2B, 0xFF, 0xFF, 0xF0, 0x23}));
}

TEST(Outputs, EstRange) {
  Outputs o{};
  o.range_km = 123.4f;       // 1234 = 0x04D2
  o.range_low_km = 100.0f;   // 1000 = 0x03E8
  o.range_high_km = 150.0f;  // 1500 = 0x05DC
  EXPECT_EQ(payload(make_est_range(o, 3)), (Bytes{0xD2, 0x04, 0xE8, 0x03, 0xDC, 0x05, 0xF3, 0x76}));
}

// No range is NotAvailable (raw 0xFF00 each), not a valid 0 km: a range the estimator's
// sanitize caught (range_valid false), and a NaN that reaches the frame anyway.
TEST(Outputs, EstRangeWithoutARangeSaysNotAvailable) {
  Outputs o{};
  o.range_km = 123.4f;
  o.range_low_km = 100.0f;
  o.range_high_km = 150.0f;
  o.range_valid = false;
  const Bytes not_available{0x00, 0xFF, 0x00, 0xFF, 0x00, 0xFF, 0xF3, 0x82};
  EXPECT_EQ(payload(make_est_range(o, 3)), not_available);
  o.range_valid = true;
  o.range_km = o.range_low_km = o.range_high_km = std::nanf("");
  EXPECT_EQ(payload(make_est_range(o, 3)), not_available);
}

TEST(Outputs, EstDiagCountsSaturateAndTheSource) {
  estimator::FaultCounters c{};
  c.non_finite = 3;
  c.speed_gaps_bridged = 12;
  c.speed_gaps_flagged = 300;  // 255
  c.frames_lost = 70000;       // 64255 = 0xFAFF, below the J1939 NotAvailable raws
  // byte 3: ConfigSource 2 in bits 24..25, bits 26..31 unused (1): 0xFE; bytes 4..5 FramesLostCount
  EXPECT_EQ(payload(make_est_diag(c, ConfigSource::kFile, 5)), (Bytes{0x03, 0x0C, 0xFF, 0xFE, 0xFF, 0xFA, 0xF5, 0x90}));
  expect_header(make_est_diag(c, ConfigSource::kFile, 5), 0x18FF2880u);
  EXPECT_EQ(payload(make_est_diag(estimator::FaultCounters{}, ConfigSource::kBuiltIn, 0)),
            (Bytes{0x00, 0x00, 0x00, 0xFC, 0x00, 0x00, 0xF0, 0xF7}));
}

TEST(Outputs, EstRouteWithARoute) {
  Outputs o{};
  o.route_valid = true;
  o.route_can_complete = true;
  o.route_end_soc = 0.25f;     // (25 + 100) / 0.005 = 25000 = 0x61A8
  o.route_energy_kWh = 80.0f;  // 1600 = 0x0640
  // byte 2: RouteCanComplete 1 in bits 16..17, bits 18..23 unused: 0xFD
  EXPECT_EQ(payload(make_est_route(o, 7)), (Bytes{0xA8, 0x61, 0xFD, 0x40, 0x06, 0xFF, 0xF7, 0xF7}));
}

TEST(Outputs, EstRouteWithoutARouteSaysNotAvailable) {
  Outputs o{};
  o.route_valid = false;
  o.route_can_complete = true;  // not sent: no route
  // RouteSocAtEnd 0 % = 20000 = 0x4E20; RouteCanComplete raw 3 (NotAvailable): byte 2 0xFF
  EXPECT_EQ(payload(make_est_route(o, 7)), (Bytes{0x20, 0x4E, 0xFF, 0x00, 0x00, 0xFF, 0xF7, 0x2C}));
}

TEST(Outputs, EstStatusFlagsMasksSourceAndOverruns) {
  Outputs o{};
  o.current_source = estimator::CurrentSource::kInverters;  // 1
  const std::uint32_t faults = estimator::fault_bit(Signal::kBatteryCurrent, SignalFault::kStale) |      // mask bit 0
                               estimator::fault_bit(Signal::kVehicleSpeed, SignalFault::kStale) |        // bit 6
                               estimator::fault_bit(Signal::kAuxInverterCurrent, SignalFault::kRange) |  // bit 2
                               estimator::fault_bit(Signal::kBatteryTemperature, SignalFault::kJump) |   // bit 7
                               estimator::kFaultTimeBackwards | estimator::kFaultFramesLost;
  estimator::FaultCounters counters{};
  counters.overrun = 70000;  // saturates at 0xFFFF
  // byte 0: stale, out of range, jump, time backwards (bits 0..3), source 1 (bits 4..5),
  // frames lost (bit 6), bit 7 unused: 0b1101'1111; byte 1 stale mask 0x41; byte 4 range mask 0x04; byte 5 jump 0x80
  EXPECT_EQ(payload(make_est_status(o, faults, counters, 12)),
            (Bytes{0xDF, 0x41, 0xFF, 0xFF, 0x04, 0x80, 0xFC, 0x9E}));
}

TEST(Outputs, EstStatusWithoutFaults) {
  const Outputs o{};  // battery current, no fault
  const Bytes b = payload(make_est_status(o, 0, estimator::FaultCounters{}, 0));
  EXPECT_EQ(b[0], 0x80u);  // no flag, source 0, unused bit 7
  EXPECT_EQ(b[1], 0x00u);
  EXPECT_EQ(b[2], 0x00u);
  EXPECT_EQ(b[3], 0x00u);
  EXPECT_EQ(b[4], 0x00u);
  EXPECT_EQ(b[5], 0x00u);
}

TEST(Outputs, EstFaultCountersSumOverInputsAndSaturate) {
  estimator::FaultCounters c{};
  c.signal[estimator::index(Signal::kBatteryCurrent)][0] = 200;  // stale: 200 + 100 saturates at 255
  c.signal[estimator::index(Signal::kVehicleSpeed)][0] = 100;
  c.signal[estimator::index(Signal::kVehicleSpeed)][1] = 1;  // out of range: 1 + 2
  c.signal[estimator::index(Signal::kBatteryVoltage)][1] = 2;
  c.time_backwards = 2;
  c.current_fallback = 1000;  // 255
  EXPECT_EQ(payload(make_est_fault_counters(c, 7, 1)), (Bytes{0xFF, 0x03, 0x00, 0x02, 0xFF, 0x07, 0xF1, 0x55}));
}

TEST(Outputs, EstVersion) {
  // 0 | 1 << 4 | 0 << 12 | 0xDEADBEEF << 20 | 9 << 52, little-endian over bytes 0..6
  EXPECT_EQ(payload(make_est_version(FirmwareVersion{0, 1, 0}, 0xDEADBEEFu, 9)),
            (Bytes{0x10, 0x00, 0xF0, 0xEE, 0xDB, 0xEA, 0x9D, 0x4F}));
}

TEST(Outputs, AliveCounterKeepsItsFourBits) {
  const Outputs o{};
  EXPECT_EQ(make_est_soc(o, 0x13).data[6], make_est_soc(o, 0x03).data[6]);
  EXPECT_EQ(make_est_soc(o, 0x13).data[7], make_est_soc(o, 0x03).data[7]);
}

TEST(Outputs, MaskBitsInDocOrder) {
  EXPECT_EQ(mask_bit(Signal::kBatteryCurrent), 0x01u);
  EXPECT_EQ(mask_bit(Signal::kMotorInverterCurrent), 0x02u);
  EXPECT_EQ(mask_bit(Signal::kAuxInverterCurrent), 0x04u);
  EXPECT_EQ(mask_bit(Signal::kBatteryVoltage), 0x08u);
  EXPECT_EQ(mask_bit(Signal::kPackVoltage), 0x10u);
  EXPECT_EQ(mask_bit(Signal::kVehicleSpeed), 0x40u);
  EXPECT_EQ(mask_bit(Signal::kBatteryTemperature), 0x80u);
  EXPECT_EQ(mask_bit(Signal::kRouteDistanceToGo), 0x80u);
}

TEST(OutputSlot, DueEveryCycleOnItsGrid) {
  OutputSlot slot;
  const std::int64_t t0 = 1'000'000;
  EXPECT_TRUE(slot.due(t0, 100));  // at start
  for (std::int64_t t = t0 + 10'000; t < t0 + 100'000; t += 10'000) EXPECT_FALSE(slot.due(t, 100)) << t;
  EXPECT_TRUE(slot.due(t0 + 100'000, 100));
  // A late tick (5 ms) keeps the grid: the next is due at t0 + 200 ms, not at + 205 ms.
  EXPECT_TRUE(slot.due(t0 + 205'000, 100));
  EXPECT_FALSE(slot.due(t0 + 295'000, 100));
  EXPECT_TRUE(slot.due(t0 + 300'000, 100));
}

TEST(OutputSlot, AfterAGapItRestartsFromNow) {
  OutputSlot slot;
  EXPECT_TRUE(slot.due(0, 100));
  EXPECT_TRUE(slot.due(350'000, 100));  // 250 ms late: send now, next 100 ms from now
  EXPECT_FALSE(slot.due(400'000, 100));
  EXPECT_TRUE(slot.due(450'000, 100));
}

// The clock going back: due again at the old time if that is at most a cycle away, else at once.
TEST(OutputSlot, ClockBack) {
  OutputSlot slot;
  EXPECT_TRUE(slot.due(10'000'000, 1000));  // next at 11.0 s
  EXPECT_FALSE(slot.due(10'400'000, 1000));
  EXPECT_FALSE(slot.due(10'100'000, 1000));  // back, 0.9 s before the next: it waits
  EXPECT_TRUE(slot.due(9'900'000, 1000));    // back, 1.1 s before it: sends, next at 10.9 s
  EXPECT_FALSE(slot.due(10'890'000, 1000));
  EXPECT_TRUE(slot.due(10'900'000, 1000));
}

TEST(OutputSlot, AliveCounterCountsModulo16) {
  OutputSlot slot;
  for (int i = 0; i < 40; ++i) EXPECT_EQ(slot.take_alive_counter(), i % 16) << i;
}

}  // namespace
}  // namespace busrange::app
