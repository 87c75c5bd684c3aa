#include "tools/train/network.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace busrange::train {

Network::Network(const NetworkConfig& config) : config_(config) {
  if (config.inputs == 0 || config.outputs == 0) throw std::invalid_argument("network: no inputs or no outputs");
  if (!(config.leaky_slope >= 0.0 && config.leaky_slope < 1.0)) {
    throw std::invalid_argument("network: leaky slope must be in [0, 1)");
  }
  if (!(config.batch_norm_epsilon > 0.0)) throw std::invalid_argument("network: batch norm epsilon must be > 0");
  std::size_t offset = 0;
  std::size_t in = config.inputs;
  for (std::size_t l = 0; l <= config.hidden.size(); ++l) {
    const bool output = l == config.hidden.size();
    Layer ly;
    ly.in = in;
    ly.out = output ? config.outputs : config.hidden[l].width;
    if (ly.out == 0) throw std::invalid_argument("network: hidden layer " + std::to_string(l) + " has width 0");
    ly.w = offset;
    offset += ly.in * ly.out;
    ly.b = offset;
    offset += ly.out;
    if (!output) {
      const HiddenLayer& h = config.hidden[l];
      if (!(h.dropout >= 0.0 && h.dropout < 1.0)) {
        throw std::invalid_argument("network: dropout of hidden layer " + std::to_string(l) + " must be in [0, 1)");
      }
      ly.dropout = h.dropout;
      ly.batch_norm = h.batch_norm;
      if (h.batch_norm) {
        ly.gamma = offset;
        offset += ly.out;
        ly.beta = offset;
        offset += ly.out;
        ly.mean.assign(ly.out, 0.0);
        ly.var.assign(ly.out, 1.0);
      }
    }
    layers_.push_back(ly);
    in = ly.out;
  }
  params_.assign(offset, 0.0);
  for (const Layer& ly : layers_) {
    if (ly.batch_norm) {
      for (std::size_t j = 0; j < ly.out; ++j) params_[ly.gamma + j] = 1.0;
    }
  }
}

std::vector<std::size_t> Network::sizes() const {
  std::vector<std::size_t> s{config_.inputs};
  for (const Layer& ly : layers_) s.push_back(ly.out);
  return s;
}

void Network::initialise(sim::Pcg32& rng) {
  const double a = config_.leaky_slope;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    Layer& ly = layers_[l];
    const bool output = l + 1 == layers_.size();
    const double gain = output ? 1.0 : 2.0 / (1.0 + a * a);
    const double sd = std::sqrt(gain / static_cast<double>(ly.in));
    for (std::size_t k = 0; k < ly.in * ly.out; ++k) params_[ly.w + k] = rng.normal(0.0, sd);
    for (std::size_t j = 0; j < ly.out; ++j) params_[ly.b + j] = 0.0;
    if (ly.batch_norm) {
      for (std::size_t j = 0; j < ly.out; ++j) {
        params_[ly.gamma + j] = 1.0;
        params_[ly.beta + j] = 0.0;
      }
      ly.mean.assign(ly.out, 0.0);
      ly.var.assign(ly.out, 1.0);
    }
  }
}

namespace {

// z (n x out) = a (n x in) W^T + b
void dense(const double* w, const double* b, const double* a, std::size_t n, std::size_t in, std::size_t out,
           double* z) {
  for (std::size_t s = 0; s < n; ++s) {
    const double* x = a + s * in;
    for (std::size_t j = 0; j < out; ++j) {
      const double* row = w + j * in;
      double acc = b[j];
      for (std::size_t i = 0; i < in; ++i) acc += row[i] * x[i];
      z[s * out + j] = acc;
    }
  }
}

}  // namespace

void Network::forward(const double* x_n, double* y_n) const {
  std::vector<double> a(x_n, x_n + config_.inputs);
  std::vector<double> z;
  const double slope = config_.leaky_slope;
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Layer& ly = layers_[l];
    z.assign(ly.out, 0.0);
    dense(weights(l), biases(l), a.data(), 1, ly.in, ly.out, z.data());
    if (l + 1 == layers_.size()) break;
    for (std::size_t j = 0; j < ly.out; ++j) {
      double u = z[j];
      if (ly.batch_norm) {
        const double is = 1.0 / std::sqrt(ly.var[j] + config_.batch_norm_epsilon);
        u = params_[ly.gamma + j] * (u - ly.mean[j]) * is + params_[ly.beta + j];
      }
      z[j] = u > 0.0 ? u : slope * u;
    }
    a.swap(z);
  }
  for (std::size_t k = 0; k < config_.outputs; ++k) y_n[k] = z[k];
}

double Network::loss_and_gradient(const Batch& batch, const DropoutMasks& masks, const LossOptions& options,
                                  std::vector<double>& gradient) const {
  return run_batch(batch, masks, options, &gradient);
}

