// The estimator's non-volatile record: what must survive a key-off (SoC, the capacity
// estimate with its variance and open measurement, the consumption learnt per SoC band). A
// fixed little-endian layout with a magic, a version and a CRC-32, so a blank or torn record
// is recognised and not used; a version-1 record (before the learning in service) is read
// for what it has. The ECU works on NvFields, the record's own integer units (no double);
// PersistentState is the same in SI doubles for host tools and tests.
//
//   offset size  field
//   0      4     magic "BRNV"
//   4      2     version (kNvVersion = 2)
//   6      2     payload length (kNvPayloadSize)
//   8      8     soc, 1e-9 units (int64)
//   16     8     capacity, uA*s (int64)
//   24     8     charge counted since the capacity anchor, uA*s (int64, signed)
//   32     8     anchor SoC from OCV, 1e-9 units (int64; < 0: no anchor)
//   40     8     saved at, microseconds of the app's clock (int64)
//   48     8     capacity variance, (capacity / nominal)^2 in 1e-12 units (int64; 0: the prior)
//   56     8     anchor SoC error (1 sigma), 1e-9 units (int64)
//   64     8     SoC drift bound since the last OCV point, uA*s (int64)
//   72     8     current-sensor drift over the capacity window, uA*s (int64)
//   80     20    learnt consumption, J/m per SoC band of 0.1 (10 x uint16; 0: not learnt)
//   100    10    the weight of each band's rate, km (10 x uint8)
//   110    1     the BMS charge limit's knee, 1/250 of SoC (0: not learnt; 0..250)
//   111    1     the battery heater's learnt power, 250 W units (0: not learnt)
//   112    8     the SoC's last OCV point error (1 sigma), 1e-9 units (int64)
//   120    4     CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF) of bytes 0..119
// Version 1 ended at offset 48 with its CRC (52 bytes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "firmware/common/crc32.hpp"
#include "firmware/common/span.hpp"
#include "firmware/common/status.hpp"
#include "firmware/estimator/service_memory.hpp"
#include "firmware/numerics/count_scale.hpp"
#include "firmware/numerics/float_bits.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

inline constexpr std::uint16_t kNvVersion = 2;
inline constexpr std::size_t kNvPayloadSize = 112;
inline constexpr std::size_t kNvRecordSize = 8 + kNvPayloadSize + 4;
inline constexpr std::size_t kNvRecordSizeV1 = 52;
// The storage a record needs (hal::MemoryNvStorage<kNvStorageSize> in tests and tools).
inline constexpr std::size_t kNvStorageSize = 128;
static_assert(kNvRecordSize <= kNvStorageSize, "the record outgrew its storage");

// The record's fields in its own integer units: what the ECU encodes and decodes, with no
// double (a float ECU would emulate every double operation in software).
struct NvFields {
  std::int64_t soc_e9 = 0;                   // 1e-9 units, 0..1e9
  std::int64_t capacity_uAs = 0;             // > 0
  std::int64_t charge_since_anchor_uAs = 0;
  std::int64_t anchor_soc_e9 = -1;           // < 0: no anchor yet
  std::int64_t saved_at_us = 0;
  std::int64_t capacity_variance_e12 = 0;    // relative^2; 0: unknown (the prior)
  std::int64_t anchor_sigma_e9 = 0;
  std::int64_t soc_drift_uAs = 0;
  std::int64_t capacity_drift_uAs = 0;
  LearntConsumption learnt{};
  std::uint8_t charge_knee_250 = 0;          // ChargeLimitLearner::stored_knee (0: not learnt)
  std::uint8_t heater_250W = 0;              // HeaterLearner::stored_power (0: not learnt)
  std::int64_t soc_sigma_e9 = 50'000'000;    // of the SoC's last OCV point; 5 pp: not known
};

