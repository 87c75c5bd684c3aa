// Export: a trained network (trainer.hpp) to the firmware's form (exported_network.hpp)
// and to a generated C++ header of static const arrays (host only, docs/nn.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>

#include "tools/train/dataset.hpp"
#include "tools/train/exported_network.hpp"
#include "tools/train/trainer.hpp"

namespace busrange::train {

// What quantisation found on the calibration set.
struct ExportReport {
  std::size_t calibration_samples = 0;
  std::vector<double> max_abs_input;       // per normalised input
  std::vector<double> max_abs_activation;  // per hidden layer
  std::size_t int8_bias_saturations = 0;
  std::size_t int16_bias_saturations = 0;
};

struct ExportOptions {
  // The activation scales leave this factor of room above the largest |a_l| seen on
  // the calibration set, for inputs the calibration set did not have (docs/nn.md).
  double activation_headroom = 2.0;
};

// Folds batch normalisation, copies the normalisation and metadata, and quantises to
// int8 and int16 by the rule of firmware/nn/quantized.hpp. The activation scales are
// headroom x max |a| / Amax over `calibration` (raw inputs; usually the training set),
// per input for the network's input and per layer for the hidden layers.
// Throws std::runtime_error if a requantisation factor is outside the rule's range
// (>= 2^15), std::invalid_argument for an empty calibration set or headroom < 1.
ExportedNetwork export_network(const TrainResult& model, const Dataset& calibration, ExportReport* report = nullptr,
                               const ExportOptions& options = {});

// The rule's multiplier for a real factor (m in [2^15, 2^16), shift in [1, 62]; 0 for a
// factor below 2^-47). Throws std::runtime_error for factor >= 2^15 or < 0.
nn::Multiplier to_multiplier(double factor);

// Writes a header that defines, in namespace busrange::nn::generated::<name>:
//   NetShape (nn::Shape<sizes...>), kTrainingSetHash, kTrainingSamples, kSeed, kTestRmse,
//   kFloat (nn::MlpParams<float, NetShape>), kInt8 and kInt16 (nn::QuantParams), and the
//   arrays they point to. `name` must be a C++ identifier (std::invalid_argument).
void write_header(const ExportedNetwork& net, const std::string& name, std::ostream& os);

}  // namespace busrange::train
