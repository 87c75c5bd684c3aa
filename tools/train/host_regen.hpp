// HostRegen: a weights file loaded as the firmware's regen block (PIML) on the host.
//
// It owns the loaded network and the kernel object (double, float, int16 or int8) that
// model::RegenNetworkRef points to, so `block<T>(vehicle)` gives a model::RegenBlock<T>
// for the simulator, the estimator or the route look-ahead. Keep the HostRegen alive and
// in place while a block made from it is used (it is neither copied nor moved).
//
// Host only (std::shared_ptr for the type-erased kernel); the ECU uses a generated header.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include "firmware/common/status.hpp"
#include "firmware/model/regen_block.hpp"
#include "firmware/vehicle/vehicle_params.hpp"
#include "tools/train/host_network.hpp"

namespace busrange::train {

enum class RegenKernel : std::uint8_t { kDouble, kFloat, kInt16, kInt8 };

// "double", "float", "int16", "int8"; parse returns false for anything else.
const char* kernel_name(RegenKernel k);
bool parse_kernel(const std::string& name, RegenKernel& out);

// The bundled bus's network built into the program (firmware/nn/bundled_regen.hpp), in the
// float, int16 or int8 kernel (kDouble gives float: the header has the ECU's kernels).
model::RegenNetworkRef<double> bundled_regen_ref_double(RegenKernel kernel);
model::RegenNetworkRef<float> bundled_regen_ref_float(RegenKernel kernel);
template <typename T>
model::RegenNetworkRef<T> bundled_regen_ref(RegenKernel kernel) {
  if constexpr (std::is_same_v<T, double>) {
    return bundled_regen_ref_double(kernel);
  } else {
    return bundled_regen_ref_float(kernel);
  }
}
// "the bundled 4-16-16-1 network (data/nn/regen_compact_soc.brnn)"
const char* bundled_regen_name();

class HostRegen {
 public:
  HostRegen(const HostRegen&) = delete;
  HostRegen& operator=(const HostRegen&) = delete;

  // Loads `path` and makes the kernel. Returns load_network_file()'s codes.
  static Status load(const std::string& path, RegenKernel kernel, std::unique_ptr<HostRegen>& out,
                     std::string& error);
  // The same over a network already in memory (tests, the trainer).
  static std::unique_ptr<HostRegen> from(ExportedNetwork network, RegenKernel kernel);

  template <typename T>
  model::RegenNetworkRef<T> ref() const {
    static_assert(std::is_same_v<T, double> || std::is_same_v<T, float>, "double or float");
    if constexpr (std::is_same_v<T, double>) {
      return ref_double_;
    } else {
      return ref_float_;
    }
  }
  template <typename T>
  model::RegenBlock<T> block(const VehicleParams& vehicle) const {
    return model::RegenBlock<T>(vehicle, ref<T>());
  }

  RegenKernel kernel() const { return kernel_; }
  std::size_t inputs() const { return loaded_->exported().sizes.front(); }
  const ExportedNetwork& exported() const { return loaded_->exported(); }
  std::string sizes() const;  // "4-16-16-1"

 private:
  HostRegen(LoadedNetwork loaded, RegenKernel kernel);

  std::optional<LoadedNetwork> loaded_;
  RegenKernel kernel_;
  std::shared_ptr<const void> network_;  // the nn::Mlp / nn::QuantMlp the refs point to
  model::RegenNetworkRef<double> ref_double_{};
  model::RegenNetworkRef<float> ref_float_{};
};

}  // namespace busrange::train
