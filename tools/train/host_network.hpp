// HostNetwork<Shape>: an ExportedNetwork loaded at run time, run through the firmware's
// kernels (firmware/nn) in double, float, int16 and int8. LoadedNetwork holds one of
// the sizes this program is built for (HostShapes); a weights file of any other size is
// an error that names the sizes there are.
//
// Host only: the storage is std::vector (the ECU uses a generated header instead). The
// networks returned point into the HostNetwork: keep it alive and unchanged while they
// are used.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "firmware/common/status.hpp"
#include "firmware/nn/mlp.hpp"
#include "firmware/nn/quantized.hpp"
#include "firmware/nn/regen_shapes.hpp"
#include "tools/train/exported_network.hpp"
#include "tools/train/weights_file.hpp"

namespace busrange::train {

// The network sizes the host programs are built for: adding one here is all it takes.
using HostShapes = std::tuple<nn::RegenCompactShape, nn::RegenThesisShape, nn::RegenCompactSocShape,
                              nn::RegenCompactExtendedShape, nn::RegenThesisExtendedShape>;

template <typename S>
class HostNetwork {
 public:
  using Shape = S;
  static bool matches(const ExportedNetwork& e) {
    if (e.sizes.size() != S::kSizeCount) return false;
    for (std::size_t i = 0; i < S::kSizeCount; ++i) {
      if (e.sizes[i] != S::kSizes[i]) return false;
    }
    return true;
  }

  // Precondition: matches(e) (make_host_network checks it).
  explicit HostNetwork(ExportedNetwork e) : e_(std::move(e)) {
    for (std::size_t l = 0; l < S::kLayers; ++l) {
      float_weights_.emplace_back(e_.weights[l].size());
      float_biases_.emplace_back(e_.biases[l].size());
      for (std::size_t k = 0; k < e_.weights[l].size(); ++k) float_weights_[l][k] = static_cast<float>(e_.weights[l][k]);
      for (std::size_t k = 0; k < e_.biases[l].size(); ++k) float_biases_[l][k] = static_cast<float>(e_.biases[l][k]);
    }
  }

  nn::Mlp<double, S> double_network() const { return nn::Mlp<double, S>(params<double>(e_.weights, e_.biases)); }
  nn::Mlp<float, S> float_network() const { return nn::Mlp<float, S>(params<float>(float_weights_, float_biases_)); }
  nn::QuantMlp<std::int8_t, S> int8_network() const { return nn::QuantMlp<std::int8_t, S>(quant_params(e_.int8)); }
  nn::QuantMlp<std::int16_t, S> int16_network() const { return nn::QuantMlp<std::int16_t, S>(quant_params(e_.int16)); }

  const ExportedNetwork& exported() const { return e_; }

 private:
  template <typename T>
  nn::Normalisation<T, S::kInputs, S::kOutputs> normalisation() const {
    nn::Normalisation<T, S::kInputs, S::kOutputs> n{};
    for (std::size_t i = 0; i < S::kInputs; ++i) {
      n.input_offset[i] = static_cast<T>(e_.input_offset[i]);
      n.input_scale[i] = static_cast<T>(e_.input_scale[i]);
    }
    for (std::size_t k = 0; k < S::kOutputs; ++k) {
      n.output_scale[k] = static_cast<T>(e_.output_scale[k]);
      n.output_offset[k] = static_cast<T>(e_.output_offset[k]);
    }
    return n;
  }

  template <typename T, typename V>
  nn::MlpParams<T, S> params(const std::vector<std::vector<V>>& w, const std::vector<std::vector<V>>& b) const {
    nn::MlpParams<T, S> p{};
    for (std::size_t l = 0; l < S::kLayers; ++l) {
      p.weights[l] = w[l].data();
      p.biases[l] = b[l].data();
    }
    p.leaky_slope = static_cast<T>(e_.leaky_slope);
    p.normalisation = normalisation<T>();
    return p;
  }

  template <typename Q>
  nn::QuantParams<Q, S> quant_params(const QuantisedNetwork<Q>& q) const {
    nn::QuantParams<Q, S> p{};
    for (std::size_t l = 0; l < S::kLayers; ++l) {
      p.weights[l] = q.weights[l].data();
      p.biases[l] = q.biases[l].data();
    }
    for (std::size_t l = 0; l + 1 < S::kLayers; ++l) p.requant[l] = q.requant[l].data();
    for (std::size_t i = 0; i < S::kInputs; ++i) p.input_inv_scale[i] = q.input_inv_scale[i];
    for (std::size_t k = 0; k < S::kOutputs; ++k) p.output_scale[k] = q.output_scale[k];
    p.normalisation = normalisation<float>();
    return p;
  }

  ExportedNetwork e_;
  std::vector<std::vector<float>> float_weights_, float_biases_;
};

namespace detail {
template <typename Tuple>
struct HostVariant;
template <typename... S>
struct HostVariant<std::tuple<S...>> {
  using type = std::variant<HostNetwork<S>...>;
};
}  // namespace detail

// One of the HostShapes, chosen by the file. visit(f) calls f(const HostNetwork<S>&).
class LoadedNetwork {
 public:
  using Variant = detail::HostVariant<HostShapes>::type;
  explicit LoadedNetwork(Variant v) : v_(std::move(v)) {}

  template <typename F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), v_);
  }
  const ExportedNetwork& exported() const {
    return std::visit([](const auto& n) -> const ExportedNetwork& { return n.exported(); }, v_);
  }

 private:
  Variant v_;
};

// "3-16-16-1, 3-100-250-200-100-1, 4-16-16-1, 5-16-16-1 and 5-100-250-200-100-1"
std::string host_shape_names();

// Wraps `e` in the HostNetwork of its size. Returns: kOk; kParseError if this program
// has no network of that size (`error`: "source: layer sizes ... are not built into
// this program (it has ...)").
Status make_host_network(ExportedNetwork e, const std::string& source_name, std::optional<LoadedNetwork>& out,
                         std::string& error);

// read_weights_file() then make_host_network(). Returns their codes.
Status load_network_file(const std::string& path, std::optional<LoadedNetwork>& out, std::string& error);

}  // namespace busrange::train
