// ExportedNetwork: a trained network in the firmware's form, with run-time sizes: batch
// normalisation folded into the dense weights, the normalisation constants, the int8 and
// int16 quantisations (firmware/nn/quantized.hpp's rule) and the metadata. The exporter
// (export.hpp) makes one; the generated header and the weights file (weights_file.hpp)
// are two spellings of it; HostNetwork (host_network.hpp) runs it through the firmware
// kernels. Host only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/nn/quantized.hpp"

namespace busrange::train {

template <typename W>
struct QuantisedNetwork {
  using Acc = typename nn::QuantTraits<W>::Acc;
  std::vector<std::vector<W>> weights;                 // per layer, row-major (out x in)
  std::vector<std::vector<Acc>> biases;                // per layer
  std::vector<std::vector<nn::UnitRequant>> requant;   // per hidden layer, per unit
  std::vector<float> input_inv_scale;                  // per input
  std::vector<float> output_scale;                     // per output
};

struct NetworkMetadata {
  std::uint64_t seed = 0;
  std::uint64_t training_set_hash = 0;  // dataset_hash() of the training set
  std::uint64_t training_samples = 0;
  double test_rmse = 0.0;               // output units, the double network on the test set
};

struct ExportedNetwork {
  std::vector<std::size_t> sizes;  // inputs, hidden widths, outputs
  double leaky_slope = 0.0;
  std::vector<double> input_offset, input_scale, output_scale, output_offset;
  std::vector<std::vector<double>> weights, biases;  // per layer, batch norm folded
  QuantisedNetwork<std::int8_t> int8;
  QuantisedNetwork<std::int16_t> int16;
  NetworkMetadata metadata;

  std::size_t dense_layers() const { return sizes.empty() ? 0 : sizes.size() - 1; }
};

// "3-16-16-1"
std::string shape_name(const std::vector<std::size_t>& sizes);

}  // namespace busrange::train
