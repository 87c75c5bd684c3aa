// train(): minibatch Adam on the MSE (+ the optional physics penalty) of a Network,
// deterministic for a seed (host only, docs/nn.md).
//
// One PCG32 stream (sim/vbus/sensors/random.hpp), seeded with config.seed, draws in this
// order: the initial weights; then per epoch the shuffle of the training set (Fisher-
// Yates) and, per minibatch, the dropout masks. No std::random distributions, no
// threads, no libm beyond sqrt: the same seed and data give the same weights, bit for
// bit, with any compiler and standard library (built with -ffp-contract=off).
//
// The data are normalised before training (inputs and outputs, see Normalisation); after
// every epoch the batch normalisation statistics are set over the whole training set
// and the test RMSE (physical output units, inference mode) is measured.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "tools/train/dataset.hpp"
#include "tools/train/network.hpp"

namespace busrange::train {

// x_n = (x - input_offset) * input_scale; y = y_n * output_scale + output_offset (the
// firmware's form, firmware/nn/mlp.hpp).
struct Normalisation {
  std::vector<double> input_offset, input_scale;
  std::vector<double> output_scale, output_offset;
};

enum class NormalisationKind {
  kStandardise,  // zero mean, unit standard deviation over the training set
  kMinMax,       // [0, 1] over the training set (the thesis's "between 0 and 1")
  kGiven,        // TrainConfig::given_normalisation (e.g. the analytical model's averages)
};

Normalisation fit_normalisation(const Dataset& d, NormalisationKind kind);

struct TrainConfig {
  NetworkConfig network;
  std::size_t epochs = 60;      // thesis Table 4
  std::size_t batch_size = 4;   // thesis Table 4
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double adam_epsilon = 1e-8;
  // Learning rate times this factor every `learning_rate_drop_period` epochs (0: never).
  double learning_rate_drop_factor = 1.0;
  std::size_t learning_rate_drop_period = 0;
  std::uint64_t seed = 1;
  PhysicsPenalty penalty;
  NormalisationKind normalisation = NormalisationKind::kStandardise;
  Normalisation given_normalisation;
  // Per-epoch progress ("epoch 3/60 loss ... test RMSE ..."); nullptr silences it.
  std::ostream* progress;
  TrainConfig();
};

// The compact default (docs/nn.md): 3-16-16-1 for theta = [T_diff, omega_diff, eta_EM],
// no batch normalisation or dropout, minibatch 16, 40 epochs, Adam at 3e-3 halved
// every 10 epochs.
TrainConfig compact_regen_config();
// The thesis's Table 4: fully connected [100, 250, 200, 100], batch normalisation after
// the first, dropout 0.1 after the last hidden layer, minibatch 4, 60 epochs; Adam at
// 1e-3 (MATLAB's default).
TrainConfig thesis_regen_config();

struct EpochStats {
  std::size_t epoch;  // 1-based
  double loss;        // mean minibatch loss (normalised units, penalty included)
  double test_rmse;   // physical output units
};

struct TrainResult {
  Network network;
  Normalisation normalisation;
  std::vector<EpochStats> history;
  double test_rmse = 0.0;
  std::uint64_t seed = 0;
  std::uint64_t training_set_hash = 0;
  std::size_t training_samples = 0;

  // Inference in physical units (double, batch norm unfolded): the reference the
  // firmware's networks are checked against.
  void predict(const double* x, double* y) const;
};

// Returns the trained network. A minibatch of one sample is skipped when the network has
// batch normalisation (its batch variance is 0). Throws std::invalid_argument on a bad
// configuration or data that do not fit it.
TrainResult train(const Dataset& training, const Dataset& test, const TrainConfig& config);

// RMSE of `model` over `d` (physical units, all outputs).
double rmse(const TrainResult& model, const Dataset& d);

}  // namespace busrange::train
