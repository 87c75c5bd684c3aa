// Network: the trainer's feed-forward network in double (host only, docs/nn.md).
//
// Each hidden layer is  dense -> [batch normalisation] -> leaky ReLU -> [dropout];  the
// output layer is dense and linear. Batch normalisation sits between the dense layer
// and the activation, so the exporter can fold it into the dense weights; dropout is
// inverted (kept activations are scaled by 1/(1-p) in training, identity at inference).
//
// Training-mode batch normalisation uses the minibatch's mean and (biased) variance;
// inference uses population statistics over the training set that the trainer sets
// with update_batch_norm_statistics() after every epoch.
//
// The loss of a minibatch of B samples (normalised outputs y_n, targets t_n):
//   L = 1/(B K) sum (y_n - t_n)^2                                    (MSE, K outputs)
//     + w/B sum_b [ v_sign^2 + v_mag^2 ]                              (physics penalty)
// with the power P = y_n[0] * output_scale + output_offset (W) of output 0 and the
// sample's raw torque T and speed omega, both violations in normalised units
// (divided by output_scale):
//   v_sign = max(0, -P) if T > 0, max(0, P) if T < 0      (P_EM has the torque's sign)
//   v_mag  = max(0, T omega - P) if T < 0                 (regen: |P_EM| <= |T omega|)
// In traction |P_EM| > T omega is physical (losses), so the magnitude term is regen only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/vbus/sensors/random.hpp"

namespace busrange::train {

struct HiddenLayer {
  std::size_t width = 16;
  bool batch_norm = false;
  double dropout = 0.0;  // rate in [0, 1)
};

struct NetworkConfig {
  std::size_t inputs = 3;
  std::size_t outputs = 1;
  std::vector<HiddenLayer> hidden{{16, false, 0.0}, {16, false, 0.0}};
  double leaky_slope = 0.01;
  double batch_norm_epsilon = 1e-5;
};

// The optional physics term of the loss (see the file comment).
struct PhysicsPenalty {
  double weight = 0.0;  // 0: off
  std::size_t torque_input = 0;  // index into the raw inputs
  std::size_t speed_input = 1;
};

struct LossOptions {
  PhysicsPenalty penalty;
  double output_scale = 1.0;  // output 0: P = y_n * output_scale + output_offset
  double output_offset = 0.0;
};

// A minibatch, row-major: x_n and x_raw are size x inputs, t_n is size x outputs.
struct Batch {
  std::size_t size = 0;
  const double* x_n = nullptr;
  const double* t_n = nullptr;
  const double* x_raw = nullptr;  // for the physics penalty; may be null when it is off
};

// One dropout mask per hidden layer: size x width values, 0 or 1/(1-p); an empty
// vector for a layer without dropout (and for all of them in a gradient check).
using DropoutMasks = std::vector<std::vector<double>>;

class Network {
 public:
  explicit Network(const NetworkConfig& config);  // throws std::invalid_argument

  const NetworkConfig& config() const { return config_; }
  std::size_t dense_layers() const { return layers_.size(); }
  std::vector<std::size_t> sizes() const;  // inputs, hidden widths, outputs

  // He initialisation for leaky ReLU (normal, sd sqrt(2 / ((1 + slope^2) fan_in))),
  // sd sqrt(1 / fan_in) for the output layer, zero biases, gamma 1, beta 0.
  void initialise(sim::Pcg32& rng);

  // Every trainable parameter, flat (per dense layer: W, b, then gamma, beta if it has
  // batch normalisation); gradients use the same layout.
  std::vector<double>& parameters() { return params_; }
  const std::vector<double>& parameters() const { return params_; }

  const double* weights(std::size_t layer) const { return params_.data() + layers_[layer].w; }
  const double* biases(std::size_t layer) const { return params_.data() + layers_[layer].b; }
  bool has_batch_norm(std::size_t layer) const { return layers_[layer].batch_norm; }
  const double* gamma(std::size_t layer) const { return params_.data() + layers_[layer].gamma; }
  const double* beta(std::size_t layer) const { return params_.data() + layers_[layer].beta; }
  const std::vector<double>& batch_norm_mean(std::size_t layer) const { return layers_[layer].mean; }
  const std::vector<double>& batch_norm_var(std::size_t layer) const { return layers_[layer].var; }

  // Inference (population statistics, no dropout): one normalised sample.
  void forward(const double* x_n, double* y_n) const;

  // The loss of a minibatch in training mode; `gradient` gets dL/dparameters.
  double loss_and_gradient(const Batch& batch, const DropoutMasks& masks, const LossOptions& options,
                           std::vector<double>& gradient) const;
  // The same loss without the gradient (the gradient check's finite differences).
  double loss(const Batch& batch, const DropoutMasks& masks, const LossOptions& options) const;

  // Sets every batch normalisation's mean and (biased) variance to their values over
  // `n` normalised samples, layer by layer in inference mode.
  void update_batch_norm_statistics(const double* x_n, std::size_t n);

  // Layer `layer` with its batch normalisation folded in (inference-equivalent):
  //   W' = W gamma / sqrt(var + eps),  b' = (b - mean) gamma / sqrt(var + eps) + beta.
  void folded_layer(std::size_t layer, std::vector<double>& w, std::vector<double>& b) const;

 private:
  struct Layer {
    std::size_t in = 0, out = 0;
    std::size_t w = 0, b = 0;          // offsets into params_
    bool batch_norm = false;
    std::size_t gamma = 0, beta = 0;   // offsets (batch_norm only)
    double dropout = 0.0;
    std::vector<double> mean, var;     // population statistics (batch_norm only)
  };

  double run_batch(const Batch& batch, const DropoutMasks& masks, const LossOptions& options,
                   std::vector<double>* gradient) const;

  NetworkConfig config_;
  std::vector<Layer> layers_;
  std::vector<double> params_;
};

}  // namespace busrange::train
