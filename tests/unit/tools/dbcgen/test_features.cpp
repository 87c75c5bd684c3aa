// Generator features on tests/fixtures/dbc/features.dbc (CRLF line endings): byte orders,
// signed, negative factor, float/double, multiplexing, CAN FD, standard vs extended ids.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>

#include "dbc/dbcfx_features.hpp"

namespace {

namespace fx = ::fx::features;
using busrange::Status;
using busrange::dbc::Validity;

template <std::size_t N>
busrange::Span<const std::uint8_t> span(const std::array<std::uint8_t, N>& a) {
  return busrange::Span<const std::uint8_t>(a.data(), N);
}

TEST(DbcFeatures, IntelMotorolaSignedNegativeFactor) {
  // bytes 01..08. IntelSigned 0|12@1-: 0x201 = 513 -> 513 * 0.5 - 10 = 246.5.
  // MotoUnsigned 23|10@0+: MSB at byte 2 bit 7: byte 2 (0x03) then the top 2 bits of
  // byte 3 (0x04 = 00000100 -> 00): 0x03 << 2 = 12.
  // MotoSigned 29|13@0-: byte 3 bits 5..0 (000100) then byte 4 bits 7..1 (0000010):
  // 0b0001000000010 = 514 -> 514 * -0.25 + 100 = -28.5. Gear 56|2: byte 7 = 0x08 -> 0.
  const std::array<std::uint8_t, 8> in{1, 2, 3, 4, 5, 6, 7, 8};
  fx::Mixed m{};
  ASSERT_EQ(decode(span(in), m), Status::kOk);
  EXPECT_DOUBLE_EQ(m.IntelSigned, 246.5);
  EXPECT_EQ(m.MotoUnsigned, 12);
  EXPECT_DOUBLE_EQ(m.MotoSigned, -28.5);
  EXPECT_EQ(m.Gear, 0);
  EXPECT_EQ(fx::Mixed::kCycleTime_ms, 20u);
  // Negative signed Intel: 0xFFF = -1 -> -10.5.
  const std::array<std::uint8_t, 8> neg{0xFF, 0x0F, 0, 0, 0, 0, 0, 0};
  ASSERT_EQ(decode(span(neg), m), Status::kOk);
  EXPECT_DOUBLE_EQ(m.IntelSigned, -10.5);
  EXPECT_STREQ(fx::Mixed::GearDescription(3), "Drive");
}

TEST(DbcFeatures, FloatAndDouble) {
  fx::ExtFloat f{};
  f.Temp = 21.5;  // float 21.5 = 0x41AC0000, little-endian in bytes 0-3
  f.Count = 0xDEADBEEFu;
  std::array<std::uint8_t, 8> out{};
  ASSERT_EQ(encode(f, busrange::Span<std::uint8_t>(out)), Status::kOk);
  EXPECT_EQ(out, (std::array<std::uint8_t, 8>{0x00, 0x00, 0xAC, 0x41, 0xEF, 0xBE, 0xAD, 0xDE}));
  f.Temp = 200.0;  // [-50|150]: saturates
  EXPECT_EQ(encode(f, busrange::Span<std::uint8_t>(out)), Status::kOutOfRange);
  fx::ExtFloat back{};
  ASSERT_EQ(decode(span(out), back), Status::kOk);
  EXPECT_DOUBLE_EQ(back.Temp, 150.0);

  fx::DoubleMsg d{};
  d.Value = -1.0 / 3.0;
  ASSERT_EQ(encode(d, busrange::Span<std::uint8_t>(out)), Status::kOk);
  double expected = -1.0 / 3.0;
  std::uint8_t bytes[8];
  std::memcpy(bytes, &expected, 8);  // the host is little-endian, as the signal (@1)
  EXPECT_EQ(0, std::memcmp(bytes, out.data(), 8));
}

TEST(DbcFeatures, StandardAndExtendedSameNumber) {
  EXPECT_EQ(fx::ExtFloat::kId, fx::StdSameId::kId);
  int ext = 0, std_ = 0;
  auto h = [&](const auto& msg, const auto&) {
    using M = std::decay_t<decltype(msg)>;
    if constexpr (std::is_same_v<M, fx::ExtFloat>) ++ext;
    if constexpr (std::is_same_v<M, fx::StdSameId>) ++std_;
  };
  const std::uint8_t data[8] = {};
  EXPECT_EQ(fx::dispatch(0x200, false, data, 2, h), Status::kOk);
  EXPECT_EQ(fx::dispatch(0x200, true, data, 8, h), Status::kOk);
  EXPECT_EQ(fx::dispatch(0x200, true, data, 2, h), Status::kWrongLength);
  EXPECT_EQ(ext, 1);
  EXPECT_EQ(std_, 1);
}

TEST(DbcFeatures, SimpleMultiplexing) {
  fx::SimpleMux m{};
  fx::SimpleMux::Validity v{};
  // Sel = 1 selects B (8|16 signed): 0xFFFB = -5; A is not decoded.
  const std::array<std::uint8_t, 8> in{1, 0xFB, 0xFF, 7, 0, 0, 0, 0};
  ASSERT_EQ(decode(span(in), m, &v), Status::kOk);
  EXPECT_EQ(m.B, -5);
  EXPECT_EQ(v.B, Validity::kValid);
  EXPECT_EQ(v.A, Validity::kNotPresent);
  EXPECT_DOUBLE_EQ(m.A, 0.0);
  EXPECT_EQ(m.Always, 7);
  // Sel = 0 selects A: 0xFFFB * 0.1 = 6553.1
  const std::array<std::uint8_t, 8> in0{0, 0xFB, 0xFF, 7, 0, 0, 0, 0};
  ASSERT_EQ(decode(span(in0), m, &v), Status::kOk);
  EXPECT_NEAR(m.A, 6553.1, 1e-9);
  EXPECT_EQ(v.B, Validity::kNotPresent);
  // Encode writes only the selected signal.
  fx::SimpleMux e{};
  e.Sel = 1;
  e.A = 1.0;
  e.B = -2;
  std::array<std::uint8_t, 8> out{};
  ASSERT_EQ(encode(e, busrange::Span<std::uint8_t>(out)), Status::kOk);
  EXPECT_EQ(out, (std::array<std::uint8_t, 8>{1, 0xFE, 0xFF, 0, 0, 0, 0, 0}));
}

TEST(DbcFeatures, ExtendedMultiplexing) {
  // SG_MUL_VAL_: Sub when Sel in 1-2; X when Sub in 0-3 (and Sub present); Y when Sel in 3-4 or 6.
  fx::ExtMux m{};
  fx::ExtMux::Validity v{};
  auto run = [&](std::uint8_t byte0) {
    const std::array<std::uint8_t, 8> in{byte0, 0x55, 0x34, 0x12, 0, 0, 0, 0};
    EXPECT_EQ(decode(span(in), m, &v), Status::kOk);
  };
  run(0x32);  // Sel 2, Sub 3
  EXPECT_EQ(v.Sub, Validity::kValid);
  EXPECT_EQ(m.Sub, 3);
  EXPECT_EQ(v.X, Validity::kValid);
  EXPECT_EQ(m.X, 0x55);
  EXPECT_EQ(v.Y, Validity::kNotPresent);
  run(0x42);  // Sel 2, Sub 4: X not selected
  EXPECT_EQ(v.X, Validity::kNotPresent);
  run(0x36);  // Sel 6: Y selected, Sub (and so X) not
  EXPECT_EQ(v.Sub, Validity::kNotPresent);
  EXPECT_EQ(v.X, Validity::kNotPresent);
  EXPECT_EQ(v.Y, Validity::kValid);
  EXPECT_EQ(m.Y, 0x1234);
  run(0x05);  // Sel 5: nothing but Sel (Y's m5 is overridden by SG_MUL_VAL_)
  EXPECT_EQ(v.Y, Validity::kNotPresent);
}

TEST(DbcFeatures, CanFd64Bytes) {
  EXPECT_EQ(fx::FdLong::kLength, 64u);
  EXPECT_TRUE(fx::FdLong::kIsFd);
  EXPECT_TRUE(fx::FdLong::kExtended);
  fx::FdLong m{};
  m.First = 0x1234;
  m.Mid = -1.0;   // raw -100 = 0xFF9C, Motorola from bit 255: byte 31 = 0xFF, byte 32 = 0x9C
  m.Last = 0xA5;  // byte 63
  std::array<std::uint8_t, 64> out{};
  ASSERT_EQ(encode(m, busrange::Span<std::uint8_t>(out)), Status::kOk);
  EXPECT_EQ(out[0], 0x34);
  EXPECT_EQ(out[1], 0x12);
  EXPECT_EQ(out[31], 0xFF);
  EXPECT_EQ(out[32], 0x9C);
  EXPECT_EQ(out[63], 0xA5);
  fx::FdLong back{};
  ASSERT_EQ(decode(span(out), back), Status::kOk);
  EXPECT_DOUBLE_EQ(back.Mid, -1.0);
  EXPECT_EQ(decode(busrange::Span<const std::uint8_t>(out.data(), 8), back),
            Status::kWrongLength);
}

}  // namespace