// The same state in SI units and doubles, for host tools and tests (never on the ECU).
struct PersistentState {
  double soc = 0.0;                    // 0..1
  double capacity_As = 0.0;            // > 0
  std::int64_t charge_since_anchor_uAs = 0;
  double anchor_soc = -1.0;            // < 0: no anchor yet
  std::int64_t saved_at_us = 0;
  double capacity_variance = 0.0;      // relative^2; 0: unknown (the prior)
  double anchor_sigma = 0.0;
  std::int64_t soc_drift_uAs = 0;
  std::int64_t capacity_drift_uAs = 0;
  LearntConsumption learnt{};
  double charge_knee_soc = 0.0;        // the BMS charge limit's knee (0: not learnt)
  double heater_W = 0.0;               // the battery heater's learnt power (0: not learnt)
  double soc_sigma = 0.05;             // of the SoC's last OCV point; 5 pp: not known
};

using busrange::crc32;  // the record's check (firmware/common/crc32.hpp)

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
using numerics::fixed_of_float;  // a float into the record's units without double
// For Fixed<F>: per_unit x 2^-F (into the record) or 2^F / per_unit (out of it) as m x 2^-s,
// in integers only (per_unit normalised into [2^30, 2^31); the quotient by udiv64_32).
template <int F>
constexpr numerics::count_scale_detail::Factor record_factor(std::uint64_t per_unit, bool inverse) {
  int k = 0;  // per_unit ~ p 2^k
  std::uint64_t p = per_unit == 0 ? 1 : per_unit;
  while (p >= (std::uint64_t{1} << 31)) {
    p = (p + 1) >> 1;
    ++k;
  }
  while (p < (std::uint64_t{1} << 30)) {
    p <<= 1;
    --k;
  }
  numerics::count_scale_detail::Factor f;
  if (!inverse) {
    f.m = static_cast<std::uint32_t>(p);
    f.s = F - k;
    return f;
  }
  std::uint64_t m = numerics::fixed_detail::udiv64_32_round(std::uint64_t{1} << 61, static_cast<std::uint32_t>(p));
  int s = 61 + k - F;
  if (m >= (std::uint64_t{1} << 31)) {
    m >>= 1;
    --s;
  }
  f.m = static_cast<std::uint32_t>(m);
  f.s = s;
  return f;
}
// |v| x m x 2^-s with v's sign, held inside +-limit.
inline std::int64_t signed_mul_shift(std::int64_t v, numerics::count_scale_detail::Factor f, std::uint64_t limit) {
  const bool negative = v < 0;
  const std::uint64_t mag = negative ? 0u - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
  const auto q = static_cast<std::int64_t>(numerics::count_scale_detail::mul_shift(mag, f.m, f.s, limit));
  return negative ? -q : q;
}
}  // namespace nv_detail

// A value of the scalar T into the record's units (per_unit of them per unit), and back.
// double: the host reference's arithmetic; float and Fixed: integer (and float) operations only.
template <typename T>
std::int64_t nv_fixed(T v, std::uint64_t per_unit) {
  if constexpr (std::is_same_v<T, float>) {
    return nv_detail::fixed_of_float(v, per_unit);
  } else if constexpr (std::is_same_v<T, double>) {
    return nv_detail::to_fixed(static_cast<double>(v), static_cast<double>(per_unit));
  } else {
    return nv_detail::signed_mul_shift(v.raw(), nv_detail::record_factor<T::kFractionBits>(per_unit, false),
                                       std::uint64_t{1} << 62);
  }
}
template <typename T>
T nv_value(std::int64_t v, std::uint64_t per_unit) {
  if constexpr (std::is_same_v<T, float>) {
    return numerics::from_count<float>(v) / numerics::from_count<float>(static_cast<std::int64_t>(per_unit));
  } else if constexpr (std::is_same_v<T, double>) {
    return static_cast<T>(v) * (T(1) / static_cast<T>(per_unit));
  } else {
    const std::int64_t raw =
        nv_detail::signed_mul_shift(v, nv_detail::record_factor<T::kFractionBits>(per_unit, true), std::uint64_t{1} << 32);
    return T::from_raw(numerics::fixed_detail::saturate(raw));
  }
}

