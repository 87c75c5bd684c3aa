// A deterministic candump log of the bus's input messages at their DBC cycle times
// (thesis Table 3: 10 ms currents and DC-DC voltage, 100 ms speed, 1 s pack voltage and
// clamp current, the other inputs at theirs), for benchmarks and tests. Host-only.
#pragma once

#include <cstdint>
#include <string>

#include "firmware/common/status.hpp"

namespace busrange::logtool {

struct SynthOptions {
  std::uint64_t frames = 1'000'000;
  std::int64_t start_us = 1'700'000'000'000'000;  // 2023-11-14, a plausible Unix time
  std::string interface = "can0";
};

// Writes `options.frames` frames in time order (".gz" paths compressed); the same
// options give the same bytes. Values follow integer-only ramps so no libm can change them.
// Returns: kOk; kNotFound/kIoError (`error` says why).
Status write_synth_log(const std::string& path, const SynthOptions& options, std::string& error);

}  // namespace busrange::logtool
