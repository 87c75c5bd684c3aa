// libFuzzer: the candump line parser never crashes, and whatever it accepts formats back
// into a line that parses to the same frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "hal/log/candump_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace busrange;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  hal::CanFrame frame{};
  std::string_view iface;
  const char* reason = nullptr;
  if (hal::candump::parse_line(line, frame, iface, reason) != Status::kOk) {
    if (reason == nullptr) std::abort();  // a rejection always says why
    return 0;
  }
  char out[hal::candump::kMaxLineLength];
  const std::size_t n = hal::candump::format_line(frame, iface, out, sizeof out);
  if (n == 0) return 0;  // e.g. a timestamp format_line cannot write
  hal::CanFrame again{};
  std::string_view iface2;
  if (hal::candump::parse_line(std::string_view(out, n - 1), again, iface2, reason) != Status::kOk) std::abort();
  if (!hal::same_content(frame, again) || again.timestamp_us != frame.timestamp_us || iface2 != iface) std::abort();
  return 0;
}
