#include "tools/train/trainer.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <stdexcept>

#include "sim/vbus/sensors/random.hpp"

namespace busrange::train {

TrainConfig::TrainConfig() : progress(&std::cerr) {}

TrainConfig compact_regen_config() {
  TrainConfig c;
  c.network.inputs = 3;
  c.network.outputs = 1;
  c.network.hidden = {{16, false, 0.0}, {16, false, 0.0}};
  c.epochs = 40;
  c.batch_size = 16;
  c.learning_rate = 3e-3;
  c.learning_rate_drop_factor = 0.5;
  c.learning_rate_drop_period = 10;
  return c;
}

TrainConfig thesis_regen_config() {
  TrainConfig c;
  c.network.inputs = 3;
  c.network.outputs = 1;
  c.network.hidden = {{100, true, 0.0}, {250, false, 0.0}, {200, false, 0.0}, {100, false, 0.1}};
  c.epochs = 60;
  c.batch_size = 4;
  c.learning_rate = 1e-3;
  return c;
}

namespace {

void fit_columns(const std::vector<double>& v, std::size_t columns, NormalisationKind kind,
                 std::vector<double>& offset, std::vector<double>& scale) {
  const std::size_t n = columns == 0 ? 0 : v.size() / columns;
  offset.assign(columns, 0.0);
  scale.assign(columns, 1.0);
  for (std::size_t c = 0; c < columns; ++c) {
    if (kind == NormalisationKind::kStandardise) {
      double mean = 0.0;
      for (std::size_t k = 0; k < n; ++k) mean += v[k * columns + c];
      mean /= static_cast<double>(n);
      double var = 0.0;
      for (std::size_t k = 0; k < n; ++k) {
        const double d = v[k * columns + c] - mean;
        var += d * d;
      }
      const double sd = std::sqrt(var / static_cast<double>(n));
      offset[c] = mean;
      scale[c] = sd > 0.0 ? sd : 1.0;
    } else {
      double lo = v[c], hi = v[c];
      for (std::size_t k = 0; k < n; ++k) {
        lo = v[k * columns + c] < lo ? v[k * columns + c] : lo;
        hi = v[k * columns + c] > hi ? v[k * columns + c] : hi;
      }
      offset[c] = lo;
      scale[c] = hi > lo ? hi - lo : 1.0;
    }
  }
}

std::size_t uniform_index(sim::Pcg32& rng, std::size_t n) {
  return static_cast<std::size_t>((static_cast<std::uint64_t>(rng.next()) * n) >> 32);
}

void normalise(const Dataset& d, const Normalisation& norm, std::vector<double>& x_n, std::vector<double>& y_n) {
  x_n.resize(d.x.size());
  y_n.resize(d.y.size());
  for (std::size_t k = 0; k < d.size(); ++k) {
    for (std::size_t i = 0; i < d.inputs; ++i) {
      x_n[k * d.inputs + i] = (d.x[k * d.inputs + i] - norm.input_offset[i]) * norm.input_scale[i];
    }
    for (std::size_t o = 0; o < d.outputs; ++o) {
      y_n[k * d.outputs + o] = (d.y[k * d.outputs + o] - norm.output_offset[o]) / norm.output_scale[o];
    }
  }
}

}  // namespace

Normalisation fit_normalisation(const Dataset& d, NormalisationKind kind) {
  if (d.size() == 0) throw std::invalid_argument("normalisation: empty data set");
  Normalisation n;
  std::vector<double> in_scale;  // the spread: input_scale is its reciprocal
  fit_columns(d.x, d.inputs, kind, n.input_offset, in_scale);
  n.input_scale.resize(d.inputs);
  for (std::size_t i = 0; i < d.inputs; ++i) n.input_scale[i] = 1.0 / in_scale[i];
  fit_columns(d.y, d.outputs, kind, n.output_offset, n.output_scale);
  return n;
}

void TrainResult::predict(const double* x, double* y) const {
  const std::size_t in = network.config().inputs;
  const std::size_t out = network.config().outputs;
  std::vector<double> x_n(in), y_n(out);
  for (std::size_t i = 0; i < in; ++i) x_n[i] = (x[i] - normalisation.input_offset[i]) * normalisation.input_scale[i];
  network.forward(x_n.data(), y_n.data());
  for (std::size_t o = 0; o < out; ++o) y[o] = y_n[o] * normalisation.output_scale[o] + normalisation.output_offset[o];
}

double rmse(const TrainResult& model, const Dataset& d) {
  if (d.size() == 0) return 0.0;
  std::vector<double> y(d.outputs);
  double sum = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    model.predict(d.input(k), y.data());
    for (std::size_t o = 0; o < d.outputs; ++o) {
      const double e = y[o] - d.output(k)[o];
      sum += e * e;
    }
  }
  return std::sqrt(sum / static_cast<double>(d.size() * d.outputs));
}