double Network::loss(const Batch& batch, const DropoutMasks& masks, const LossOptions& options) const {
  return run_batch(batch, masks, options, nullptr);
}

double Network::run_batch(const Batch& batch, const DropoutMasks& masks, const LossOptions& options,
                          std::vector<double>* gradient) const {
  const std::size_t n = batch.size;
  const std::size_t depth = layers_.size();
  const double slope = config_.leaky_slope;
  const double eps = config_.batch_norm_epsilon;
  if (n == 0) throw std::invalid_argument("network: empty batch");

  auto mask_of = [&](std::size_t l) -> const std::vector<double>* {
    return l < masks.size() && !masks[l].empty() ? &masks[l] : nullptr;
  };

  // Forward, keeping what the backward pass needs.
  std::vector<std::vector<double>> act(depth + 1);   // input of each layer; act[depth] = output
  std::vector<std::vector<double>> pre(depth);       // u: input of the activation
  std::vector<std::vector<double>> xhat(depth);      // batch norm: normalised z
  std::vector<std::vector<double>> inv_std(depth);   // batch norm: 1/sqrt(var + eps) per unit
  act[0].assign(batch.x_n, batch.x_n + n * config_.inputs);
  for (std::size_t l = 0; l < depth; ++l) {
    const Layer& ly = layers_[l];
    std::vector<double> z(n * ly.out);
    dense(weights(l), biases(l), act[l].data(), n, ly.in, ly.out, z.data());
    if (l + 1 == depth) {
      act[depth] = std::move(z);
      break;
    }
    if (ly.batch_norm) {
      xhat[l].resize(n * ly.out);
      inv_std[l].resize(ly.out);
      for (std::size_t j = 0; j < ly.out; ++j) {
        double mean = 0.0;
        for (std::size_t s = 0; s < n; ++s) mean += z[s * ly.out + j];
        mean /= static_cast<double>(n);
        double var = 0.0;
        for (std::size_t s = 0; s < n; ++s) {
          const double d = z[s * ly.out + j] - mean;
          var += d * d;
        }
        var /= static_cast<double>(n);
        const double is = 1.0 / std::sqrt(var + eps);
        inv_std[l][j] = is;
        for (std::size_t s = 0; s < n; ++s) {
          const double xh = (z[s * ly.out + j] - mean) * is;
          xhat[l][s * ly.out + j] = xh;
          z[s * ly.out + j] = params_[ly.gamma + j] * xh + params_[ly.beta + j];
        }
      }
    }
    pre[l] = z;
    const std::vector<double>* mask = mask_of(l);
    for (std::size_t k = 0; k < z.size(); ++k) {
      double h = z[k] > 0.0 ? z[k] : slope * z[k];
      if (mask) h *= (*mask)[k];
      z[k] = h;
    }
    act[l + 1] = std::move(z);
  }

  // Loss and its gradient with respect to the normalised outputs.
  const std::size_t outs = config_.outputs;
  const std::vector<double>& y = act[depth];
  std::vector<double> dy(n * outs);
  const double mse_norm = 1.0 / static_cast<double>(n * outs);
  double loss = 0.0;
  for (std::size_t k = 0; k < n * outs; ++k) {
    const double e = y[k] - batch.t_n[k];
    loss += e * e * mse_norm;
    dy[k] = 2.0 * e * mse_norm;
  }
  const PhysicsPenalty& pen = options.penalty;
  if (pen.weight > 0.0) {
    if (batch.x_raw == nullptr) throw std::invalid_argument("network: the physics penalty needs the raw inputs");
    const double w = pen.weight / static_cast<double>(n);
    const double os = options.output_scale;
    for (std::size_t s = 0; s < n; ++s) {
      const double p = y[s * outs] * os + options.output_offset;
      const double torque = batch.x_raw[s * config_.inputs + pen.torque_input];
      const double speed = batch.x_raw[s * config_.inputs + pen.speed_input];
      double v_sign = 0.0, d_sign = 0.0;  // violation and d(violation)/d(y_n)
      if (torque > 0.0 && p < 0.0) {
        v_sign = -p / os;
        d_sign = -1.0;
      } else if (torque < 0.0 && p > 0.0) {
        v_sign = p / os;
        d_sign = 1.0;
      }
      double v_mag = 0.0, d_mag = 0.0;
      if (torque < 0.0 && torque * speed - p > 0.0) {
        v_mag = (torque * speed - p) / os;
        d_mag = -1.0;
      }
      loss += w * (v_sign * v_sign + v_mag * v_mag);
      dy[s * outs] += w * (2.0 * v_sign * d_sign + 2.0 * v_mag * d_mag);
    }
  }
  if (gradient == nullptr) return loss;

  // Backward.
  std::vector<double>& g = *gradient;
  g.assign(params_.size(), 0.0);
  std::vector<double> da = std::move(dy);  // dL/d(output of layer l)
  for (std::size_t l = depth; l-- > 0;) {
    const Layer& ly = layers_[l];
    std::vector<double> dz(n * ly.out);
    if (l + 1 == depth) {
      dz = da;
    } else {
      const std::vector<double>* mask = mask_of(l);
      for (std::size_t k = 0; k < dz.size(); ++k) {
        double d = da[k];
        if (mask) d *= (*mask)[k];
        dz[k] = pre[l][k] > 0.0 ? d : slope * d;  // dz holds dL/du here
      }
      if (ly.batch_norm) {
        const double inv_n = 1.0 / static_cast<double>(n);
        for (std::size_t j = 0; j < ly.out; ++j) {
          double sum_du = 0.0, sum_du_xhat = 0.0;
          for (std::size_t s = 0; s < n; ++s) {
            sum_du += dz[s * ly.out + j];
            sum_du_xhat += dz[s * ly.out + j] * xhat[l][s * ly.out + j];
          }
          g[ly.gamma + j] += sum_du_xhat;
          g[ly.beta + j] += sum_du;
          const double k = params_[ly.gamma + j] * inv_std[l][j] * inv_n;
          for (std::size_t s = 0; s < n; ++s) {
            const std::size_t idx = s * ly.out + j;
            dz[idx] = k * (static_cast<double>(n) * dz[idx] - sum_du - xhat[l][idx] * sum_du_xhat);
          }
        }
      }
    }
    const double* a = act[l].data();
    for (std::size_t s = 0; s < n; ++s) {
      for (std::size_t j = 0; j < ly.out; ++j) {
        const double d = dz[s * ly.out + j];
        g[ly.b + j] += d;
        double* gw = g.data() + ly.w + j * ly.in;
        const double* x = a + s * ly.in;
        for (std::size_t i = 0; i < ly.in; ++i) gw[i] += d * x[i];
      }
    }
    if (l == 0) break;
    std::vector<double> da_prev(n * ly.in, 0.0);
    const double* w = weights(l);
    for (std::size_t s = 0; s < n; ++s) {
      for (std::size_t j = 0; j < ly.out; ++j) {
        const double d = dz[s * ly.out + j];
        const double* row = w + j * ly.in;
        double* out = da_prev.data() + s * ly.in;
        for (std::size_t i = 0; i < ly.in; ++i) out[i] += d * row[i];
      }
    }
    da = std::move(da_prev);
  }
  return loss;
}

