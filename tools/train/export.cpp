#include "tools/train/export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <stdexcept>

namespace busrange::train {

namespace {

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::fabs(x) > m ? std::fabs(x) : m;
  return m;
}

// max |a| over the calibration set: per normalised input, and per hidden layer output,
// through the folded double network (what the kernels compute).
struct Ranges {
  std::vector<double> input;   // per input
  std::vector<double> hidden;  // per hidden layer
};

Ranges activation_ranges(const ExportedNetwork& e, const Dataset& calibration) {
  const std::size_t layers = e.dense_layers();
  Ranges range{std::vector<double>(e.sizes[0], 0.0), std::vector<double>(layers - 1, 0.0)};
  std::vector<double> a, z;
  for (std::size_t k = 0; k < calibration.size(); ++k) {
    const double* x = calibration.input(k);
    a.resize(e.sizes[0]);
    for (std::size_t i = 0; i < e.sizes[0]; ++i) {
      a[i] = (x[i] - e.input_offset[i]) * e.input_scale[i];
      range.input[i] = std::max(range.input[i], std::fabs(a[i]));
    }
    for (std::size_t l = 0; l + 1 < layers; ++l) {
      const std::size_t in = e.sizes[l], out = e.sizes[l + 1];
      z.assign(out, 0.0);
      for (std::size_t j = 0; j < out; ++j) {
        double acc = e.biases[l][j];
        for (std::size_t i = 0; i < in; ++i) acc += e.weights[l][j * in + i] * a[i];
        z[j] = acc > 0.0 ? acc : e.leaky_slope * acc;
      }
      a.swap(z);
      range.hidden[l] = std::max(range.hidden[l], max_abs(a));
    }
  }
  return range;
}

template <typename W>
QuantisedNetwork<W> quantise(const ExportedNetwork& e, const Ranges& ranges, double headroom,
                             std::size_t& bias_saturations) {
  using Acc = typename nn::QuantTraits<W>::Acc;
  constexpr double kWmax = nn::QuantTraits<W>::kMax;
  constexpr double kAmax = nn::kActivationMax;
  constexpr double kBiasLimit = static_cast<double>(nn::QuantTraits<W>::kBiasLimit);
  auto scale_of = [&](double range) { return range > 0.0 ? headroom * range / kAmax : 1.0 / kAmax; };
  const std::size_t layers = e.dense_layers();
  // s_a[l][i]: the activation scale of input i of layer l. The network's inputs get one
  // scale each with int16 weights; with int8 weights one scale for all (the largest):
  // per-input scales fold into layer 0's weights, which moves precision from the
  // 16-bit inputs to the 8-bit weights (docs/nn.md, measured both ways).
  std::vector<std::vector<double>> s_a(layers);
  constexpr bool kPerInput = sizeof(W) > 1;
  for (double r : ranges.input) s_a[0].push_back(scale_of(kPerInput ? r : max_abs(ranges.input)));
  for (std::size_t l = 1; l < layers; ++l) s_a[l].assign(e.sizes[l], scale_of(ranges.hidden[l - 1]));
  QuantisedNetwork<W> q;
  for (double s : s_a[0]) q.input_inv_scale.push_back(static_cast<float>(1.0 / s));
  for (std::size_t l = 0; l < layers; ++l) {
    const std::size_t in = e.sizes[l], out = e.sizes[l + 1];
    const bool hidden = l + 1 < layers;
    std::vector<W> w(in * out);
    std::vector<Acc> b(out);
    std::vector<nn::UnitRequant> rq;
    for (std::size_t j = 0; j < out; ++j) {
      const double* row = e.weights[l].data() + j * in;
      double c_max = 0.0;  // this unit's largest weight per integer input step
      for (std::size_t i = 0; i < in; ++i) c_max = std::max(c_max, std::fabs(row[i] * s_a[l][i]));
      const double c = c_max > 0.0 ? c_max / kWmax : 1.0;  // the unit's accumulator scale
      for (std::size_t i = 0; i < in; ++i) {
        const double r = std::round(row[i] * s_a[l][i] / c);  // to nearest, ties away from zero
        w[j * in + i] = static_cast<W>(r > kWmax ? kWmax : (r < -kWmax ? -kWmax : r));
      }
      double rb = std::round(e.biases[l][j] / c);
      if (rb > kBiasLimit || rb < -kBiasLimit) {
        ++bias_saturations;
        rb = rb > 0 ? kBiasLimit : -kBiasLimit;
      }
      b[j] = static_cast<Acc>(rb);
      if (hidden) {
        const double factor = c / s_a[l + 1][0];
        rq.push_back({to_multiplier(factor), to_multiplier(e.leaky_slope * factor)});
      } else {
        q.output_scale.push_back(static_cast<float>(c));
      }
    }
    q.weights.push_back(std::move(w));
    q.biases.push_back(std::move(b));
    if (hidden) q.requant.push_back(std::move(rq));
  }
  return q;
}

bool is_identifier(const std::string& s) {
  if (s.empty() || (s[0] >= '0' && s[0] <= '9')) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) return false;
  }
  return true;
}

