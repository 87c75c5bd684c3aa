// The app's route table and block (issue 11): RouteId -> route profile, and the block, the
// sequence of RouteIds the bus drives (the day's trips). Views only: the caller owns the
// profiles and keeps them alive and unchanged while the app runs (a host tool: the loaded file,
// sim/config/route_table_toml.hpp; the ECU image: none, it has the one route of its file).
// EcuApp::set_route_table; what a RouteId change does: ecu_app.hpp.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/estimator/route_predictor.hpp"

namespace busrange::app {

template <typename T>
struct RouteTableRef {
  const std::uint16_t* route_ids = nullptr;         // each route's Route_Command.RouteId (1..64255)
  const estimator::RouteView<T>* routes = nullptr;  // its profile
  std::size_t route_count = 0;
  const std::uint16_t* block_ids = nullptr;         // the block's RouteIds in order
  const estimator::RouteView<T>* block = nullptr;   // their profiles, in the same order
  std::size_t block_size = 0;                       // <= estimator::kBlockCapacity + 1
};

}  // namespace busrange::app
