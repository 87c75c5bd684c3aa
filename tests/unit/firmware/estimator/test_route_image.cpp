// The route image (route_image.hpp): what is written reads back bit for bit in pieces of any
// size; the layout is the documented one (checked byte by byte, CRC by the check value); each
// kind of damage is refused at its byte. No std::vector: this file also runs on the ECU.
#include "firmware/estimator/route_image.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace busrange::estimator {
namespace {

constexpr std::size_t kPoints = 5;
constexpr RouteSample<float> kSamples[kPoints] = {
    {0.0f, 0.5f, 0.0f}, {100.0f, 10.58f, 0.0087f}, {200.5f, 11.94f, -0.0157f}, {1234.25f, 0.0f, 0.2f}, {9.9e6f, 99.0f, -0.99f}};

struct Image {
  std::uint8_t bytes[route_image_size(kPoints)] = {};
  static constexpr std::size_t size = route_image_size(kPoints);
  Image() { EXPECT_EQ(write_route_image(kSamples, kPoints, bytes), RouteImageError::kNone); }
  // Rewrites the CRC after a change, so the change itself is what is refused.
  void reseal() {
    const std::uint32_t c = crc32(bytes, size - 4);
    for (int i = 0; i < 4; ++i) bytes[size - 4 + i] = static_cast<std::uint8_t>(c >> (8 * i));
  }
  void put_float(std::size_t at, float f) {
    std::uint32_t b;
    std::memcpy(&b, &f, 4);
    for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<std::uint8_t>(b >> (8 * i));
    reseal();
  }
};

// What a reader took: its points and its verdict.
struct Read {
  RouteSample<float> points[kRouteCapacity] = {};
  std::size_t n = 0;
  bool ok = false;
  RouteImageError error = RouteImageError::kNone;
  std::size_t offset = 0;
  std::size_t point = 0;
};

Read read(const std::uint8_t* bytes, std::size_t size, std::size_t piece = 4096, std::size_t refuse_at = 9999) {
  Read r;
  RouteImageReader reader;
  const auto sink = [&r, refuse_at](const RouteSample<float>& s) {
    if (r.n == refuse_at) return Status::kFull;
    r.points[r.n++] = s;
    return Status::kOk;
  };
  bool going = true;
  for (std::size_t at = 0; at < size && going; at += piece) {
    going = reader.feed(bytes + at, size - at < piece ? size - at : piece, sink);
  }
  r.ok = going && reader.finish();
  r.error = reader.error();
  r.offset = reader.offset();
  r.point = reader.point_index();
  return r;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(RouteImage, ReadsBackBitForBitInPiecesOfAnySize) {
  const Image image;
  for (const std::size_t piece : {std::size_t{1}, std::size_t{5}, std::size_t{12}, std::size_t{128}, Image::size}) {
    const Read r = read(image.bytes, Image::size, piece);
    ASSERT_TRUE(r.ok) << "piece " << piece << ": " << to_string(r.error) << " at " << r.offset;
    ASSERT_EQ(r.n, kPoints);
    for (std::size_t i = 0; i < kPoints; ++i) {
      EXPECT_TRUE(same_bits(r.points[i].distance_m, kSamples[i].distance_m));
      EXPECT_TRUE(same_bits(r.points[i].speed_m_s, kSamples[i].speed_m_s));
      EXPECT_TRUE(same_bits(r.points[i].grade, kSamples[i].grade));
    }
  }
}

TEST(RouteImage, LayoutIsTheDocumentedOne) {
  const Image image;
  EXPECT_EQ(Image::size, 8u + 12u * kPoints + 4u);
  EXPECT_EQ(std::memcmp(image.bytes, "BRRT", 4), 0);
  EXPECT_EQ(image.bytes[4], 1u);  // version 1, little-endian
  EXPECT_EQ(image.bytes[5], 0u);
  EXPECT_EQ(image.bytes[6], kPoints);
  EXPECT_EQ(image.bytes[7], 0u);
  // Point 1's speed, 10.58f = 0x412947AE (Python: struct.pack("<f", 10.58)) at 8 + 12 + 4.
  const std::uint8_t speed[4] = {0xAE, 0x47, 0x29, 0x41};
  EXPECT_EQ(std::memcmp(image.bytes + 24, speed, 4), 0);
  // The CRC-32 of the standard check string, then the image's over its own bytes.
  const std::uint8_t check[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc32(check, 9), 0xCBF43926u);
  const std::uint32_t stored = std::uint32_t{image.bytes[Image::size - 4]} | std::uint32_t{image.bytes[Image::size - 3]} << 8 |
                               std::uint32_t{image.bytes[Image::size - 2]} << 16 | std::uint32_t{image.bytes[Image::size - 1]} << 24;
  EXPECT_EQ(stored, crc32(image.bytes, Image::size - 4));
}

TEST(RouteImage, RefusesDamageAtItsByte) {
  {
    Image i;
    i.bytes[2] = 'X';
    const Read r = read(i.bytes, Image::size);
    EXPECT_EQ(r.error, RouteImageError::kMagic);
    EXPECT_EQ(r.offset, 2u);
  }
  {
    Image i;
    i.bytes[4] = 2;
    EXPECT_EQ(read(i.bytes, Image::size).error, RouteImageError::kVersion);
  }
  for (const std::uint8_t n : {std::uint8_t{0}, std::uint8_t{1}, std::uint8_t{129}}) {
    Image i;
    i.bytes[6] = n;
    EXPECT_EQ(read(i.bytes, Image::size).error, RouteImageError::kPointCount) << int{n};
  }
  {
    Image i;
    i.bytes[Image::size - 1] ^= 0x01;
    const Read r = read(i.bytes, Image::size);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.error, RouteImageError::kCrc);
    EXPECT_EQ(r.offset, Image::size - 4);
    EXPECT_EQ(r.n, kPoints);  // the points came before the CRC: the caller drops them
  }
  {
    Image i;
    i.bytes[8 + 12 * 2 + 1] ^= 0x10;  // a flipped bit in point 2's distance, CRC unchanged
    EXPECT_EQ(read(i.bytes, Image::size).error, RouteImageError::kCrc);
  }
  const Image whole;
  for (const std::size_t cut : {std::size_t{0}, std::size_t{3}, std::size_t{7}, std::size_t{8 + 12 * 3 + 5}, Image::size - 1}) {
    const Read r = read(whole.bytes, cut);
    EXPECT_FALSE(r.ok) << cut;
    EXPECT_EQ(r.error, RouteImageError::kTruncated) << cut;
    EXPECT_EQ(r.offset, cut);
  }
  {
    std::uint8_t longer[Image::size + 1];
    std::memcpy(longer, whole.bytes, Image::size);
    longer[Image::size] = 0;
    const Read r = read(longer, sizeof longer);
    EXPECT_EQ(r.error, RouteImageError::kTrailing);
    EXPECT_EQ(r.offset, Image::size);
  }
}

TEST(RouteImage, RefusesPointsRouteProfileWouldRefuse) {
  struct Case {
    std::size_t point;
    std::size_t field;  // 0 distance, 1 speed, 2 grade
    float value;
    RouteImageError error;
  };
  const float nan = __builtin_nanf("");
  const Case cases[] = {
      {2, 1, -0.1f, RouteImageError::kPointValue},  {2, 1, 100.0f, RouteImageError::kPointValue},
      {2, 1, nan, RouteImageError::kPointValue},    {2, 2, 1.0f, RouteImageError::kPointValue},
      {2, 2, -1.0f, RouteImageError::kPointValue},  {2, 2, nan, RouteImageError::kPointValue},
      {4, 0, 1.0e7f, RouteImageError::kPointValue}, {2, 0, __builtin_inff(), RouteImageError::kPointValue},
      {0, 0, 1.0f, RouteImageError::kFirstNotZero}, {2, 0, 100.0f, RouteImageError::kNotIncreasing},
      {2, 0, 50.0f, RouteImageError::kNotIncreasing},
  };
  for (const Case& c : cases) {
    Image i;
    i.put_float(8 + 12 * c.point + 4 * c.field, c.value);
    const Read r = read(i.bytes, Image::size);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.error, c.error) << "point " << c.point << " field " << c.field << " value " << c.value;
    EXPECT_EQ(r.offset, 8 + 12 * c.point);
    EXPECT_EQ(r.point, c.point);
    EXPECT_EQ(r.n, c.point);  // nothing from the bad point on reached the sink
  }
}

