// The route profile file of busrange-ecu --route and busrange evaluate --route: a CSV of lines
// "distance_m,speed_m_s,grade" (an optional header line, # comments), distance increasing; or
// a route image (firmware/estimator/route_image.hpp: what the ECU loads), told by its magic.
#pragma once

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/common/status.hpp"
#include "firmware/estimator/route_image.hpp"
#include "firmware/estimator/route_predictor.hpp"

namespace busrange::cli {

// The route image in `bytes` into `route` (points from 0, the image's floats exactly).
// Returns kOk; kParseError (`error`: the file, the byte and what is wrong).
inline Status read_route_image(const std::string& path, const std::vector<std::uint8_t>& bytes,
                               estimator::RouteProfile& route, std::string& error) {
  route = estimator::RouteProfile{};
  estimator::RouteImageReader reader;
  const auto add = [&route](const estimator::RouteSample<float>& s) {
    return route.add({static_cast<double>(s.distance_m), static_cast<double>(s.speed_m_s), static_cast<double>(s.grade)});
  };
  if (!(reader.feed(bytes.data(), bytes.size(), add) && reader.finish())) {
    error = path + ": byte " + std::to_string(reader.offset()) + ": " + to_string(reader.error());
    if (reader.error() != estimator::RouteImageError::kCrc && reader.offset() >= estimator::kRouteImageHeaderSize &&
        reader.point_index() < reader.points()) {
      error += " (point " + std::to_string(reader.point_index()) + ")";
    }
    route = estimator::RouteProfile{};
    return Status::kParseError;
  }
  return Status::kOk;
}

// The image of `route` (as busrange-ecu converts it: estimator::to_samples). Returns kOk;
// kInvalidArgument (`error`: fewer than two points, or two that are one in binary32).
inline Status route_image_of(const estimator::RouteProfile& route, std::vector<std::uint8_t>& image, std::string& error) {
  estimator::RouteSample<float> samples[estimator::kRouteCapacity];
  if (estimator::to_samples(route, samples) != Status::kOk) {
    error = "a route needs at least two points";
    return Status::kInvalidArgument;
  }
  image.assign(estimator::route_image_size(route.size), 0);
  if (const auto e = estimator::write_route_image(samples, route.size, image.data()); e != estimator::RouteImageError::kNone) {
    error = std::string("no route image: ") + to_string(e);
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

// Returns: kOk; kNotFound, kIoError (cannot open it); kParseError (`error` names the file
// and line: not three numbers, distance not increasing, speed negative, too many points; or
// for an image the byte and what is wrong).
inline Status read_route_file(const std::string& path, estimator::RouteProfile& route, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    error = path + ": cannot open: " + std::strerror(err);
    return err == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  route = estimator::RouteProfile{};
  // The whole file (a route is a few KB): an image is told from a CSV by its first 4 bytes.
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) {
    error = path + ": read error";
    return Status::kIoError;
  }
  if (text.size() >= 4 && std::memcmp(text.data(), estimator::kRouteImageMagic, 4) == 0) {
    return read_route_image(path, std::vector<std::uint8_t>(text.begin(), text.end()), route, error);
  }
  std::istringstream lines(text);
  std::string line;
  for (int n = 1; std::getline(lines, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    estimator::RoutePoint p{};
    char c1 = 0, c2 = 0;
    if (!(ss >> p.distance_m >> c1 >> p.speed_m_s >> c2 >> p.grade) || c1 != ',' || c2 != ',') {
      if (n == 1) continue;  // a header line
      error = path + ":" + std::to_string(n) + ": expected distance_m,speed_m_s,grade";
      return Status::kParseError;
    }
    if (const Status s = route.add(p); s != Status::kOk) {
      error = path + ":" + std::to_string(n) + ": " + to_string(s) +
              " (distance must increase, speed >= 0; at most " + std::to_string(estimator::kRouteCapacity) +
              " points)";
      return Status::kParseError;
    }
  }
  return Status::kOk;
}

}  // namespace busrange::cli
