// Mlp<T, Shape>: static-size feed-forward network inference in floating point (thesis
// chapter 3: the network that replaces the regen efficiency).
//
//   x_n = (x - input_offset) * input_scale            input normalisation (eq. 21)
//   a_0 = x_n
//   a_{l+1} = leaky(W_l a_l + b_l)   l < L-1          hidden layers, leaky ReLU
//   y_n = W_{L-1} a_{L-1} + b_{L-1}                   linear output
//   y = y_n * output_scale + output_offset            de-normalisation (eq. 22)
//   leaky(u) = u if u > 0, else leaky_slope * u
//
// T is float (the ECU) or double (the host reference). Batch normalisation is folded
// into W and b by the exporter, dropout is the identity at inference: neither appears
// here. Weights and normalisation constants come in MlpParams, which points to static
// const arrays in a generated header (tools/train, docs/nn.md) or to a host loader's
// storage. No heap: the two activation buffers (kScratchBytes) are on the stack.
//
// Bit-exactness: each neuron sums b + w_0 a_0 + w_1 a_1 + ... strictly in that order,
// with -ffp-contract=off and no libm, so a float network gives the same bits on the host
// and on the Cortex-M4F.
#pragma once

#include <array>
#include <cstddef>
#include <utility>

#include "firmware/nn/shape.hpp"

namespace busrange::nn {

// The constants that travel with the weights: x_n = (x - input_offset) * input_scale,
// y = y_n * output_scale + output_offset. The thesis's eq. 21-22 (theta / theta_bar) is
// input_offset 0, input_scale 1 / theta_bar; output_scale Y_bar, output_offset 0.
template <typename T, std::size_t Inputs, std::size_t Outputs>
struct Normalisation {
  std::array<T, Inputs> input_offset;
  std::array<T, Inputs> input_scale;
  std::array<T, Outputs> output_scale;
  std::array<T, Outputs> output_offset;
};

// Layer l's weights are outputs_of(l) rows of inputs_of(l) values (row-major: the
// weight from input i to unit j is weights[l][j * inputs_of(l) + i]).
template <typename T, typename S>
struct MlpParams {
  std::array<const T*, S::kLayers> weights;
  std::array<const T*, S::kLayers> biases;
  T leaky_slope;
  Normalisation<T, S::kInputs, S::kOutputs> normalisation;
};

template <typename T, typename S>
class Mlp {
 public:
  using NetShape = S;
  using Input = std::array<T, S::kInputs>;
  using Output = std::array<T, S::kOutputs>;

  static constexpr std::size_t kMacs = S::kMacs;
  // Flash for the weights and biases (the normalisation adds 2 (in + out) values).
  static constexpr std::size_t kParameterBytes = (S::kWeights + S::kBiases) * sizeof(T);
  // Stack for one inference: two activation buffers of the widest layer.
  static constexpr std::size_t kScratchBytes = 2 * S::kMaxWidth * sizeof(T);

  constexpr explicit Mlp(const MlpParams<T, S>& params) : params_(params) {}

  // Physical inputs in, physical outputs out.
  Output predict(const Input& x) const {
    const auto& n = params_.normalisation;
    Input x_n{};
    for (std::size_t i = 0; i < S::kInputs; ++i) x_n[i] = (x[i] - n.input_offset[i]) * n.input_scale[i];
    Output y = forward_normalised(x_n);
    for (std::size_t k = 0; k < S::kOutputs; ++k) y[k] = y[k] * n.output_scale[k] + n.output_offset[k];
    return y;
  }

  // The network alone: normalised inputs in, normalised outputs out.
  Output forward_normalised(const Input& x_n) const {
    T buffer[2][S::kMaxWidth];
    for (std::size_t i = 0; i < S::kInputs; ++i) buffer[0][i] = x_n[i];
    Output y{};
    layers(buffer, y, std::make_index_sequence<S::kLayers>{});
    return y;
  }

  constexpr const MlpParams<T, S>& params() const { return params_; }

 private:
  template <std::size_t... L>
  void layers(T (&buffer)[2][S::kMaxWidth], Output& y, std::index_sequence<L...>) const {
    (layer<L>(buffer[L % 2], L + 1 == S::kLayers ? y.data() : buffer[(L + 1) % 2]), ...);
  }

  // Layer L, its sizes known at compile time so that the inner product unrolls (on the M4F a
  // loop's counter, compare and branch cost as much as the multiply-add itself).
  template <std::size_t L>
  void layer(const T* in, T* out) const {
    constexpr std::size_t n_in = S::inputs_of(L);
    constexpr std::size_t n_out = S::outputs_of(L);
    const T* w = params_.weights[L];
    const T* b = params_.biases[L];
    for (std::size_t j = 0; j < n_out; ++j) {
      const T* row = w + j * n_in;
      T acc = b[j];
#pragma GCC unroll 16
      for (std::size_t i = 0; i < n_in; ++i) acc = acc + row[i] * in[i];
      if constexpr (L + 1 < S::kLayers) {
        if (!(acc > T(0))) acc = acc * params_.leaky_slope;
      }
      out[j] = acc;
    }
  }

  MlpParams<T, S> params_;
};

}  // namespace busrange::nn
