// Raw-level round trips over every signal of a generated database, via its reflection
// header: random valid raws must survive pack/unpack and from_raw/to_raw bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

#include "dbc/runtime.hpp"
#include "firmware/common/span.hpp"
#include "firmware/common/status.hpp"

namespace dbctest {

struct RoundTripCount {
  std::size_t signals = 0;
  std::size_t checked = 0;     // signal values compared
  std::size_t overlapping = 0;  // signals skipped: they share bits with another signal
};

// A random raw bit pattern inside the signal's valid raw range.
template <typename Info>
std::uint64_t random_raw(const Info& s, std::mt19937_64& rng) {
  if (s.is_signed && s.value_type == busrange::dbc::ValueType::kInteger) {
    std::uniform_int_distribution<std::int64_t> d(s.raw_min_s, s.raw_max_s);
    const std::uint64_t mask = s.bit_size == 64 ? ~0ull : (1ull << s.bit_size) - 1;
    return static_cast<std::uint64_t>(d(rng)) & mask;
  }
  std::uniform_int_distribution<std::uint64_t> d(s.raw_min_u, s.raw_max_u);
  return d(rng);
}

inline bool is_nan_bits(std::uint64_t bits, busrange::dbc::ValueType type) {
  if (type == busrange::dbc::ValueType::kFloat32) {
    float f;
    const auto b = static_cast<std::uint32_t>(bits);
    std::memcpy(&f, &b, sizeof f);
    return std::isnan(f);
  }
  if (type == busrange::dbc::ValueType::kFloat64) {
    double f;
    std::memcpy(&f, &bits, sizeof f);
    return std::isnan(f);
  }
  return false;
}

template <typename Reflect, typename ForEach>
RoundTripCount round_trip_all(ForEach for_each, std::uint64_t seed, int frames_per_message) {
  RoundTripCount count;
  std::mt19937_64 rng(seed);
  for_each([&](auto tag) {
    using M = typename decltype(tag)::type;
    using R = typename Reflect::template Message<M>;
    count.signals += R::kSignals.size();
    for (const auto& s : R::kSignals) count.overlapping += s.overlaps ? 1 : 0;
    for (int n = 0; n < frames_per_message; ++n) {
      typename M::Raw raw{};
      for (std::size_t i = 0; i < R::kSignals.size(); ++i) {
        R::set_raw(raw, i, random_raw(R::kSignals[i], rng));
      }
      std::uint8_t data[M::kLength > 0 ? M::kLength : 1] = {};
      ASSERT_EQ(pack(raw, busrange::Span<std::uint8_t>(data, M::kLength)), busrange::Status::kOk);
      typename M::Raw back{};
      ASSERT_EQ(unpack(busrange::Span<const std::uint8_t>(data, M::kLength), back),
                busrange::Status::kOk);
      M phys{};
      typename M::Validity validity{};
      from_raw(raw, phys, &validity);
      typename M::Raw again{};
      // kOutOfRange when a raw value outside [min|max] was saturated (checked per signal below).
      const busrange::Status to_raw_status = to_raw(phys, again);
      EXPECT_TRUE(to_raw_status == busrange::Status::kOk || to_raw_status == busrange::Status::kOutOfRange)
          << M::kName << ": to_raw " << busrange::to_string(to_raw_status);
      for (std::size_t i = 0; i < R::kSignals.size(); ++i) {
        const auto& s = R::kSignals[i];
        if (s.overlaps || !R::is_present(raw, i)) continue;
        ++count.checked;
        EXPECT_EQ(R::get_raw(back, i), R::get_raw(raw, i))
            << M::kName << "." << s.name << " pack/unpack";
        // Float signals take any bit pattern: NaN does not survive arithmetic, and values
        // outside [min|max] are saturated by to_raw, as they should be.
        if (!is_nan_bits(R::get_raw(raw, i), s.value_type) &&
            R::get_validity(validity, i) != busrange::dbc::Validity::kOutOfRange) {
          EXPECT_EQ(R::get_raw(again, i), R::get_raw(raw, i))
              << M::kName << "." << s.name << " from_raw/to_raw";
        }
      }
    }
  });
  return count;
}

}  // namespace dbctest
