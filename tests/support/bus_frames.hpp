// Input frames for tests and benchmarks: a message of the bus DBC encoded with the
// generated code, as a node on the bus would send it.
#pragma once

#include <cstdint>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/common/span.hpp"
#include "firmware/common/status.hpp"
#include "hal/can_bus.hpp"
#include "hal/can_frame.hpp"

namespace busrange::testing {

// The frame of message `m`; `status` (optional) gets encode's result (kOutOfRange: a
// signal was saturated, the frame holds the nearest value).
template <typename M>
hal::CanFrame frame_of(const M& m, Status* status = nullptr) {
  hal::CanFrame f;
  f.id = M::kId;
  f.extended = M::kExtended;
  f.length = static_cast<std::uint8_t>(M::kLength);
  const Status s = dbc::bus::encode(m, Span<std::uint8_t>(f.data.data(), M::kLength));
  if (status != nullptr) *status = s;
  return f;
}

// Encodes `m` and sends it on `b`. Returns the first failure: encode's, then send's.
template <typename M>
Status send(hal::CanBus& b, const M& m) {
  Status encoded = Status::kOk;
  const hal::CanFrame f = frame_of(m, &encoded);
  const Status sent = b.send(f);
  return encoded != Status::kOk ? encoded : sent;
}

}  // namespace busrange::testing
