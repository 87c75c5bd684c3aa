// Shape<Sizes...>: the layer sizes of a feed-forward network as template parameters,
// and what follows from them at compile time (weights, MACs, scratch memory).
//
//   Shape<3, 16, 16, 1>: 3 inputs, two hidden layers of 16, 1 output; 3 dense layers.
//
// Layer l (0 .. kLayers-1) maps inputs_of(l) values to outputs_of(l) values with an
// outputs_of(l) x inputs_of(l) weight matrix and outputs_of(l) biases.
#pragma once

#include <array>
#include <cstddef>

namespace busrange::nn {

template <std::size_t... Sizes>
struct Shape {
  static_assert(sizeof...(Sizes) >= 2, "a network has at least an input and an output layer");
  static_assert(((Sizes > 0) && ...), "every layer has at least one unit");

  static constexpr std::size_t kSizeCount = sizeof...(Sizes);
  static constexpr std::array<std::size_t, kSizeCount> kSizes{{Sizes...}};
  static constexpr std::size_t kLayers = kSizeCount - 1;  // dense layers
  static constexpr std::size_t kInputs = kSizes[0];
  static constexpr std::size_t kOutputs = kSizes[kSizeCount - 1];

  static constexpr std::size_t inputs_of(std::size_t layer) { return kSizes[layer]; }
  static constexpr std::size_t outputs_of(std::size_t layer) { return kSizes[layer + 1]; }

  // One multiply-accumulate per weight: the cost of one inference.
  static constexpr std::size_t kWeights = [] {
    std::size_t n = 0;
    for (std::size_t l = 0; l + 1 < kSizeCount; ++l) n += kSizes[l] * kSizes[l + 1];
    return n;
  }();
  static constexpr std::size_t kMacs = kWeights;
  static constexpr std::size_t kBiases = [] {
    std::size_t n = 0;
    for (std::size_t l = 1; l < kSizeCount; ++l) n += kSizes[l];
    return n;
  }();
  // The widest layer: the kernels ping-pong between two buffers of this many values.
  static constexpr std::size_t kMaxWidth = [] {
    std::size_t n = 0;
    for (std::size_t s : kSizes) n = s > n ? s : n;
    return n;
  }();
  // The largest fan-in: it bounds the integer kernels' accumulators.
  static constexpr std::size_t kMaxFanIn = [] {
    std::size_t n = 0;
    for (std::size_t l = 0; l + 1 < kSizeCount; ++l) n = kSizes[l] > n ? kSizes[l] : n;
    return n;
  }();
};

}  // namespace busrange::nn
