#include "sim/config/route_table_toml.hpp"

#include <toml++/toml.h>

#include <filesystem>

#include "sim/common/read_text_file.hpp"
#include "sim/common/toml_text.hpp"
#include "tools/common/route_file.hpp"

namespace busrange::sim {
namespace {

constexpr double kMaxRouteId = 64255;  // Route_Command.RouteId's range (J1939 word); 0 is "no route"

bool fail(std::string& error, const std::string& where, const std::string& what) {
  error = where + ": " + what;
  return false;
}

// A RouteId node: an integer 1..64255.
bool route_id(const toml::node& n, const std::string& source, const std::string& what, std::uint16_t& id,
              std::string& error) {
  const auto v = n.value<std::int64_t>();
  if (!n.is_integer() || !v) return fail(error, location(source, n.source()), what + " must be an integer, got " + type_name(n));
  if (*v < 1 || *v > static_cast<std::int64_t>(kMaxRouteId)) {
    return fail(error, location(source, n.source()), what + " " + std::to_string(*v) + ": must be 1..64255 (0 is no route)");
  }
  id = static_cast<std::uint16_t>(*v);
  return true;
}

}  // namespace

Status parse_route_table_toml(const std::string& text, const std::string& source, const std::string& base_dir,
                              RouteTableFile& out, std::string& error) {
  toml::table root;
  if (!parse_toml_text(text, source, root, error)) return Status::kParseError;
  RouteTableFile f;
  for (const auto& [key, node] : root) {
    if (key.str() != "route" && key.str() != "block") {
      error = location(source, key.source()) + ": unknown key \"" + std::string(key.str()) + "\" (keys: block, [[route]])";
      return Status::kParseError;
    }
  }
  const toml::node* routes = root.get("route");
  if (routes == nullptr) {
    error = source + ": no [[route]]";
    return Status::kParseError;
  }
  const toml::array* list = routes->as_array();
  if (list == nullptr || !list->is_array_of_tables()) {
    error = location(source, routes->source()) + ": route must be an array of tables ([[route]]), got " + type_name(*routes);
    return Status::kParseError;
  }
  if (list->size() > kMaxRoutes) {
    error = location(source, routes->source()) + ": " + std::to_string(list->size()) + " routes, at most " +
            std::to_string(kMaxRoutes);
    return Status::kParseError;
  }
  for (const toml::node& rn : *list) {
    const toml::table& r = *rn.as_table();
    for (const auto& [key, node] : r) {
      if (key.str() != "id" && key.str() != "profile") {
        error = location(source, key.source()) + ": unknown key \"" + std::string(key.str()) + "\" in [[route]] (keys: id, profile)";
        return Status::kParseError;
      }
    }
    const toml::node* idn = r.get("id");
    const toml::node* pn = r.get("profile");
    if (idn == nullptr || pn == nullptr) {
      error = location(source, rn.source()) + ": a [[route]] needs id and profile";
      return Status::kParseError;
    }
    std::uint16_t id = 0;
    if (!route_id(*idn, source, "route id", id, error)) return Status::kParseError;
    for (const std::uint16_t seen : f.ids) {
      if (seen == id) {
        error = location(source, idn->source()) + ": route id " + std::to_string(id) + " given twice";
        return Status::kParseError;
      }
    }
    const auto file = pn->value<std::string>();
    if (!pn->is_string() || !file || file->empty()) {
      error = location(source, pn->source()) + ": profile must be a file name (a string), got " + type_name(*pn);
      return Status::kParseError;
    }
    const std::filesystem::path p(*file);
    const std::string path = p.is_absolute() || base_dir.empty() ? *file : (std::filesystem::path(base_dir) / p).string();
    estimator::RouteProfile profile;
    std::string why;
    if (const Status s = cli::read_route_file(path, profile, why); s != Status::kOk) {
      error = location(source, pn->source()) + ": route " + std::to_string(id) + ": " + why;
      return s;
    }
    if (profile.size < 2) {
      error = location(source, pn->source()) + ": route " + std::to_string(id) + ": " + path +
              ": fewer than two points (a route needs a start and an end)";
      return Status::kParseError;
    }
    f.ids.push_back(id);
    f.profiles.push_back(profile);
  }
  if (const toml::node* bn = root.get("block")) {
    const toml::array* b = bn->as_array();
    if (b == nullptr) {
      error = location(source, bn->source()) + ": block must be an array of RouteIds, got " + type_name(*bn);
      return Status::kParseError;
    }
    if (b->size() > estimator::kBlockCapacity + 1) {
      error = location(source, bn->source()) + ": " + std::to_string(b->size()) + " trips in the block, at most " +
              std::to_string(estimator::kBlockCapacity + 1);
      return Status::kParseError;
    }
    for (const toml::node& n : *b) {
      std::uint16_t id = 0;
      if (!route_id(n, source, "block RouteId", id, error)) return Status::kParseError;
      bool known = false;
      for (const std::uint16_t r : f.ids) known = known || r == id;
      if (!known) {
        error = location(source, n.source()) + ": block RouteId " + std::to_string(id) + " is not a [[route]] of the file";
        return Status::kParseError;
      }
      f.block.push_back(id);
    }
  }
  out = std::move(f);
  return Status::kOk;
}

Status load_route_table_file(const std::string& path, RouteTableFile& out, std::string& error) {
  std::string text;
  if (const Status s = read_text_file(path, text, error, kTomlMaxBytes); s != Status::kOk) return s;
  return parse_route_table_toml(text, path, std::filesystem::path(path).parent_path().string(), out, error);
}

}  // namespace busrange::sim
