// libFuzzer: the generated bus decoder takes any id, length and payload without a crash,
// and decode/encode is idempotent after one round: encode(decode(encode(decode(x))))
// gives the same bytes as encode(decode(x)).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "dbc/busrange_dbc_bus.hpp"

namespace {

struct RoundTrip {
  template <typename M, typename V>
  void operator()(const M& msg, const V&) {
    std::uint8_t first[M::kLength];
    std::uint8_t second[M::kLength];
    (void)busrange::dbc::bus::encode(msg, busrange::Span<std::uint8_t>(first), nullptr);
    M back{};
    if (busrange::dbc::bus::decode(busrange::Span<const std::uint8_t>(first, M::kLength), back, nullptr) !=
        busrange::Status::kOk) {
      std::abort();
    }
    (void)busrange::dbc::bus::encode(back, busrange::Span<std::uint8_t>(second), nullptr);
    if (std::memcmp(first, second, M::kLength) != 0) std::abort();
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 5) return 0;
  std::uint32_t id;
  std::memcpy(&id, data, 4);
  const bool extended = (data[4] & 0x80u) != 0;
  const std::size_t len = data[4] & 0x7Fu;
  const std::uint8_t* payload = data + 5;
  const std::size_t avail = size - 5;
  RoundTrip check;
  // Fuzz the id freely, and half the time aim at a real message so decoding is reached.
  busrange::dbc::bus::for_each_message([&](auto tag) {
    using M = typename decltype(tag)::type;
    if ((id & 0x1Fu) == (M::kId & 0x1Fu) && (data[4] & 0x40u)) id = M::kId;
  });
  (void)busrange::dbc::bus::dispatch(id, extended, payload, len < avail ? len : avail, check);
  return 0;
}
