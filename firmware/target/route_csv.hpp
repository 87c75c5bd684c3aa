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

// Feeds one line (without '\n') of a route file into `route`, as busrange-ecu's load_route.
// Returns: kOk (a point added, or a comment, blank or header line skipped); kParseError (not
// "distance,speed,grade"); route.add's kFull / kInvalidArgument.
Status add_route_line(const char* line, std::size_t length, std::uint32_t line_number,
                      estimator::RouteProfile& route);

}  // namespace busrange::target
