// CRC-32 (IEEE 802.3: reflected, polynomial 0xEDB88320, init and final xor 0xFFFFFFFF), the
// check of the NV record, the route image and the weights file. Bitwise: these are read at
// start-up only, so no 1 KB table in flash.
#pragma once

#include <cstddef>
#include <cstdint>

namespace busrange {

// The CRC of a stream taken a byte at a time: update() each byte, value() at the end.
class Crc32 {
 public:
  constexpr void update(std::uint8_t byte) {
    state_ ^= byte;
    for (int bit = 0; bit < 8; ++bit) state_ = (state_ & 1u) != 0 ? (state_ >> 1) ^ 0xEDB88320u : state_ >> 1;
  }
  constexpr std::uint32_t value() const { return ~state_; }

 private:
  std::uint32_t state_ = 0xFFFFFFFFu;
};

constexpr std::uint32_t crc32(const std::uint8_t* data, std::size_t len) {
  Crc32 c;
  for (std::size_t i = 0; i < len; ++i) c.update(data[i]);
  return c.value();
}

}  // namespace busrange