void Network::update_batch_norm_statistics(const double* x_n, std::size_t n) {
  if (n == 0) return;
  std::vector<double> a(x_n, x_n + n * config_.inputs);
  const double slope = config_.leaky_slope;
  for (std::size_t l = 0; l + 1 < layers_.size(); ++l) {
    Layer& ly = layers_[l];
    std::vector<double> z(n * ly.out);
    dense(weights(l), biases(l), a.data(), n, ly.in, ly.out, z.data());
    if (ly.batch_norm) {
      for (std::size_t j = 0; j < ly.out; ++j) {
        double mean = 0.0;
        for (std::size_t s = 0; s < n; ++s) mean += z[s * ly.out + j];
        mean /= static_cast<double>(n);
        double var = 0.0;
        for (std::size_t s = 0; s < n; ++s) {
          const double d = z[s * ly.out + j] - mean;
          var += d * d;
        }
        var /= static_cast<double>(n);
        ly.mean[j] = mean;
        ly.var[j] = var;
        const double is = 1.0 / std::sqrt(var + config_.batch_norm_epsilon);
        for (std::size_t s = 0; s < n; ++s) {
          double& v = z[s * ly.out + j];
          v = params_[ly.gamma + j] * (v - mean) * is + params_[ly.beta + j];
        }
      }
    }
    for (double& v : z) v = v > 0.0 ? v : slope * v;
    a.swap(z);
  }
}

void Network::folded_layer(std::size_t layer, std::vector<double>& w, std::vector<double>& b) const {
  const Layer& ly = layers_[layer];
  w.assign(weights(layer), weights(layer) + ly.in * ly.out);
  b.assign(biases(layer), biases(layer) + ly.out);
  if (!ly.batch_norm) return;
  for (std::size_t j = 0; j < ly.out; ++j) {
    const double scale = params_[ly.gamma + j] / std::sqrt(ly.var[j] + config_.batch_norm_epsilon);
    for (std::size_t i = 0; i < ly.in; ++i) w[j * ly.in + i] *= scale;
    b[j] = (b[j] - ly.mean[j]) * scale + params_[ly.beta + j];
  }
}

}  // namespace busrange::train
