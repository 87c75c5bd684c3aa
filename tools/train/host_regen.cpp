#include "tools/train/host_regen.hpp"

#include <utility>

#include "firmware/nn/bundled_regen.hpp"

namespace busrange::train {

const char* kernel_name(RegenKernel k) {
  switch (k) {
    case RegenKernel::kDouble: return "double";
    case RegenKernel::kFloat: return "float";
    case RegenKernel::kInt16: return "int16";
    case RegenKernel::kInt8: return "int8";
  }
  return "?";
}

bool parse_kernel(const std::string& name, RegenKernel& out) {
  for (RegenKernel k : {RegenKernel::kDouble, RegenKernel::kFloat, RegenKernel::kInt16, RegenKernel::kInt8}) {
    if (name == kernel_name(k)) {
      out = k;
      return true;
    }
  }
  return false;
}

HostRegen::HostRegen(LoadedNetwork loaded, RegenKernel kernel) : loaded_(std::move(loaded)), kernel_(kernel) {
  // The kernels point into the HostNetwork inside loaded_, which stays where it is.
  loaded_->visit([this](const auto& host) {
    auto keep = [this](auto network) {
      auto held = std::make_shared<const decltype(network)>(network);
      ref_double_ = model::regen_network_ref<double>(*held);
      ref_float_ = model::regen_network_ref<float>(*held);
      network_ = std::move(held);
    };
    switch (kernel_) {
      case RegenKernel::kDouble: keep(host.double_network()); break;
      case RegenKernel::kFloat: keep(host.float_network()); break;
      case RegenKernel::kInt16: keep(host.int16_network()); break;
      case RegenKernel::kInt8: keep(host.int8_network()); break;
    }
  });
}

Status HostRegen::load(const std::string& path, RegenKernel kernel, std::unique_ptr<HostRegen>& out,
                       std::string& error) {
  std::optional<LoadedNetwork> loaded;
  if (const Status s = load_network_file(path, loaded, error); s != Status::kOk) return s;
  out.reset(new HostRegen(std::move(*loaded), kernel));
  return Status::kOk;
}

std::unique_ptr<HostRegen> HostRegen::from(ExportedNetwork network, RegenKernel kernel) {
  std::optional<LoadedNetwork> loaded;
  std::string error;
  if (make_host_network(std::move(network), "network", loaded, error) != Status::kOk) return nullptr;
  return std::unique_ptr<HostRegen>(new HostRegen(std::move(*loaded), kernel));
}

namespace {
template <typename T>
model::RegenNetworkRef<T> bundled_ref(RegenKernel kernel) {
  switch (kernel) {
    case RegenKernel::kInt16: return model::regen_network_ref<T>(nn::kBundledRegenInt16);
    case RegenKernel::kInt8: return model::regen_network_ref<T>(nn::kBundledRegenInt8);
    case RegenKernel::kDouble:
    case RegenKernel::kFloat: break;
  }
  return model::regen_network_ref<T>(nn::kBundledRegenFloat);
}
}  // namespace

model::RegenNetworkRef<double> bundled_regen_ref_double(RegenKernel kernel) { return bundled_ref<double>(kernel); }
model::RegenNetworkRef<float> bundled_regen_ref_float(RegenKernel kernel) { return bundled_ref<float>(kernel); }
const char* bundled_regen_name() { return "the bundled 4-16-16-1 network (data/nn/regen_compact_soc.brnn)"; }

std::string HostRegen::sizes() const { return shape_name(loaded_->exported().sizes); }

}  // namespace busrange::train
