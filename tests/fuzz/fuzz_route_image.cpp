// libFuzzer: the ECU's route image reader (firmware/estimator/route_image.hpp) over any bytes,
// fed in pieces whose sizes the input's first byte sets. It never takes more than the image's
// points nor a point out of range; whatever it accepts whole, the writer writes back to the
// same bytes; and the same bytes in one piece give the same verdict.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "firmware/estimator/route_image.hpp"

namespace {

using namespace busrange::estimator;

struct Taken {
  RouteSample<float> points[kRouteCapacity] = {};
  std::size_t n = 0;
};

bool read(const std::uint8_t* data, std::size_t size, std::size_t piece, Taken& t, RouteImageError& error) {
  RouteImageReader reader;
  const auto sink = [&t](const RouteSample<float>& s) {
    if (t.n == kRouteCapacity) std::abort();  // more points than any image holds
    if (!(s.speed_m_s >= 0.0f && s.speed_m_s < 100.0f && s.grade > -1.0f && s.grade < 1.0f && s.distance_m >= 0.0f &&
          s.distance_m < 1.0e7f) ||
        (t.n == 0 ? s.distance_m != 0.0f : !(s.distance_m > t.points[t.n - 1].distance_m))) {
      std::abort();  // a point the checks should have refused
    }
    t.points[t.n++] = s;
    return busrange::Status::kOk;
  };
  bool going = true;
  for (std::size_t at = 0; at < size && going; at += piece) going = reader.feed(data + at, size - at < piece ? size - at : piece, sink);
  const bool ok = going && reader.finish();
  error = reader.error();
  if (ok && t.n != reader.points()) std::abort();
  return ok;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t piece = static_cast<std::size_t>(data[0] % 16) + 1;
  ++data;
  --size;
  Taken pieces, whole;
  RouteImageError e1 = RouteImageError::kNone, e2 = RouteImageError::kNone;
  const bool ok = read(data, size, piece, pieces, e1);
  if (read(data, size, size + 1, whole, e2) != ok || e1 != e2 || whole.n != pieces.n) std::abort();
  if (ok) {
    static std::uint8_t out[route_image_size(kRouteCapacity)];
    if (write_route_image(pieces.points, pieces.n, out) != RouteImageError::kNone) std::abort();
    if (route_image_size(pieces.n) != size || std::memcmp(out, data, size) != 0) std::abort();
  }
  return 0;
}