TEST(RouteImage, SinkRefusalStopsTheRead) {
  const Image image;
  const Read r = read(image.bytes, Image::size, 7, 3);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, RouteImageError::kRejected);
  EXPECT_EQ(r.point, 3u);
  EXPECT_EQ(r.n, 3u);
}

TEST(RouteImage, WriterRefusesWhatTheReaderWould) {
  std::uint8_t out[route_image_size(kRouteCapacity + 1)] = {};
  EXPECT_EQ(write_route_image(kSamples, 1, out), RouteImageError::kPointCount);
  RouteSample<float> many[kRouteCapacity + 1] = {};
  for (std::size_t i = 0; i <= kRouteCapacity; ++i) many[i] = {static_cast<float>(i), 1.0f, 0.0f};
  EXPECT_EQ(write_route_image(many, kRouteCapacity + 1, out), RouteImageError::kPointCount);
  EXPECT_EQ(write_route_image(many, kRouteCapacity, out), RouteImageError::kNone);
  EXPECT_TRUE(read(out, route_image_size(kRouteCapacity)).ok);
  // Two points that became one in binary32 (1e6 and 1e6 + 0.01 m).
  const RouteSample<float> same[3] = {{0.0f, 1.0f, 0.0f}, {1.0e6f, 1.0f, 0.0f}, {1.0e6f, 1.0f, 0.0f}};
  EXPECT_EQ(write_route_image(same, 3, out), RouteImageError::kNotIncreasing);
}