// Writes the record into `out`. Returns: the size (kNvRecordSize); kBufferTooSmall.
inline Result<std::size_t> encode_nv_record(const NvFields& s, Span<std::uint8_t> out) {
  using namespace nv_detail;
  if (out.size() < kNvRecordSize) return Status::kBufferTooSmall;
  std::uint8_t* p = out.data();
  p[0] = 'B'; p[1] = 'R'; p[2] = 'N'; p[3] = 'V';
  put(p + 4, kNvVersion, 2);
  put(p + 6, kNvPayloadSize, 2);
  put(p + 8, static_cast<std::uint64_t>(s.soc_e9), 8);
  put(p + 16, static_cast<std::uint64_t>(s.capacity_uAs), 8);
  put(p + 24, static_cast<std::uint64_t>(s.charge_since_anchor_uAs), 8);
  put(p + 32, static_cast<std::uint64_t>(s.anchor_soc_e9 < 0 ? -1 : s.anchor_soc_e9), 8);
  put(p + 40, static_cast<std::uint64_t>(s.saved_at_us), 8);
  put(p + 48, static_cast<std::uint64_t>(s.capacity_variance_e12), 8);
  put(p + 56, static_cast<std::uint64_t>(s.anchor_sigma_e9), 8);
  put(p + 64, static_cast<std::uint64_t>(s.soc_drift_uAs), 8);
  put(p + 72, static_cast<std::uint64_t>(s.capacity_drift_uAs), 8);
  for (std::size_t b = 0; b < kSocBands; ++b) {
    put(p + 80 + 2 * b, s.learnt.J_m[b], 2);
    p[100 + b] = s.learnt.km[b];
  }
  p[110] = s.charge_knee_250;
  p[111] = s.heater_250W;
  put(p + 112, static_cast<std::uint64_t>(s.soc_sigma_e9), 8);
  put(p + 120, crc32(p, 120), 4);
  return kNvRecordSize;
}

// Reads a record (version 2, or a version-1 record for its SoC, capacity and window).
// Returns: the fields; kParseError (wrong magic, version, length or CRC, or a value out of
// its range: the record is not used). Integer checks only.
inline Result<NvFields> decode_nv_fields(Span<const std::uint8_t> in) {
  using namespace nv_detail;
  const std::uint8_t* p = in.data();
  if (in.size() < 8 || p[0] != 'B' || p[1] != 'R' || p[2] != 'N' || p[3] != 'V') return Status::kParseError;
  const std::uint64_t version = get(p + 4, 2);
  const bool v1 = version == 1 && in.size() == kNvRecordSizeV1 && get(p + 6, 2) == 40 && get(p + 48, 4) == crc32(p, 48);
  const bool v2 = version == kNvVersion && in.size() == kNvRecordSize && get(p + 6, 2) == kNvPayloadSize &&
                  get(p + 120, 4) == crc32(p, 120);
  if (!v1 && !v2) return Status::kParseError;
  NvFields s;
  const auto i64 = [&](std::size_t off) { return static_cast<std::int64_t>(get(p + off, 8)); };
  s.soc_e9 = i64(8);
  s.capacity_uAs = i64(16);
  s.charge_since_anchor_uAs = i64(24);
  s.anchor_soc_e9 = i64(32) < 0 ? -1 : i64(32);
  s.saved_at_us = i64(40);
  if (v2) {
    s.capacity_variance_e12 = i64(48);
    s.anchor_sigma_e9 = i64(56);
    s.soc_drift_uAs = i64(64);
    s.capacity_drift_uAs = i64(72);
    for (std::size_t b = 0; b < kSocBands; ++b) {
      s.learnt.J_m[b] = static_cast<std::uint16_t>(get(p + 80 + 2 * b, 2));
      s.learnt.km[b] = p[100 + b];
    }
    s.charge_knee_250 = p[110];  // 0 in the records written before these were learnt
    s.heater_250W = p[111];
    s.soc_sigma_e9 = i64(112);
  } else {
    s.anchor_sigma_e9 = 10'000'000;  // version 1 kept no error: an OCV point's typical one (0.01)
  }
  constexpr std::int64_t kOne_e9 = 1'000'000'000;
  constexpr std::int64_t kOne_e12 = 1'000'000'000'000;
  if (s.soc_e9 < 0 || s.soc_e9 > kOne_e9 || s.capacity_uAs <= 0 || s.anchor_soc_e9 > kOne_e9 ||
      s.capacity_variance_e12 < 0 || s.capacity_variance_e12 >= kOne_e12 || s.anchor_sigma_e9 < 0 ||
      s.anchor_sigma_e9 >= kOne_e9 || s.soc_drift_uAs < 0 || s.capacity_drift_uAs < 0 || s.soc_sigma_e9 < 0 ||
      s.soc_sigma_e9 > kOne_e9 || s.charge_knee_250 > 250) {
    return Status::kParseError;
  }
  return s;
}

