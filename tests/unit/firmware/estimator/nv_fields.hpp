// A record of given fields for the NV tests of the parts that keep a byte in it (the charge
// limit's knee, the heater's power): encoded, for a test to read its bytes and decode it back.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/common/span.hpp"
#include "firmware/estimator/nv_record.hpp"

namespace busrange::estimator::test {

// f's record (a capacity of 1 uA s if f has none: a record needs one). Empty if it does not encode.
inline std::array<std::uint8_t, kNvRecordSize> encoded_record(NvFields f) {
  std::array<std::uint8_t, kNvRecordSize> rec{};
  if (f.capacity_uAs == 0) f.capacity_uAs = 1;
  if (!encode_nv_record(f, Span<std::uint8_t>(rec.data(), rec.size())).ok()) rec.fill(0);
  return rec;
}

inline Result<NvFields> decoded(const std::array<std::uint8_t, kNvRecordSize>& rec) {
  return decode_nv_fields(Span<const std::uint8_t>(rec.data(), rec.size()));
}

}  // namespace busrange::estimator::test