// The reader's checks are in integers (an ECU without an FPU runs them): the same verdict as
// the float comparisons of RouteProfile::add, for edge values and 200,000 random bit patterns.
RouteImageError float_check(const RouteSample<float>& s, const RouteSample<float>* previous) {
  if (!(s.speed_m_s >= 0.0f && s.speed_m_s < 100.0f) || !(s.grade > -1.0f && s.grade < 1.0f) ||
      !(s.distance_m >= 0.0f && s.distance_m < 1.0e7f)) {
    return RouteImageError::kPointValue;
  }
  if (previous == nullptr) return s.distance_m == 0.0f ? RouteImageError::kNone : RouteImageError::kFirstNotZero;
  return s.distance_m > previous->distance_m ? RouteImageError::kNone : RouteImageError::kNotIncreasing;
}

TEST(RouteImage, IntegerChecksAreTheFloatComparisons) {
  using route_image_detail::float_of;
  const std::uint32_t edges[] = {0x00000000u, 0x80000000u, 0x00000001u, 0x80000001u, 0x42C80000u, 0x42C7FFFFu,
                                 0x42C80001u, 0x3F800000u, 0x3F7FFFFFu, 0xBF800000u, 0xBF7FFFFFu, 0xBF800001u,
                                 0x4B189680u, 0x4B18967Fu, 0x7F800000u, 0xFF800000u, 0x7FC00000u, 0xFFC00000u,
                                 0x7F800001u, 0x41200000u, 0xC1200000u};
  std::uint32_t state = 12345u;
  const auto next = [&state]() {
    state = state * 1664525u + 1013904223u;
    return state;
  };
  int compared = 0;
  for (int i = 0; i < 200000; ++i) {
    const std::size_t n = sizeof edges / sizeof edges[0];
    const auto pick = [&](int k) { return k < 3 && i < 2000 ? edges[next() % n] : next(); };
    const RouteSample<float> s{float_of(pick(0)), float_of(pick(1)), float_of(pick(2))};
    const RouteSample<float> p{float_of(i % 2 ? pick(0) : next()), 1.0f, 0.0f};
    ASSERT_EQ(route_image_detail::check(s, nullptr), float_check(s, nullptr)) << i;
    ASSERT_EQ(route_image_detail::check(s, &p), float_check(s, &p)) << i;
    ++compared;
  }
  EXPECT_EQ(compared, 200000);
}

// In fixed point a sample is its float rounded once (half away from zero) into Q14.18 of its
// unit: distance 1,024 m (256 raw a metre), speed m/s, grade.
TEST(RouteImage, FixedSamplesAreTheFloatsRoundedOnce) {
  using Q = model::ModelFixed;
  const auto rounded = [](double v) { return static_cast<std::int32_t>(v < 0 ? v - 0.5 : v + 0.5); };
  for (const RouteSample<float>& s : kSamples) {
    const RouteSample<Q> q = route_sample_in<Q>(s);
    if (s.distance_m * 256.0 < 2147483647.0) {
      EXPECT_EQ(q.distance_m.raw(), rounded(static_cast<double>(s.distance_m) * 256.0));
    } else {
      EXPECT_EQ(q.distance_m.raw(), 2147483647);  // beyond 8,388 km: saturated
    }
    EXPECT_EQ(q.speed_m_s.raw(), rounded(static_cast<double>(s.speed_m_s) * 262144.0));
    EXPECT_EQ(q.grade.raw(), rounded(static_cast<double>(s.grade) * 262144.0));
  }
  // A tie (0.5 of a raw step) goes away from zero.
  const RouteSample<Q> tie = route_sample_in<Q>({1.0f / 512.0f, 1.0f / 524288.0f, -1.0f / 524288.0f});
  EXPECT_EQ(tie.distance_m.raw(), 1);
  EXPECT_EQ(tie.speed_m_s.raw(), 1);
  EXPECT_EQ(tie.grade.raw(), -1);
}

}  // namespace
}  // namespace busrange::estimator