// Host tools and tests: the same record through PersistentState (doubles).
inline NvFields to_nv_fields(const PersistentState& s) {
  using nv_detail::to_fixed;
  NvFields f;
  f.soc_e9 = to_fixed(s.soc, 1e9);
  f.capacity_uAs = to_fixed(s.capacity_As, 1e6);
  f.charge_since_anchor_uAs = s.charge_since_anchor_uAs;
  f.anchor_soc_e9 = s.anchor_soc < 0 ? -1 : to_fixed(s.anchor_soc, 1e9);
  f.saved_at_us = s.saved_at_us;
  f.capacity_variance_e12 = to_fixed(s.capacity_variance, 1e12);
  f.anchor_sigma_e9 = to_fixed(s.anchor_sigma, 1e9);
  f.soc_drift_uAs = s.soc_drift_uAs;
  f.capacity_drift_uAs = s.capacity_drift_uAs;
  f.learnt = s.learnt;
  f.charge_knee_250 = s.charge_knee_soc > 0.0 && s.charge_knee_soc <= 1.0
                          ? static_cast<std::uint8_t>(to_fixed(s.charge_knee_soc, 250.0))
                          : std::uint8_t{0};
  f.heater_250W = s.heater_W > 0.0 && s.heater_W < 63'875.0 ? static_cast<std::uint8_t>(to_fixed(s.heater_W, 0.004))
                                                           : std::uint8_t{0};
  f.soc_sigma_e9 = to_fixed(s.soc_sigma, 1e9);
  return f;
}
inline PersistentState to_persistent_state(const NvFields& f) {
  PersistentState s;
  s.soc = static_cast<double>(f.soc_e9) * 1e-9;
  s.capacity_As = static_cast<double>(f.capacity_uAs) * 1e-6;
  s.charge_since_anchor_uAs = f.charge_since_anchor_uAs;
  s.anchor_soc = f.anchor_soc_e9 < 0 ? -1.0 : static_cast<double>(f.anchor_soc_e9) * 1e-9;
  s.saved_at_us = f.saved_at_us;
  s.capacity_variance = static_cast<double>(f.capacity_variance_e12) * 1e-12;
  s.anchor_sigma = static_cast<double>(f.anchor_sigma_e9) * 1e-9;
  s.soc_drift_uAs = f.soc_drift_uAs;
  s.capacity_drift_uAs = f.capacity_drift_uAs;
  s.learnt = f.learnt;
  s.charge_knee_soc = static_cast<double>(f.charge_knee_250) / 250.0;
  s.heater_W = static_cast<double>(f.heater_250W) * 250.0;
  s.soc_sigma = static_cast<double>(f.soc_sigma_e9) * 1e-9;
  return s;
}
inline Result<std::size_t> encode_nv_record(const PersistentState& s, Span<std::uint8_t> out) {
  return encode_nv_record(to_nv_fields(s), out);
}
inline Result<PersistentState> decode_nv_record(Span<const std::uint8_t> in) {
  const Result<NvFields> f = decode_nv_fields(in);
  if (!f.ok()) return f.status();
  return to_persistent_state(f.value());
}

}  // namespace busrange::estimator
