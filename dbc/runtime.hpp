// Runtime shared by every header that tools/dbcgen generates: the per-signal validity,
// the rounding used on encode, and the frame checksum of docs/can.md. Core code: no heap,
// no exceptions, no libm.
#pragma once

#include <cstddef>
#include <cstdint>

namespace busrange::dbc {

// What decode says about one signal (encode reports kOutOfRange for a saturated signal).
enum class Validity : std::uint8_t {
  kValid = 0,
  kNotPresent,    // multiplexed signal that the frame's multiplexer value does not select
  kNotAvailable,  // J1939 "not available" raw value (VAL_ "NotAvailable", docs/can.md)
  kError,         // J1939 "error indicator" raw value (VAL_ "Error")
  kOutOfRange,    // raw value outside the DBC [min|max] (decode) or saturated (encode)
};

constexpr const char* to_string(Validity v) {
  switch (v) {
    case Validity::kValid: return "valid";
    case Validity::kNotPresent: return "not present";
    case Validity::kNotAvailable: return "not available";
    case Validity::kError: return "error";
    case Validity::kOutOfRange: return "out of range";
  }
  return "unknown validity";
}

enum class ValueType : std::uint8_t { kInteger, kFloat32, kFloat64 };

// Rounds x to the nearest integer, halves away from zero. x must be finite and inside T's
// range and |x| below the mantissa limit of P (the generator guarantees both). Written
// without libm and without x + 0.5, which rounds wrongly at 0.49999997f.
template <typename T, typename P>
constexpr T round_to_nearest(P x) {
  T t = static_cast<T>(x);  // truncates toward zero
  const P fraction = x - static_cast<P>(t);  // exact: x and t are within 1 of each other
  if (fraction >= static_cast<P>(0.5)) {
    ++t;
  } else if (fraction <= static_cast<P>(-0.5)) {
    --t;
  }
  return t;
}

namespace detail {
// CRC-8 SAE J1850 register update (poly 0x1D, not reflected), bit by bit: the definition, and
// the table's source.
constexpr std::uint8_t crc8_sae_j1850_bitwise(std::uint8_t crc, const std::uint8_t* data, std::size_t len) {
  for (std::size_t i = 0; i < len; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ data[i]);
    for (int bit = 0; bit < 8; ++bit) {
      const unsigned shifted = static_cast<unsigned>(crc) << 1u;  // unsigned: no sign conversion
      crc = static_cast<std::uint8_t>((crc & 0x80u) != 0 ? shifted ^ 0x1Du : shifted);
    }
  }
  return crc;
}

// The register after one byte x, from 0: a byte costs one lookup instead of eight shifts (on
// the ECU, ~6 instructions a byte instead of ~50; 256 B of flash).
struct Crc8Table {
  std::uint8_t next[256];
};
constexpr Crc8Table make_crc8_table() {
  Crc8Table t{};
  for (unsigned b = 0; b < 256; ++b) {
    const std::uint8_t x = static_cast<std::uint8_t>(b);
    t.next[b] = crc8_sae_j1850_bitwise(0, &x, 1);
  }
  return t;
}
inline constexpr Crc8Table kCrc8Table = make_crc8_table();
}  // namespace detail

// CRC-8 SAE J1850 register update (poly 0x1D, not reflected), without the final xor.
constexpr std::uint8_t crc8_sae_j1850_update(std::uint8_t crc, const std::uint8_t* data,
                                             std::size_t len) {
  for (std::size_t i = 0; i < len; ++i) crc = detail::kCrc8Table.next[crc ^ data[i]];
  return crc;
}

// CRC-8 SAE J1850: init 0xFF, final xor 0xFF; the check value over "123456789" is 0x4B.
constexpr std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t len) {
  return static_cast<std::uint8_t>(crc8_sae_j1850_update(0xFFu, data, len) ^ 0xFFu);
}

// Checksum of a busrange output frame (docs/can.md): CRC-8 SAE J1850 over the 29-bit id
// as 4 bytes big-endian, then payload bytes 0..len-2. The result goes in the last byte.
constexpr std::uint8_t frame_checksum(std::uint32_t id, const std::uint8_t* data,
                                      std::size_t len) {
  const std::uint8_t id_bytes[4] = {
      static_cast<std::uint8_t>(id >> 24), static_cast<std::uint8_t>(id >> 16),
      static_cast<std::uint8_t>(id >> 8), static_cast<std::uint8_t>(id)};
  std::uint8_t crc = crc8_sae_j1850_update(0xFFu, id_bytes, 4);
  crc = crc8_sae_j1850_update(crc, data, len == 0 ? 0 : len - 1);
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

}  // namespace busrange::dbc
