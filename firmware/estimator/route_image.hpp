// The route image: a route profile as the ECU stores it (the parameter block a depot tool writes
// to flash with the block's routes), in the samples the estimator keeps: binary32 from the
// route's first point. The ECU loads it with no text to parse and no double. `busrange route
// --image` writes it from a route CSV with the conversion busrange-ecu makes when it loads that
// CSV (estimator::to_samples), so the ECU and the host predict from the same numbers, bit for bit.
//
//   offset    size  field (little-endian)
//   0         4     magic "BRRT"
//   4         2     version (kRouteImageVersion = 1)
//   6         2     points n (2 .. kRouteCapacity)
//   8         12 n  per point: distance_m (from the first point), speed_m_s, grade (binary32 each)
//   8 + 12 n  4     CRC-32 (firmware/common/crc32.hpp) of the bytes before it
//
// A point is what RouteProfile::add accepts (speed 0..100 m/s, grade within +-1, distance
// below 10,000 km), the first at distance 0 and the distances strictly increasing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "firmware/common/crc32.hpp"
#include "firmware/common/status.hpp"
#include "firmware/estimator/route_predictor.hpp"
#include "firmware/numerics/float_bits.hpp"

namespace busrange::estimator {

inline constexpr std::uint8_t kRouteImageMagic[4] = {'B', 'R', 'R', 'T'};
inline constexpr std::uint16_t kRouteImageVersion = 1;
inline constexpr std::size_t kRouteImageHeaderSize = 8;
inline constexpr std::size_t kRouteImagePointSize = 12;

constexpr std::size_t route_image_size(std::size_t points) {
  return kRouteImageHeaderSize + kRouteImagePointSize * points + 4;
}

// What is wrong with an image, and where (RouteImageReader::offset()).
enum class RouteImageError : std::uint8_t {
  kNone,
  kMagic,          // not a route image
  kVersion,        // a version this firmware does not read
  kPointCount,     // fewer than 2 or more than kRouteCapacity points
  kPointValue,     // speed, grade or distance out of range (or not a number)
  kFirstNotZero,   // the first point's distance is not 0
  kNotIncreasing,  // a distance not above the one before
  kRejected,       // the estimator refused the point
  kTruncated,      // the image ends before its CRC
  kTrailing,       // bytes after the CRC
  kCrc,            // the CRC does not match: torn or corrupted
};

constexpr const char* to_string(RouteImageError e) {
  switch (e) {
    case RouteImageError::kNone: return "ok";
    case RouteImageError::kMagic: return "not a route image (no BRRT magic)";
    case RouteImageError::kVersion: return "unsupported route image version";
    case RouteImageError::kPointCount: return "point count out of range (2 .. 128)";
    case RouteImageError::kPointValue: return "point out of range (speed 0..100 m/s, grade within +-1, distance < 1e7 m)";
    case RouteImageError::kFirstNotZero: return "first point's distance is not 0";
    case RouteImageError::kNotIncreasing: return "distance not increasing";
    case RouteImageError::kRejected: return "point refused by the estimator";
    case RouteImageError::kTruncated: return "truncated";
    case RouteImageError::kTrailing: return "bytes after the CRC";
    case RouteImageError::kCrc: return "CRC mismatch";
  }
  return "?";
}
static_assert(kRouteCapacity == 128, "to_string(kPointCount) names the capacity");

namespace route_image_detail {
inline std::uint32_t get32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
}
inline void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline float float_of(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
inline std::uint32_t bits_of(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}
// RouteProfile::add's ranges and the image's order (NaN is out of range), compared as the
// floats' order keys: integers only, so an ECU without an FPU checks the same (test_route_image
// holds it to the float comparisons).
inline RouteImageError check(const RouteSample<float>& s, const RouteSample<float>* previous) {
  using numerics::order_key;
  const std::uint32_t d = bits_of(s.distance_m), v = bits_of(s.speed_m_s), g = bits_of(s.grade);
  constexpr std::int32_t k100 = order_key(0x42C80000u), kOne = order_key(0x3F800000u), k1e7 = order_key(0x4B189680u);
  const auto in = [](std::uint32_t bits, std::int32_t lo, bool lo_open, std::int32_t hi) {
    const std::int32_t k = order_key(bits);
    return !numerics::is_nan_bits(bits) && (lo_open ? k > lo : k >= lo) && k < hi;
  };
  if (!in(v, 0, false, k100) || !in(g, -kOne, true, kOne) || !in(d, 0, false, k1e7)) return RouteImageError::kPointValue;
  if (previous == nullptr) return order_key(d) == 0 ? RouteImageError::kNone : RouteImageError::kFirstNotZero;
  const std::uint32_t before = bits_of(previous->distance_m);
  return !numerics::is_nan_bits(before) && order_key(d) > order_key(before) ? RouteImageError::kNone
                                                                            : RouteImageError::kNotIncreasing;
}
}  // namespace route_image_detail

// Writes the image of samples[0 .. n) to out (route_image_size(n) bytes). Returns kNone, or
// what makes the samples no image (then nothing is promised of out): the reader's checks, so a
// written image always reads back.
inline RouteImageError write_route_image(const RouteSample<float>* samples, std::size_t n, std::uint8_t* out) {
  using namespace route_image_detail;
  if (n < 2 || n > kRouteCapacity) return RouteImageError::kPointCount;
  for (std::size_t i = 0; i < n; ++i) {
    if (const RouteImageError e = check(samples[i], i > 0 ? &samples[i - 1] : nullptr); e != RouteImageError::kNone) {
      return e;
    }
  }
  std::memcpy(out, kRouteImageMagic, 4);
  out[4] = static_cast<std::uint8_t>(kRouteImageVersion);
  out[5] = static_cast<std::uint8_t>(kRouteImageVersion >> 8);
  out[6] = static_cast<std::uint8_t>(n);
  out[7] = static_cast<std::uint8_t>(n >> 8);
  std::uint8_t* p = out + kRouteImageHeaderSize;
  for (std::size_t i = 0; i < n; ++i, p += kRouteImagePointSize) {
    put32(p, bits_of(samples[i].distance_m));
    put32(p + 4, bits_of(samples[i].speed_m_s));
    put32(p + 8, bits_of(samples[i].grade));
  }
  put32(p, crc32(out, static_cast<std::size_t>(p - out)));
  return RouteImageError::kNone;
}

// Reads an image as it streams in (from flash, a file or a transfer, in pieces of any size)
// with 12 bytes of state beyond its counters: each point, once checked, goes to the caller's
// sink (the estimator's add_route_sample). The CRC comes last, so the caller drops the points
// unless finish() says the whole image was good.
class RouteImageReader {
 public:
  // Takes the next `n` bytes; `sink(const RouteSample<float>&)` returns a Status. False at the
  // first error (error(), offset()); nothing more is taken after one.
  template <typename Sink>
  bool feed(const std::uint8_t* data, std::size_t n, Sink&& sink) {
    for (std::size_t i = 0; i < n && error_ == RouteImageError::kNone; ++i) take(data[i], sink);
    return error_ == RouteImageError::kNone;
  }
  // The image has ended: true if it was whole and its CRC matched.
  bool finish() {
    if (error_ == RouteImageError::kNone && !(points_ >= 2 && offset_ == route_image_size(points_))) {
      error_ = RouteImageError::kTruncated;  // at offset(): where it ended
    }
    return error_ == RouteImageError::kNone;
  }
  RouteImageError error() const { return error_; }
  std::size_t offset() const { return offset_; }   // the byte of the error (or read so far)
  std::size_t points() const { return points_; }   // the image's point count (0 until the header)
  std::size_t point_index() const { return index_; }  // the points taken (at an error: the bad one's index)

