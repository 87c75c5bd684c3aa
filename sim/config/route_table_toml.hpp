// Route table files (busrange-ecu --routes, the accuracy matrix's blocks): the routes a bus may
// drive, RouteId -> profile, and its block, the sequence of RouteIds of its trips. One TOML file:
//
//   block = [1, 2, 2]           # the block's RouteIds in order (optional: none, routes by RouteId alone)
//
//   [[route]]
//   id = 1                      # Route_Command.RouteId, 1..64255, each once
//   profile = "occ_lap.csv"     # a route profile CSV (busrange route; distance_m,speed_m_s,grade),
//                               # relative to this file's folder
//
// At most kMaxRoutes routes and estimator::kBlockCapacity + 1 trips in the block; every RouteId
// of the block must be a route of the file. Errors name the file and line ("f.toml:7:6: route
// id 0: must be 1..64255", "occ_lap.csv:12: expected distance_m,speed_m_s,grade"): kParseError
// (exit 3), kNotFound / kIoError for a file that cannot be read (exit 4).
// Host only (toml++). The app gets views of it: RouteTable::ref() (firmware/app/route_table.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "firmware/app/route_table.hpp"
#include "firmware/common/status.hpp"
#include "firmware/estimator/route_predictor.hpp"

namespace busrange::sim {

inline constexpr std::size_t kMaxRoutes = 256;

struct RouteTableFile {
  std::vector<std::uint16_t> ids;                 // in file order
  std::vector<estimator::RouteProfile> profiles;  // of each id
  std::vector<std::uint16_t> block;               // RouteIds (each one of ids)
};

// Returns: kOk; kNotFound or kIoError (the file or a profile cannot be read); kParseError
// (`error`: "path:line:col: what", or a profile's "csv:line: what"). `out` is set on kOk only.
Status load_route_table_file(const std::string& path, RouteTableFile& out, std::string& error);
// The same for text in memory: profiles relative to `base_dir`; `source_name` names the text.
Status parse_route_table_toml(const std::string& text, const std::string& source_name, const std::string& base_dir,
                              RouteTableFile& out, std::string& error);

// A loaded table in the app's scalar, with the views the app reads (EcuApp::set_route_table).
// ref() points into this object: keep it alive and unmoved while an app uses it.
template <typename T>
class RouteTable {
 public:
  RouteTable() = default;
  explicit RouteTable(const RouteTableFile& f) { assign(f); }
  RouteTable(const RouteTable&) = delete;
  RouteTable& operator=(const RouteTable&) = delete;

  void assign(const RouteTableFile& f) {
    ids_ = f.ids;
    block_ids_ = f.block;
    samples_.assign(f.profiles.size(), {});
    views_.assign(f.profiles.size(), {});
    for (std::size_t i = 0; i < f.profiles.size(); ++i) {
      samples_[i].resize(f.profiles[i].size);
      static_cast<void>(estimator::to_samples(f.profiles[i], samples_[i].data()));
      views_[i] = {samples_[i].data(), samples_[i].size()};
    }
    block_views_.clear();
    for (const std::uint16_t id : block_ids_) {
      for (std::size_t i = 0; i < ids_.size(); ++i) {
        if (ids_[i] == id) block_views_.push_back(views_[i]);
      }
    }
    ref_ = {ids_.data(), views_.data(), ids_.size(), block_ids_.data(), block_views_.data(), block_views_.size()};
  }
  const app::RouteTableRef<T>* ref() const { return &ref_; }
  const estimator::RouteView<T>* find(std::uint16_t id) const {
    for (std::size_t i = 0; i < ids_.size(); ++i) {
      if (ids_[i] == id) return &views_[i];
    }
    return nullptr;
  }

 private:
  std::vector<std::uint16_t> ids_;
  std::vector<std::uint16_t> block_ids_;
  std::vector<std::vector<estimator::RouteSample<T>>> samples_;
  std::vector<estimator::RouteView<T>> views_;
  std::vector<estimator::RouteView<T>> block_views_;
  app::RouteTableRef<T> ref_{};
};

}  // namespace busrange::sim
