// The bus DBC's generated code against bytes worked out by hand (docs/can.md layouts).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "dbc/busrange_dbc_bus.hpp"

namespace {

namespace bus = busrange::dbc::bus;
using busrange::Status;
using busrange::dbc::Validity;
using Bytes = std::array<std::uint8_t, 8>;

template <typename M>
Bytes encode_bytes(const M& msg, Status expected = Status::kOk) {
  Bytes out{};
  EXPECT_EQ(encode(msg, busrange::Span<std::uint8_t>(out)), expected);
  return out;
}

TEST(BusDbc, Ids) {
  // priority 3 << 26 | PGN 0xFF10 << 8 | SA 0xF3
  EXPECT_EQ(bus::BMS_BattCurrent::kId, (3u << 26) | (0xFF10u << 8) | 0xF3u);
  EXPECT_TRUE(bus::BMS_BattCurrent::kExtended);
  EXPECT_EQ(bus::BMS_BattCurrent::kCycleTime_ms, 10u);
  EXPECT_EQ(bus::PackMeter_Measure::kCycleTime_ms, 1000u);
  EXPECT_EQ(bus::VehicleSpeed::kCycleTime_ms, 100u);
  EXPECT_EQ(bus::Est_Soc::kId, (6u << 26) | (0xFF20u << 8) | 0x80u);
}

TEST(BusDbc, GoldenBattCurrent) {
  bus::BMS_BattCurrent m{};
  // (100 + 1600) / 0.05 = 34000 = 0x84D0, Intel: D0 84; unused bytes are 0xFF (J1939)
  m.BattCurrent_A = 100.0f;
  EXPECT_EQ(encode_bytes(m), (Bytes{0xD0, 0x84, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  // (-12.3 + 1600) / 0.05 = 31754 = 0x7C0A
  m.BattCurrent_A = -12.3f;
  EXPECT_EQ(encode_bytes(m), (Bytes{0x0A, 0x7C, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(BusDbc, RoundsToNearest) {
  bus::BMS_BattCurrent m{};
  m.BattCurrent_A = 100.024f;  // 34000.48 -> 34000 = 0x84D0
  EXPECT_EQ(encode_bytes(m)[0], 0xD0);
  m.BattCurrent_A = 100.026f;  // 34000.52 -> 34001 = 0x84D1
  EXPECT_EQ(encode_bytes(m)[0], 0xD1);
  m.BattCurrent_A = -1599.976f;  // 0.48 -> 0
  EXPECT_EQ(encode_bytes(m)[0], 0x00);
}

TEST(BusDbc, SaturatesAndReports) {
  bus::BMS_BattCurrent m{};
  bus::BMS_BattCurrent::Validity sat{};
  Bytes out{};
  m.BattCurrent_A = 2000.0f;  // above the DBC max 1612.75 -> raw 64255 = 0xFAFF, not wrapped
  EXPECT_EQ(encode(m, busrange::Span<std::uint8_t>(out), &sat), Status::kOutOfRange);
  EXPECT_EQ(sat.BattCurrent_A, Validity::kOutOfRange);
  EXPECT_EQ(out[0], 0xFF);
  EXPECT_EQ(out[1], 0xFA);
  m.BattCurrent_A = -2000.0f;  // below -1600 -> raw 0
  EXPECT_EQ(encode(m, busrange::Span<std::uint8_t>(out), &sat), Status::kOutOfRange);
  EXPECT_EQ(out[0], 0x00);
  EXPECT_EQ(out[1], 0x00);
  m.BattCurrent_A = std::numeric_limits<float>::quiet_NaN();  // NaN -> minimum, reported
  EXPECT_EQ(encode(m, busrange::Span<std::uint8_t>(out), &sat), Status::kOutOfRange);
  EXPECT_EQ(out[1], 0x00);
  m.BattCurrent_A = 1612.76f;  // within half a step of the max: rounding, not saturation
  EXPECT_EQ(encode(m, busrange::Span<std::uint8_t>(out), &sat), Status::kOk);
  EXPECT_EQ(sat.BattCurrent_A, Validity::kValid);
  EXPECT_EQ(out[1], 0xFA);

  bus::Route_Command r{};
  r.RouteId = 65000;  // integer signal: max 64255 = 0xFAFF
  EXPECT_EQ(encode_bytes(r, Status::kOutOfRange)[1], 0xFA);
}

TEST(BusDbc, J1939NotAvailableAndError) {
  bus::BMS_BattCurrent m{};
  bus::BMS_BattCurrent::Validity v{};
  auto decode_word = [&](std::uint8_t lo, std::uint8_t hi) {
    const Bytes in{lo, hi, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
    EXPECT_EQ(decode(busrange::Span<const std::uint8_t>(in), m, &v), Status::kOk);
    return v.BattCurrent_A;
  };
  EXPECT_EQ(decode_word(0xFF, 0xFF), Validity::kNotAvailable);  // 0xFFFF
  EXPECT_EQ(decode_word(0x00, 0xFF), Validity::kNotAvailable);  // 0xFF00
  EXPECT_EQ(decode_word(0xFF, 0xFE), Validity::kError);         // 0xFEFF
  EXPECT_EQ(decode_word(0x00, 0xFE), Validity::kError);         // 0xFE00
  EXPECT_EQ(decode_word(0x00, 0xFB), Validity::kOutOfRange);    // 0xFB00: reserved
  EXPECT_EQ(decode_word(0xFF, 0xFA), Validity::kValid);         // 0xFAFF: 64255 * 0.05 - 1600
  EXPECT_FLOAT_EQ(m.BattCurrent_A, 1612.75f);

  // 2-bit discrete (J1939: 2 error, 3 not available) and the 4-bit key state (14, 15).
  bus::Route_Command r{};
  bus::Route_Command::Validity rv{};
  const Bytes route{0x2C, 0x01, 0x10, 0x27, 0xFF, 0xFF, 0xFF, 0xFF};  // TripReset bits 32-33 = 3
  ASSERT_EQ(decode(busrange::Span<const std::uint8_t>(route), r, &rv), Status::kOk);
  EXPECT_EQ(r.RouteId, 300);                    // 0x012C
  EXPECT_FLOAT_EQ(r.RouteDistanceToGo_km, 100.0f);  // 0x2710 = 10000 * 0.01
  EXPECT_EQ(rv.TripReset, Validity::kNotAvailable);
  bus::Body_Status b{};
  bus::Body_Status::Validity bv{};
  const Bytes body{0xFE, 0x40, 0x25, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};  // KeyState = 0xE
  ASSERT_EQ(decode(busrange::Span<const std::uint8_t>(body), b, &bv), Status::kOk);
  EXPECT_EQ(bv.KeyState, Validity::kError);
  EXPECT_EQ(b.KeyState, 14);

  // The sender sets a raw to NotAvailable explicitly.
  bus::Est_Soc::Raw raw{};
  raw.SocModel_pct = bus::Est_Soc::Meta::SocModel_pct::kNotAvailable;
  Bytes out{};
  ASSERT_EQ(pack(raw, busrange::Span<std::uint8_t>(out)), Status::kOk);
  EXPECT_EQ(out[2], 0x00);
  EXPECT_EQ(out[3], 0xFF);
}

TEST(BusDbc, GoldenBodyStatus) {
  bus::Body_Status m{};
  m.KeyState = static_cast<std::uint8_t>(bus::Body_Status::KeyStateValues::kRun);  // 2
  m.AmbientTemp_degC = 25.0f;  // (25 + 273) / 0.03125 = 9536 = 0x2540
  // byte 0: KeyState in the low nibble, unused high nibble sent as 1s -> 0xF2
  EXPECT_EQ(encode_bytes(m), (Bytes{0xF2, 0x40, 0x25, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  EXPECT_STREQ(bus::Body_Status::KeyStateDescription(2), "Run");
  EXPECT_EQ(bus::Body_Status::KeyStateDescription(7), nullptr);
}

TEST(BusDbc, GoldenVersionAndChecksum) {
  bus::Est_Version m{};
  m.FwVersionMajor = 0;
  m.FwVersionMinor = 1;   // bits 4-11  -> byte 0 = 0x10
  m.FwVersionPatch = 0;   // bits 12-19
  m.ParamHash = 0x12345678u;  // bits 20-51: byte 2 high nibble 8, bytes 3-5 67 45 23, byte 6 low 1
  m.AliveCounter = 5;     // bits 52-55 -> byte 6 = 0x51
  Bytes out = encode_bytes(m);
  EXPECT_EQ(out, (Bytes{0x10, 0x00, 0x80, 0x67, 0x45, 0x23, 0x51, 0x00}));
  out[7] = busrange::dbc::frame_checksum(bus::Est_Version::kId, out.data(), out.size());
  bus::Est_Version back{};
  ASSERT_EQ(decode(busrange::Span<const std::uint8_t>(out), back), Status::kOk);
  EXPECT_EQ(back.ParamHash, 0x12345678u);
  EXPECT_EQ(back.Checksum, out[7]);
}

TEST(BusDbc, Crc8SaeJ1850) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(busrange::dbc::crc8_sae_j1850(check, sizeof check), 0x4B);  // catalogued check value
  // frame_checksum = CRC over id bytes (big-endian) then bytes 0..6
  const std::uint8_t frame[8] = {1, 2, 3, 4, 5, 6, 7, 0xAA};
  const std::uint8_t joined[11] = {0x18, 0xFF, 0x20, 0x80, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(busrange::dbc::frame_checksum(0x18FF2080u, frame, 8),
            busrange::dbc::crc8_sae_j1850(joined, sizeof joined));
  EXPECT_NE(busrange::dbc::frame_checksum(0x18FF2081u, frame, 8),
            busrange::dbc::frame_checksum(0x18FF2080u, frame, 8));
}

// The table-driven update is the bit-by-bit register, from every start value over every byte
// and over a frame's worth of bytes.
TEST(BusDbc, Crc8TableMatchesTheBitwiseRegister) {
  for (unsigned crc = 0; crc < 256; ++crc) {
    for (unsigned b = 0; b < 256; ++b) {
      const std::uint8_t x = static_cast<std::uint8_t>(b);
      ASSERT_EQ(busrange::dbc::crc8_sae_j1850_update(static_cast<std::uint8_t>(crc), &x, 1),
                busrange::dbc::detail::crc8_sae_j1850_bitwise(static_cast<std::uint8_t>(crc), &x, 1));
    }
  }
  const std::uint8_t frame[11] = {0x18, 0xFF, 0x20, 0x80, 0xDE, 0xAD, 0xBE, 0xEF, 0x00, 0x7F, 0x80};
  EXPECT_EQ(busrange::dbc::crc8_sae_j1850_update(0xFF, frame, sizeof frame),
            busrange::dbc::detail::crc8_sae_j1850_bitwise(0xFF, frame, sizeof frame));
}

TEST(BusDbc, GoldenConsumptionNegative) {
  bus::Est_Consumption m{};
  m.ConsumptionTrip_kWhPerKm = -0.5f;     // (-0.5 + 10) / 0.001 = 9500 = 0x251C
  m.ConsumptionRolling_kWhPerKm = 1.25f;  // 11250 = 0x2BF2
  m.AliveCounter = 15;
  EXPECT_EQ(encode_bytes(m), (Bytes{0x1C, 0x25, 0xF2, 0x2B, 0xFF, 0xFF, 0xFF, 0x00}));
}

struct Recorder {
  int batt = 0;
  int other = 0;
  float current = 0;
  void operator()(const bus::BMS_BattCurrent& m, const bus::BMS_BattCurrent::Validity&) {
    ++batt;
    current = m.BattCurrent_A;
  }
  template <typename M, typename V>
  void operator()(const M&, const V&) {
    ++other;
  }
};

TEST(BusDbc, Dispatcher) {
  Recorder r;
  const Bytes in{0xD0, 0x84, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  EXPECT_EQ(bus::dispatch(bus::BMS_BattCurrent::kId, true, in.data(), 8, r), Status::kOk);
  EXPECT_EQ(r.batt, 1);
  EXPECT_FLOAT_EQ(r.current, 100.0f);
  EXPECT_EQ(bus::dispatch(bus::BMS_BattCurrent::kId, true, in.data(), 7, r),
            Status::kWrongLength);
  EXPECT_EQ(bus::dispatch(0x0CFF10F4u, true, in.data(), 8, r), Status::kUnknownId);
  // Same number as a standard id: not the message. 11-bit ids above 0x7FF do not exist.
  EXPECT_EQ(bus::dispatch(0x10F3u, false, in.data(), 8, r), Status::kUnknownId);
  EXPECT_EQ(bus::dispatch(bus::BMS_BattCurrent::kId | 0x80000000u, true, in.data(), 8, r),
            Status::kUnknownId);
  EXPECT_EQ(bus::dispatch(bus::Est_Soc::kId, true, in.data(), 8, r), Status::kOk);
  EXPECT_EQ(r.batt, 1);
  EXPECT_EQ(r.other, 1);
}

TEST(BusDbc, WrongLengthAndSmallBuffer) {
  bus::VehicleSpeed m{};
  const std::uint8_t in[9] = {};
  EXPECT_EQ(decode(busrange::Span<const std::uint8_t>(in, 9), m), Status::kWrongLength);
  EXPECT_EQ(decode(busrange::Span<const std::uint8_t>(in, 0), m), Status::kWrongLength);
  std::uint8_t out[7];
  EXPECT_EQ(encode(m, busrange::Span<std::uint8_t>(out, 7)), Status::kBufferTooSmall);
}

}  // namespace
