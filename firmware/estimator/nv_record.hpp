// The estimator's non-volatile record: what must survive a key-off (SoC, the capacity
// estimate and its open measurement). A fixed little-endian layout with a magic, a
// version and a CRC-32, so a blank, torn or older record is recognised and not used.
//
//   offset size  field
//   0      4     magic "BRNV"
//   4      2     version (kNvVersion)
//   6      2     payload length (kNvPayloadSize)
//   8      8     soc, 1e-9 units (int64)
//   16     8     capacity, uA*s (int64)
//   24     8     charge counted since the capacity anchor, uA*s (int64, signed)
//   32     8     anchor SoC from OCV, 1e-9 units (int64; < 0: no anchor)
//   40     8     saved at, microseconds of the app's clock (int64)
//   48     4     CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF) of bytes 0..47
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/common/span.hpp"
#include "firmware/common/status.hpp"

namespace busrange::estimator {

inline constexpr std::uint16_t kNvVersion = 1;
inline constexpr std::size_t kNvPayloadSize = 40;
inline constexpr std::size_t kNvRecordSize = 8 + kNvPayloadSize + 4;

struct PersistentState {
  double soc = 0.0;                    // 0..1
  double capacity_As = 0.0;            // > 0
  std::int64_t charge_since_anchor_uAs = 0;
  double anchor_soc = -1.0;            // < 0: no anchor yet
  std::int64_t saved_at_us = 0;
};

constexpr std::uint32_t crc32(const std::uint8_t* data, std::size_t len) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < len; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) != 0 ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
  }
  return ~crc;
}

namespace nv_detail {
inline void put(std::uint8_t* p, std::uint64_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint64_t get(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
inline std::int64_t to_fixed(double v, double scale) {
  const double s = v * scale;
  return static_cast<std::int64_t>(s < 0 ? s - 0.5 : s + 0.5);
}
}  // namespace nv_detail

// Writes the record into `out`. Returns: the size (kNvRecordSize); kBufferTooSmall.
inline Result<std::size_t> encode_nv_record(const PersistentState& s, Span<std::uint8_t> out) {
  using namespace nv_detail;
  if (out.size() < kNvRecordSize) return Status::kBufferTooSmall;
  std::uint8_t* p = out.data();
  p[0] = 'B'; p[1] = 'R'; p[2] = 'N'; p[3] = 'V';
  put(p + 4, kNvVersion, 2);
  put(p + 6, kNvPayloadSize, 2);
  put(p + 8, static_cast<std::uint64_t>(to_fixed(s.soc, 1e9)), 8);
  put(p + 16, static_cast<std::uint64_t>(to_fixed(s.capacity_As, 1e6)), 8);
  put(p + 24, static_cast<std::uint64_t>(s.charge_since_anchor_uAs), 8);
  put(p + 32, static_cast<std::uint64_t>(s.anchor_soc < 0 ? -1 : to_fixed(s.anchor_soc, 1e9)), 8);
  put(p + 40, static_cast<std::uint64_t>(s.saved_at_us), 8);
  put(p + 48, crc32(p, 48), 4);
  return kNvRecordSize;
}

// Reads a record. Returns: the state; kParseError (wrong magic, version, length or CRC,
// or a value out of its range: the record is not used).
inline Result<PersistentState> decode_nv_record(Span<const std::uint8_t> in) {
  using namespace nv_detail;
  const std::uint8_t* p = in.data();
  if (in.size() != kNvRecordSize || p[0] != 'B' || p[1] != 'R' || p[2] != 'N' || p[3] != 'V' ||
      get(p + 4, 2) != kNvVersion || get(p + 6, 2) != kNvPayloadSize || get(p + 48, 4) != crc32(p, 48)) {
    return Status::kParseError;
  }
  PersistentState s;
  const auto i64 = [&](std::size_t off) { return static_cast<std::int64_t>(get(p + off, 8)); };
  s.soc = static_cast<double>(i64(8)) * 1e-9;
  s.capacity_As = static_cast<double>(i64(16)) * 1e-6;
  s.charge_since_anchor_uAs = i64(24);
  s.anchor_soc = i64(32) < 0 ? -1.0 : static_cast<double>(i64(32)) * 1e-9;
  s.saved_at_us = i64(40);
  if (!(s.soc >= 0.0 && s.soc <= 1.0) || !(s.capacity_As > 0.0) || s.anchor_soc > 1.0) {
    return Status::kParseError;
  }
  return s;
}

}  // namespace busrange::estimator