// The shortest decimal that reads back as the same float ("%.9g" always does), as a
// float literal.
std::string float_literal(float v) {
  char buf[48];
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  std::string s(buf);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

std::string double_literal(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s(buf);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

template <typename V, typename F>
void write_array(std::ostream& os, const char* type, const std::string& name, const std::vector<V>& values, F literal) {
  os << "inline constexpr " << type << " " << name << "[" << values.size() << "] = {";
  for (std::size_t i = 0; i < values.size(); ++i) {
    os << (i % 10 == 0 ? "\n    " : " ") << literal(values[i]) << ",";
  }
  os << "\n};\n";
}

template <typename V>
void write_float_list(std::ostream& os, const std::vector<V>& v) {
  os << "{{";
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << float_literal(static_cast<float>(v[i]));
  os << "}}";
}

void write_normalisation(std::ostream& os, const ExportedNetwork& e) {
  os << "    {";
  write_float_list(os, e.input_offset);
  os << ",\n     ";
  write_float_list(os, e.input_scale);
  os << ",\n     ";
  write_float_list(os, e.output_scale);
  os << ",\n     ";
  write_float_list(os, e.output_offset);
  os << "}";
}

void write_pointer_list(std::ostream& os, const std::string& prefix, std::size_t layers) {
  os << "{{";
  for (std::size_t l = 0; l < layers; ++l) os << (l ? ", " : "") << prefix << l;
  os << "}}";
}

template <typename W>
void write_quantised(std::ostream& os, const ExportedNetwork& e, const QuantisedNetwork<W>& q, const char* tag,
                     const char* w_type, const char* acc_type) {
  const std::size_t layers = e.dense_layers();
  const std::string p = std::string("k") + tag;
  for (std::size_t l = 0; l < layers; ++l) {
    write_array(os, w_type, p + "Weights" + std::to_string(l), q.weights[l],
                [](W v) { return std::to_string(static_cast<int>(v)); });
    write_array(os, acc_type, p + "Biases" + std::to_string(l), q.biases[l],
                [](typename QuantisedNetwork<W>::Acc v) { return std::to_string(v); });
  }
  for (std::size_t l = 0; l + 1 < layers; ++l) {
    write_array(os, "::busrange::nn::UnitRequant", p + "Requant" + std::to_string(l), q.requant[l],
                [](const nn::UnitRequant& r) {
                  return "{{" + std::to_string(r.positive.multiplier) + ", " + std::to_string(r.positive.shift) +
                         "}, {" + std::to_string(r.negative.multiplier) + ", " + std::to_string(r.negative.shift) +
                         "}}";
                });
  }
  os << "// Flash of the arrays above (sizeof).\ninline constexpr std::size_t " << p << "ParameterBytes =";
  for (std::size_t l = 0; l < layers; ++l) {
    os << (l ? " +" : "") << "\n    sizeof(" << p << "Weights" << l << ") + sizeof(" << p << "Biases" << l << ")";
    if (l + 1 < layers) os << " + sizeof(" << p << "Requant" << l << ")";
  }
  os << ";\n";
  os << "inline constexpr ::busrange::nn::QuantParams<" << w_type << ", NetShape> " << p << "{\n    ";
  write_pointer_list(os, p + "Weights", layers);
  os << ",\n    ";
  write_pointer_list(os, p + "Biases", layers);
  os << ",\n    ";
  write_pointer_list(os, p + "Requant", layers - 1);
  os << ",\n    ";
  write_float_list(os, q.input_inv_scale);
  os << ",\n    ";
  write_float_list(os, q.output_scale);
  os << ",\n";
  write_normalisation(os, e);
  os << "};\n\n";
}

}  // namespace

nn::Multiplier to_multiplier(double factor) {
  if (!(factor >= 0.0)) throw std::runtime_error("quantisation: negative or NaN requantisation factor");
  if (factor < std::ldexp(1.0, -47)) return {0, static_cast<std::uint8_t>(nn::kShiftMin)};
  int shift = 0;
  double x = factor;
  while (x < nn::kMultiplierMin) {
    x *= 2.0;
    ++shift;
  }
  while (x >= nn::kMultiplierEnd) {
    x *= 0.5;
    --shift;
  }
  double m = std::round(x);
  if (m >= nn::kMultiplierEnd) {
    m *= 0.5;
    --shift;
  }
  if (shift < nn::kShiftMin) {
    throw std::runtime_error("quantisation: requantisation factor " + std::to_string(factor) +
                             " is too large for the rule (>= 2^15)");
  }
  return {static_cast<std::uint16_t>(m), static_cast<std::uint8_t>(shift)};
}

ExportedNetwork export_network(const TrainResult& model, const Dataset& calibration, ExportReport* report,
                               const ExportOptions& options) {
  const Network& net = model.network;
  if (calibration.size() == 0) throw std::invalid_argument("export: empty calibration set");
  if (!(options.activation_headroom >= 1.0)) throw std::invalid_argument("export: activation headroom below 1");
  ExportedNetwork e;
  e.sizes = net.sizes();
  e.leaky_slope = net.config().leaky_slope;
  e.input_offset = model.normalisation.input_offset;
  e.input_scale = model.normalisation.input_scale;
  e.output_scale = model.normalisation.output_scale;
  e.output_offset = model.normalisation.output_offset;
  for (std::size_t l = 0; l < net.dense_layers(); ++l) {
    std::vector<double> w, b;
    net.folded_layer(l, w, b);
    e.weights.push_back(std::move(w));
    e.biases.push_back(std::move(b));
  }
  e.metadata = {model.seed, model.training_set_hash, model.training_samples, model.test_rmse};

  const Ranges ranges = activation_ranges(e, calibration);
  ExportReport r;
  r.calibration_samples = calibration.size();
  r.max_abs_input = ranges.input;
  r.max_abs_activation = ranges.hidden;
  e.int8 = quantise<std::int8_t>(e, ranges, options.activation_headroom, r.int8_bias_saturations);
  e.int16 = quantise<std::int16_t>(e, ranges, options.activation_headroom, r.int16_bias_saturations);
  if (report) *report = r;
  return e;
}

void write_header(const ExportedNetwork& e, const std::string& name, std::ostream& os) {
  if (!is_identifier(name)) throw std::invalid_argument("header: '" + name + "' is not a C++ identifier");
  const std::size_t layers = e.dense_layers();
  char hash[32];
  std::snprintf(hash, sizeof hash, "0x%016llx", static_cast<unsigned long long>(e.metadata.training_set_hash));
  os << "// Generated by the busrange trainer (tools/train/export.cpp): do not edit.\n"
     << "// Network " << name << ": layers " << shape_name(e.sizes) << ", leaky ReLU slope "
     << double_literal(e.leaky_slope) << ", batch normalisation folded.\n"
     << "// Training set: " << e.metadata.training_samples << " samples, hash " << hash
     << " (FNV-1a 64, tools/train/dataset.hpp); seed " << e.metadata.seed << "; test RMSE "
     << double_literal(e.metadata.test_rmse) << " (output units, double network).\n"
     << "// Float weights: kFloat; int8 and int16 (firmware/nn/quantized.hpp's rule): kInt8, kInt16.\n"
     << "#pragma once\n\n#include <cstddef>\n#include <cstdint>\n\n#include \"firmware/nn/mlp.hpp\"\n"
     << "#include \"firmware/nn/quantized.hpp\"\n\n"
     << "namespace busrange::nn::generated::" << name << " {\n\n"
     << "using NetShape = ::busrange::nn::Shape<";
  for (std::size_t i = 0; i < e.sizes.size(); ++i) os << (i ? ", " : "") << e.sizes[i];
  os << ">;\n"
     << "inline constexpr std::uint64_t kTrainingSetHash = " << hash << "ULL;\n"
     << "inline constexpr std::uint64_t kTrainingSamples = " << e.metadata.training_samples << ";\n"
     << "inline constexpr std::uint64_t kSeed = " << e.metadata.seed << ";\n"
     << "inline constexpr double kTestRmse = " << double_literal(e.metadata.test_rmse) << ";\n\n";

  for (std::size_t l = 0; l < layers; ++l) {
    auto lit = [](double v) { return float_literal(static_cast<float>(v)); };
    write_array(os, "float", "kFloatWeights" + std::to_string(l), e.weights[l], lit);
    write_array(os, "float", "kFloatBiases" + std::to_string(l), e.biases[l], lit);
  }
  os << "// Flash of the arrays above (sizeof).\ninline constexpr std::size_t kFloatParameterBytes =";
  for (std::size_t l = 0; l < layers; ++l) {
    os << (l ? " +" : "") << "\n    sizeof(kFloatWeights" << l << ") + sizeof(kFloatBiases" << l << ")";
  }
  os << ";\n";
  os << "inline constexpr ::busrange::nn::MlpParams<float, NetShape> kFloat{\n    ";
  write_pointer_list(os, "kFloatWeights", layers);
  os << ",\n    ";
  write_pointer_list(os, "kFloatBiases", layers);
  os << ",\n    " << float_literal(static_cast<float>(e.leaky_slope)) << ",\n";
  write_normalisation(os, e);
  os << "};\n\n";

  write_quantised(os, e, e.int8, "Int8", "std::int8_t", "std::int32_t");
  write_quantised(os, e, e.int16, "Int16", "std::int16_t", "std::int64_t");
  os << "}  // namespace busrange::nn::generated::" << name << "\n";
}

}  // namespace busrange::train