 private:
  template <typename Sink>
  void take(std::uint8_t byte, Sink& sink) {
    using namespace route_image_detail;
    const std::size_t at = offset_;
    if (points_ > 0 && at >= route_image_size(points_)) return fail(RouteImageError::kTrailing, at);
    const bool in_crc = points_ > 0 && at >= route_image_size(points_) - 4;
    if (!in_crc) crc_.update(byte);
    buffer_[fill_++] = byte;
    ++offset_;
    if (at < kRouteImageHeaderSize) {
      if (at < 4 && byte != kRouteImageMagic[at]) return fail(RouteImageError::kMagic, at);
      if (at == 5 && (buffer_[4] | buffer_[5] << 8) != kRouteImageVersion) return fail(RouteImageError::kVersion, 4);
      if (at == 7) {
        const std::size_t n = static_cast<std::size_t>(buffer_[6] | buffer_[7] << 8);
        if (n < 2 || n > kRouteCapacity) return fail(RouteImageError::kPointCount, 6);
        points_ = n;
        fill_ = 0;
      }
      return;
    }
    if (in_crc) {
      if (fill_ == 4) {
        if (get32(buffer_) != crc_.value()) return fail(RouteImageError::kCrc, at - 3);
        fill_ = 0;
      }
      return;
    }
    if (fill_ < kRouteImagePointSize) return;
    fill_ = 0;
    const RouteSample<float> s{float_of(get32(buffer_)), float_of(get32(buffer_ + 4)), float_of(get32(buffer_ + 8))};
    const std::size_t start = at + 1 - kRouteImagePointSize;
    if (const RouteImageError e = check(s, index_ > 0 ? &previous_ : nullptr); e != RouteImageError::kNone) {
      return fail(e, start);
    }
    if (sink(s) != Status::kOk) return fail(RouteImageError::kRejected, start);
    previous_ = s;
    ++index_;
  }
  void fail(RouteImageError e, std::size_t at) {
    error_ = e;
    offset_ = at;
  }

  Crc32 crc_{};
  std::uint8_t buffer_[kRouteImagePointSize] = {};
  std::size_t fill_ = 0;
  std::size_t offset_ = 0;
  std::size_t points_ = 0;
  std::size_t index_ = 0;
  RouteSample<float> previous_{};
  RouteImageError error_ = RouteImageError::kNone;
};

}  // namespace busrange::estimator
