#include "tools/train/host_network.hpp"

namespace busrange::train {

namespace {

template <typename... S>
std::string names(std::tuple<S...>*) {
  std::vector<std::string> list{shape_name(std::vector<std::size_t>(S::kSizes.begin(), S::kSizes.end()))...};
  std::string out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    out += (i == 0 ? "" : (i + 1 == list.size() ? " and " : ", ")) + list[i];
  }
  return out;
}

template <typename... S>
bool wrap(ExportedNetwork& e, std::optional<LoadedNetwork>& out, std::tuple<S...>*) {
  auto try_one = [&](auto* shape) {
    using Shape = std::remove_pointer_t<decltype(shape)>;
    if (out || !HostNetwork<Shape>::matches(e)) return false;
    out.emplace(LoadedNetwork::Variant(std::in_place_type<HostNetwork<Shape>>, std::move(e)));
    return true;
  };
  return (try_one(static_cast<S*>(nullptr)) || ...);
}

}  // namespace

std::string host_shape_names() { return names(static_cast<HostShapes*>(nullptr)); }

Status make_host_network(ExportedNetwork e, const std::string& source_name, std::optional<LoadedNetwork>& out,
                         std::string& error) {
  const std::string shape = shape_name(e.sizes);
  std::optional<LoadedNetwork> made;
  if (!wrap(e, made, static_cast<HostShapes*>(nullptr))) {
    error = source_name + ": layer sizes " + shape + " are not built into this program (it has " + host_shape_names() +
            ")";
    return Status::kParseError;
  }
  out = std::move(made);
  return Status::kOk;
}

Status load_network_file(const std::string& path, std::optional<LoadedNetwork>& out, std::string& error) {
  ExportedNetwork e;
  if (const Status s = read_weights_file(path, e, error); s != Status::kOk) return s;
  return make_host_network(std::move(e), path, out, error);
}

}  // namespace busrange::train
