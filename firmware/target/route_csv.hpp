// The route profile file of busrange-ecu --route (lines "distance_m,speed_m_s,grade", '#'
// comments, an optional header line), parsed without the heap for the emulated ECU, which
// reads it through semihosting. Numbers are parsed exactly as the host's istream >> double
// does for the ones accepted: at most 15 significant digits and a decimal exponent within
// +-22 (then m * 10^e or m / 10^e is one correctly rounded operation on exact operands, the
// same double as a correctly rounded strtod); other numbers are refused, never approximated.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/estimator/route_predictor.hpp"

namespace busrange::target {

// Parses a decimal number at `p` (leading blanks skipped); `p` moves past it. False if there
// is no number or it is outside the exact subset above.
bool parse_decimal(const char*& p, const char* end, double& value);

// What the lines of one route file have given so far (the checks of RouteProfile::add).
struct RouteLoad {
  double first_m = 0.0;  // the first point's distance: samples are from it
  double last_m = 0.0;   // the last point's
  std::size_t points = 0;
};

// One line (without '\n') of a route file, as busrange-ecu's load_route reads it. A point
// becomes `sample` (from the first point, in float: the conversion busrange-ecu's set_route
// makes) with `is_point` true, to go into the estimator (Estimator::add_route_sample).
// Returns: kOk (a point, or a comment, blank or header line: is_point false); kParseError (not
// "distance,speed,grade"); RouteProfile::add's kFull / kInvalidArgument.
Status add_route_line(const char* line, std::size_t length, std::uint32_t line_number, RouteLoad& load,
                      estimator::RouteSample<float>& sample, bool& is_point);

}  // namespace busrange::target
