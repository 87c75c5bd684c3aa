// A drive cycle as the route profile the estimator looks ahead on (busrange-ecu --route,
// busrange evaluate --route): what a route planner would load for a block of laps.
#pragma once

#include <cstdio>

#include "firmware/estimator/route_predictor.hpp"
#include "sim/cycles/drive_cycle.hpp"

namespace busrange::sim {

inline constexpr double kRouteMinSpacing_m = 50.0;

// `laps` laps of `cycle` as one route: a point every max(50 m, length / (capacity - 1)), each
// with the mean speed while moving over the step that starts there (stops are dwell time,
// not distance) and the cycle's grade there; the last point at the route's end. The same
// cycle gives the same points.
// Returns: kOk; kInvalidArgument (laps < 1, or a cycle that goes nowhere).
Status route_from_cycle(const DriveCycle& cycle, int laps, estimator::RouteProfile& out);

// The profile as the route CSV (header "distance_m,speed_m_s,grade", %.6g values).
void write_route_csv(std::FILE* out, const estimator::RouteProfile& route, const char* comment);

}  // namespace busrange::sim
