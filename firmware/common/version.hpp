// Firmware version (semantic), broadcast on the bus with the parameter hash.
#pragma once

#include <cstdint>

namespace busrange {
struct FirmwareVersion {
  std::uint8_t major, minor, patch;
};
inline constexpr FirmwareVersion kFirmwareVersion{0, 1, 0};
}  // namespace busrange
