// QuantMlp<W, Shape>: the same network as Mlp (mlp.hpp) in integer arithmetic, for an
// ECU without an FPU or with little flash. W is the weight type: int8_t (int32
// accumulators) or int16_t (int64 accumulators); activations are int16 in both. The
// exporter (tools/train/export.hpp) makes the integers; docs/nn.md has the rule with
// worked numbers and the measurements behind its choices (16-bit activations and one
// weight scale per unit: with 8-bit activations or one weight scale per layer the int8
// network misses its 2 % accuracy bound several times over).
//
// THE QUANTISATION RULE (Wmax = 127 or 32767 for the weights, Amax = 32767)
//
// Representation. Every quantity is symmetric, without a zero point: real = integer *
// scale, integers in [-max, max] (-max-1 is never produced or accepted). The exporter
// chooses the activation scales: one per normalised input x_n[i], s_a[0][i] (the
// exporter makes them equal for int8 weights), and one per hidden layer's output,
// s_a[l][i] = s_a[l] for l >= 1; each is headroom x max |a| over the calibration set /
// Amax (headroom 2 by default). Each unit j of layer l gets one accumulator scale
// c[l][j] = max_i |W_l[j][i] s_a[l][i]| / Wmax (a weight scale per unit; for l = 0 the
// input scales fold into it), and the exporter stores
//   wq[l][j][i] = round(W_l[j][i] s_a[l][i] / c[l][j])             W-bit weights
//   bq[l][j] = round(b_l[j] / c[l][j]), |bq| <= kBiasLimit            Acc-bit biases
//   per unit j of a hidden layer l < L-1, two multipliers (m, k), m * 2^-k ~ a factor:
//     positive: M_lj = c[l][j] / s_a[l+1]
//     negative: leaky_slope * M_lj        (the leaky slope, applied in integer)
//     m in [2^15, 2^16) (16 bits) or m = 0 (a factor below 2^-47, or slope 0), k in [1, 62]
//   input_inv_scale[i] = float(1 / s_a[0][i]),  output_scale[j] = float(c[L-1][j]).
// round() in the exporter is to nearest, ties away from zero, in double. The kernel
// trusts these ranges; valid() checks them (the weights-file loader calls it).
//
// Inference.
//  1. Input quantisation (float, once per input, after the float normalisation):
//     v = x_n[i] * input_inv_scale[i]. NaN gives 0, v >= Amax + 0.5 gives Amax,
//     v <= -(Amax + 0.5) gives -Amax (each one saturation:
//     the values that would round outside [-Amax, Amax]); otherwise q = v rounded to
//     nearest, ties away from zero, computed exactly: t = trunc(v), r = v - t (exact),
//     t + 1 if r >= 0.5, t - 1 if r <= -0.5.
//  2. Each unit j of layer l (integer only): acc = bq[j] + sum_i wq[j][i] * a[i], the
//     products exact in int32, summed in Acc in index order. No overflow is possible:
//     |acc| <= fan-in * Wmax * Amax + kBiasLimit < 2^31 (int8 weights, fan-in <= 256) or
//     2^46 (int16 weights, fan-in <= 32768): kMaxFanIn, checked at compile time.
//  3. Requantisation of a hidden unit (integer only): (m, k) = acc >= 0 ? positive :
//     negative; p = int64(acc) * m (|p| < 2^62); q = round_shift(p, k) with
//       round_shift(p, k) = (p + 2^(k-1)) >> k         if p >= 0
//                           -((-p + 2^(k-1)) >> k)      if p < 0
//     (round to nearest, ties away from zero; only non-negative values are shifted);
//     a = clamp(q, -Amax, Amax), a clamp is one saturation. Leaky ReLU and rescaling are
//     one multiplication and one rounding.
//  4. Output de-quantisation (float): y_n[j] = float(acc_j) * output_scale[j], then the
//     same de-normalisation as the float network.
// Steps 2-3 are integer operations with every intermediate bounded, so they give the
// same bits on every target; steps 1 and 4 are single IEEE float operations
// (int -> float conversion is correctly rounded), so the whole path does too.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/nn/mlp.hpp"
#include "firmware/nn/shape.hpp"