TrainResult train(const Dataset& training, const Dataset& test, const TrainConfig& config) {
  const NetworkConfig& nc = config.network;
  if (training.inputs != nc.inputs || training.outputs != nc.outputs) {
    throw std::invalid_argument("train: the training set has " + std::to_string(training.inputs) + " inputs and " +
                                std::to_string(training.outputs) + " outputs, the network " +
                                std::to_string(nc.inputs) + " and " + std::to_string(nc.outputs));
  }
  if (test.size() > 0 && (test.inputs != nc.inputs || test.outputs != nc.outputs)) {
    throw std::invalid_argument("train: the test set does not fit the network");
  }
  if (training.size() == 0) throw std::invalid_argument("train: empty training set");
  if (config.batch_size == 0) throw std::invalid_argument("train: batch size 0");
  if (config.penalty.weight > 0.0 &&
      (config.penalty.torque_input >= nc.inputs || config.penalty.speed_input >= nc.inputs)) {
    throw std::invalid_argument("train: the physics penalty's torque or speed input is not an input");
  }

  TrainResult result{Network(nc), {}, {}, 0.0, config.seed, dataset_hash(training), training.size()};
  Network& net = result.network;
  if (config.normalisation == NormalisationKind::kGiven) {
    const Normalisation& g = config.given_normalisation;
    if (g.input_offset.size() != nc.inputs || g.input_scale.size() != nc.inputs ||
        g.output_offset.size() != nc.outputs || g.output_scale.size() != nc.outputs) {
      throw std::invalid_argument("train: the given normalisation does not fit the network");
    }
    result.normalisation = g;
  } else {
    result.normalisation = fit_normalisation(training, config.normalisation);
  }
  std::vector<double> x_n, t_n;
  normalise(training, result.normalisation, x_n, t_n);

  sim::Pcg32 rng(config.seed);
  net.initialise(rng);
  std::vector<double>& theta = net.parameters();
  std::vector<double> m(theta.size(), 0.0), v(theta.size(), 0.0), grad;
  double beta1_t = 1.0, beta2_t = 1.0;

  bool has_batch_norm = false;
  for (const HiddenLayer& h : nc.hidden) has_batch_norm = has_batch_norm || h.batch_norm;
  const LossOptions options{config.penalty, result.normalisation.output_scale[0],
                            result.normalisation.output_offset[0]};

  const std::size_t n = training.size();
  const std::size_t bs = config.batch_size;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::vector<double> bx(bs * nc.inputs), bt(bs * nc.outputs), braw(bs * nc.inputs);
  DropoutMasks masks(nc.hidden.size());
  double lr = config.learning_rate;

  for (std::size_t epoch = 1; epoch <= config.epochs; ++epoch) {
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[uniform_index(rng, i)]);
    double loss_sum = 0.0;
    std::size_t batches = 0;
    for (std::size_t start = 0; start < n; start += bs) {
      const std::size_t size = start + bs <= n ? bs : n - start;
      if (size == 1 && has_batch_norm) continue;
      for (std::size_t s = 0; s < size; ++s) {
        const std::size_t k = order[start + s];
        for (std::size_t i = 0; i < nc.inputs; ++i) {
          bx[s * nc.inputs + i] = x_n[k * nc.inputs + i];
          braw[s * nc.inputs + i] = training.x[k * nc.inputs + i];
        }
        for (std::size_t o = 0; o < nc.outputs; ++o) bt[s * nc.outputs + o] = t_n[k * nc.outputs + o];
      }
      for (std::size_t l = 0; l < nc.hidden.size(); ++l) {
        const double p = nc.hidden[l].dropout;
        if (p <= 0.0) continue;
        masks[l].resize(size * nc.hidden[l].width);
        for (double& mk : masks[l]) mk = rng.uniform() < p ? 0.0 : 1.0 / (1.0 - p);
      }
      const Batch batch{size, bx.data(), bt.data(), braw.data()};
      loss_sum += net.loss_and_gradient(batch, masks, options, grad);
      ++batches;
      // Adam (Kingma and Ba 2015) with bias correction; beta^t by repeated products.
      beta1_t *= config.beta1;
      beta2_t *= config.beta2;
      const double c1 = 1.0 / (1.0 - beta1_t);
      const double c2 = 1.0 / (1.0 - beta2_t);
      for (std::size_t k = 0; k < theta.size(); ++k) {
        m[k] = config.beta1 * m[k] + (1.0 - config.beta1) * grad[k];
        v[k] = config.beta2 * v[k] + (1.0 - config.beta2) * grad[k] * grad[k];
        theta[k] -= lr * (m[k] * c1) / (std::sqrt(v[k] * c2) + config.adam_epsilon);
      }
    }
    if (has_batch_norm) net.update_batch_norm_statistics(x_n.data(), n);
    const double test_rmse = rmse(result, test);
    const double loss = batches ? loss_sum / static_cast<double>(batches) : 0.0;
    result.history.push_back({epoch, loss, test_rmse});
    result.test_rmse = test_rmse;
    if (config.progress) {
      char line[128];
      std::snprintf(line, sizeof line, "epoch %zu/%zu  loss %.6e  test RMSE %.6g\n", epoch, config.epochs, loss,
                    test_rmse);
      *config.progress << line << std::flush;
    }
    if (config.learning_rate_drop_period > 0 && epoch % config.learning_rate_drop_period == 0) {
      lr *= config.learning_rate_drop_factor;
    }
  }
  return result;
}

}  // namespace busrange::train
