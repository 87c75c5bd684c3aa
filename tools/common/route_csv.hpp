// The route profile file of busrange-ecu --route and busrange evaluate --route: lines
// "distance_m,speed_m_s,grade" (an optional header line, # comments), distance increasing.
#pragma once

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/common/status.hpp"
#include "firmware/estimator/route_predictor.hpp"

namespace busrange::cli {

// Returns: kOk; kNotFound, kIoError (cannot open it); kParseError (`error` names the file
// and line: not three numbers, distance not increasing, speed negative, too many points).
inline Status read_route_csv(const std::string& path, estimator::RouteProfile& route, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    const int err = errno;
    error = path + ": cannot open: " + std::strerror(err);
    return err == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  route = estimator::RouteProfile{};
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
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
  if (in.bad()) {
    error = path + ": read error";
    return Status::kIoError;
  }
  return Status::kOk;
}

}  // namespace busrange::cli