namespace busrange::nn {

using Activation = std::int16_t;
inline constexpr std::int32_t kActivationMax = 32767;

template <typename W>
struct QuantTraits;

template <>
struct QuantTraits<std::int8_t> {
  using Acc = std::int32_t;
  static constexpr std::int32_t kMax = 127;
  static constexpr Acc kBiasLimit = (Acc{1} << 30) - 1;
  static constexpr std::size_t kMaxFanIn = 256;  // 256 * 127 * 32767 < 2^30
};

template <>
struct QuantTraits<std::int16_t> {
  using Acc = std::int64_t;
  static constexpr std::int32_t kMax = 32767;
  static constexpr Acc kBiasLimit = (Acc{1} << 45) - 1;
  static constexpr std::size_t kMaxFanIn = 32768;  // 2^15 * 32767^2 < 2^45
};

// The accumulator bounds of rule step 2, and |acc * m| < 2^62 for step 3.
static_assert(std::int64_t{QuantTraits<std::int8_t>::kMaxFanIn} * 127 * kActivationMax +
                      QuantTraits<std::int8_t>::kBiasLimit <= std::int64_t{INT32_MAX},
              "int8: the accumulator fits int32");
static_assert(std::int64_t{QuantTraits<std::int16_t>::kMaxFanIn} * 32767 * kActivationMax +
                      QuantTraits<std::int16_t>::kBiasLimit < (std::int64_t{1} << 46),
              "int16: |acc| < 2^46, so |acc * m| < 2^62 with a 16-bit m");

inline constexpr int kMultiplierBits = 16;
inline constexpr std::int32_t kMultiplierMin = 1 << (kMultiplierBits - 1);
inline constexpr std::int32_t kMultiplierEnd = 1 << kMultiplierBits;  // exclusive
inline constexpr int kShiftMin = 1;
inline constexpr int kShiftMax = 62;

// A real factor multiplier * 2^-shift.
struct Multiplier {
  std::uint16_t multiplier;
  std::uint8_t shift;
};

// The requantisation of one hidden unit: acc >= 0 uses positive, acc < 0 negative.
struct UnitRequant {
  Multiplier positive;
  Multiplier negative;
};

constexpr bool valid(const Multiplier& m) {
  return (m.multiplier == 0 || m.multiplier >= kMultiplierMin) && m.shift >= kShiftMin && m.shift <= kShiftMax;
}

// Round to nearest, ties away from zero, of p / 2^k (k in [1, 62], |p| < 2^62).
constexpr std::int64_t round_shift(std::int64_t p, int k) {
  const std::int64_t half = std::int64_t{1} << (k - 1);
  return p >= 0 ? (p + half) >> k : -((-p + half) >> k);
}

// Rule step 1: one normalised input to its integer, counting a saturation.
constexpr Activation quantise_input(float x_n, float inv_scale, std::uint32_t& saturations) {
  constexpr float kLimit = static_cast<float>(kActivationMax) + 0.5f;  // exact in float
  const float v = x_n * inv_scale;
  if (!(v == v)) {
    ++saturations;
    return Activation{0};
  }
  if (v >= kLimit) {
    ++saturations;
    return static_cast<Activation>(kActivationMax);
  }
  if (v <= -kLimit) {
    ++saturations;
    return static_cast<Activation>(-kActivationMax);
  }
  auto t = static_cast<std::int32_t>(v);      // toward zero
  const float r = v - static_cast<float>(t);  // exact: the fraction of v
  if (r >= 0.5f) {
    ++t;
  } else if (r <= -0.5f) {
    --t;
  }
  return static_cast<Activation>(t);
}

// A rescaled value into [-Amax, Amax], a clamp counting one saturation.
constexpr Activation clamp_activation(std::int64_t q, std::uint32_t& saturations) {
  if (q > kActivationMax) {
    ++saturations;
    return static_cast<Activation>(kActivationMax);
  }
  if (q < -kActivationMax) {
    ++saturations;
    return static_cast<Activation>(-kActivationMax);
  }
  return static_cast<Activation>(q);
}

// Rule step 3: a hidden unit's accumulator to its activation, counting a saturation.
template <typename Acc>
constexpr Activation requantise(Acc acc, const UnitRequant& r, std::uint32_t& saturations) {
  const Multiplier& m = acc < 0 ? r.negative : r.positive;
  return clamp_activation(round_shift(static_cast<std::int64_t>(acc) * m.multiplier, m.shift), saturations);
}

// requant[l] points to outputs_of(l) UnitRequant for each hidden layer l < kLayers - 1.
template <typename W, typename S>
struct QuantParams {
  using Acc = typename QuantTraits<W>::Acc;
  std::array<const W*, S::kLayers> weights;  // row-major, as MlpParams
  std::array<const Acc*, S::kLayers> biases;
  std::array<const UnitRequant*, S::kLayers - 1> requant;
  std::array<float, S::kInputs> input_inv_scale;
  std::array<float, S::kOutputs> output_scale;
  Normalisation<float, S::kInputs, S::kOutputs> normalisation;
};

// Every integer in the rule's range (the weights-file loader and the tests check this).
template <typename W, typename S>
constexpr bool valid(const QuantParams<W, S>& p) {
  for (std::size_t l = 0; l < S::kLayers; ++l) {
    for (std::size_t j = 0; j < S::outputs_of(l); ++j) {
      const auto b = p.biases[l][j];
      if (b > QuantTraits<W>::kBiasLimit || b < -QuantTraits<W>::kBiasLimit) return false;
      if (l + 1 < S::kLayers && (!valid(p.requant[l][j].positive) || !valid(p.requant[l][j].negative))) return false;
    }
    for (std::size_t i = 0; i < S::inputs_of(l) * S::outputs_of(l); ++i) {
      if (p.weights[l][i] < -QuantTraits<W>::kMax) return false;
    }
  }
  return true;
}

template <typename W, typename S>
class QuantMlp {
  static_assert(S::kMaxFanIn <= QuantTraits<W>::kMaxFanIn, "fan-in too large for the accumulator bound");

 public:
  using NetShape = S;
  using Acc = typename QuantTraits<W>::Acc;
  using Input = std::array<float, S::kInputs>;
  using Output = std::array<float, S::kOutputs>;
  using QuantInput = std::array<Activation, S::kInputs>;
  using AccOutput = std::array<Acc, S::kOutputs>;

  static constexpr std::size_t kMacs = S::kMacs;
  // Flash: weights, biases, the hidden units' requantisation.
  static constexpr std::size_t kParameterBytes =
      S::kWeights * sizeof(W) + S::kBiases * sizeof(Acc) + (S::kBiases - S::kOutputs) * sizeof(UnitRequant);
  // Stack for one inference: two activation buffers of the widest layer and the outputs.
  static constexpr std::size_t kScratchBytes = 2 * S::kMaxWidth * sizeof(Activation) + S::kOutputs * sizeof(Acc);

  constexpr explicit QuantMlp(const QuantParams<W, S>& params) : params_(params) {}

  // Physical inputs in, physical outputs out; `saturations` counts this call's clamps.
  Output predict(const Input& x, std::uint32_t& saturations) const {
    const auto& n = params_.normalisation;
    Input x_n{};
    for (std::size_t i = 0; i < S::kInputs; ++i) x_n[i] = (x[i] - n.input_offset[i]) * n.input_scale[i];
    const AccOutput acc = forward_quantised(quantise(x_n, saturations), saturations);
    Output y = dequantise(acc);
    for (std::size_t k = 0; k < S::kOutputs; ++k) y[k] = y[k] * n.output_scale[k] + n.output_offset[k];
    return y;
  }
  Output predict(const Input& x) const {
    std::uint32_t saturations = 0;
    return predict(x, saturations);
  }

  // Rule step 1 for the whole input.
  QuantInput quantise(const Input& x_n, std::uint32_t& saturations) const {
    QuantInput q{};
    for (std::size_t i = 0; i < S::kInputs; ++i) q[i] = quantise_input(x_n[i], params_.input_inv_scale[i], saturations);
    return q;
  }

  // Rule steps 2-3: integer only.
  AccOutput forward_quantised(const QuantInput& q, std::uint32_t& saturations) const {
    Activation buffer[2][S::kMaxWidth];
    for (std::size_t i = 0; i < S::kInputs; ++i) buffer[0][i] = q[i];
    AccOutput out{};
    for (std::size_t l = 0; l < S::kLayers; ++l) {
      const Activation* in = buffer[l % 2];
      const W* w = params_.weights[l];
      const Acc* b = params_.biases[l];
      const std::size_t n_in = S::inputs_of(l);
      const bool last = l + 1 == S::kLayers;
      for (std::size_t j = 0; j < S::outputs_of(l); ++j) {
        const W* row = w + j * n_in;
        Acc acc = b[j];
        for (std::size_t i = 0; i < n_in; ++i) {
          acc = acc + static_cast<Acc>(static_cast<std::int32_t>(row[i]) * static_cast<std::int32_t>(in[i]));
        }
        if (last) {
          out[j] = acc;
        } else {
          buffer[(l + 1) % 2][j] = requantise(acc, params_.requant[l][j], saturations);
        }
      }
    }
    return out;
  }

  // Rule step 4 without the de-normalisation: normalised outputs.
  Output dequantise(const AccOutput& acc) const {
    Output y_n{};
    for (std::size_t k = 0; k < S::kOutputs; ++k) y_n[k] = static_cast<float>(acc[k]) * params_.output_scale[k];
    return y_n;
  }

  constexpr const QuantParams<W, S>& params() const { return params_; }

 private:
  QuantParams<W, S> params_;
};

}  // namespace busrange::nn
