// FixedQuantMlp<W, S, F>: the integer network of quantized.hpp (QuantMlp) for inputs and
// outputs in numerics::Fixed<F>, with no float anywhere: for a core without an FPU (the
// Cortex-M3 of issue 13).
//
// QuantMlp's steps 2-3 (the layers) are integer already; its steps 1 and 4 are float: the
// normalisation x_n = (x - offset) * scale, the input quantisation q = round(x_n / s_a), and
// the output's y = acc * c * out_scale + out_offset. Here both ends become integer rescales,
// built once at construction (constexpr: at compile time on the ECU) from the float
// parameters and the SI value of one fixed unit of each input and output (kNm for a torque in
// the model's fixed units, kW for a power: model/fixed_units.hpp):
//
//   input i:  q = clamp(round_shift(raw * m_i - B_i, k_i), -Amax, Amax)
//             m_i 2^-k_i = unit_i 2^-F * scale_i / s_a[0][i]      29-bit m_i (2^28 <= |m_i| < 2^29)
//             B_i = round(offset_i / (unit_i 2^-F) * m_i)         the offset at the product's scale
//             (|raw| < 2^31 and |offset| within the Fixed range: each term < 2^60)
//   output j: raw_y = saturate(round_shift(acc_j * m_j, k_j) + D_j)
//             m_j 2^-k_j = c_j * out_scale_j * 2^F / unit_j       16-bit m_j (|acc| < 2^46)
//             D_j = round(out_offset_j * 2^F / unit_j)
//
// Rounding is the network rule's (round_shift: to nearest, ties away from zero). Against
// QuantMlp fed the same physical values the quantised inputs differ only where the float
// path's own rounding of x_n lands within a multiplier's resolution (2^-29 relative) of a
// half step, and the output by the 16-bit multiplier's 2^-16 relative. Every clamp counts one
// saturation, as in QuantMlp; a Fixed output beyond the raw range saturates and counts in
// numerics::fixed_saturations() too.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/nn/quantized.hpp"
#include "firmware/numerics/fixed.hpp"

namespace busrange::nn {

// A positive real factor as m * 2^-k with m of `bits` bits (2^(bits-1) <= m < 2^bits) and k in
// [0, 62]; m = 0 for a factor too small to hold (below 2^-(62 - bits + 1)). Negative factors
// keep the sign in m. Constexpr: at compile time on the ECU.
struct WideMultiplier {
  std::int64_t multiplier = 0;
  int shift = 0;
};

constexpr WideMultiplier wide_multiplier_of(double factor, int bits) {
  const bool negative = factor < 0.0;
  double a = negative ? -factor : factor;
  if (!(a > 0.0)) return {};  // 0 and NaN
  const double lo = static_cast<double>(std::int64_t{1} << (bits - 1));
  int k = 0;
  while (a < lo && k < 62) {
    a *= 2.0;
    ++k;
  }
  while (a >= 2.0 * lo && k > 0) {  // a factor too large for k = 0 is not representable
    a /= 2.0;
    --k;
  }
  if (a < lo || a >= 2.0 * lo) return {};
  auto m = static_cast<std::int64_t>(a + 0.5);
  if (m == (std::int64_t{1} << bits)) {  // rounded up to the next power of two
    m /= 2;
    --k;
  }
  return {negative ? -m : m, k};
}

// round(v) for a double at construction, ties away from zero.
constexpr std::int64_t round_to_int64(double v) {
  return static_cast<std::int64_t>(v < 0.0 ? v - 0.5 : v + 0.5);
}

template <typename W, typename S, int F>
class FixedQuantMlp {
 public:
  using NetShape = S;
  using Value = numerics::Fixed<F>;
  using Input = std::array<Value, S::kInputs>;
  using Output = std::array<Value, S::kOutputs>;
  using Net = QuantMlp<W, S>;

  static constexpr int kInputBits = 29;   // |raw * m| < 2^60 and |B| < 2^60: the sum < 2^61
  static constexpr int kOutputBits = 16;  // |acc| < 2^46 (int16 weights): the product < 2^62

  // unit_in[i], unit_out[j]: the SI value of one unit of input i and output j as Fixed holds
  // them (1 for an input already in the network's units).
  constexpr FixedQuantMlp(const Net& net, const std::array<double, S::kInputs>& unit_in,
                          const std::array<double, S::kOutputs>& unit_out)
      : net_(net) {
    const auto& p = net.params();
    const auto& n = p.normalisation;
    constexpr double kRaw = 1.0 / static_cast<double>(std::int64_t{1} << F);
    for (std::size_t i = 0; i < S::kInputs; ++i) {
      const double step = unit_in[i] * kRaw;  // the SI value of one raw count
      in_[i].scale = wide_multiplier_of(
          step * static_cast<double>(n.input_scale[i]) * static_cast<double>(p.input_inv_scale[i]), kInputBits);
      const double offset_raw = static_cast<double>(n.input_offset[i]) / step;
      in_[i].offset_ok = offset_raw > -kRawLimit && offset_raw < kRawLimit;
      // The offset at the product's scale: rounded once, after the multiplier (rounding it to a
      // raw count first moved a fine input, the machine efficiency, by up to a fifth of a step).
      in_[i].offset_raw = in_[i].offset_ok ? round_to_int64(offset_raw * static_cast<double>(in_[i].scale.multiplier)) : 0;
    }
    for (std::size_t j = 0; j < S::kOutputs; ++j) {
      const double per_raw = 1.0 / (unit_out[j] * kRaw);  // raw counts per SI unit
      out_[j].scale = wide_multiplier_of(
          static_cast<double>(p.output_scale[j]) * static_cast<double>(n.output_scale[j]) * per_raw, kOutputBits);
      out_[j].offset_raw = round_to_int64(static_cast<double>(n.output_offset[j]) * per_raw);
    }
  }

  // Every rescale representable (a factor that rounds to no multiplier would silence an input).
  constexpr bool valid() const {
    for (const auto& r : in_) {
      if (r.scale.multiplier == 0 || !r.offset_ok) return false;
    }
    for (const auto& r : out_) {
      if (r.scale.multiplier == 0) return false;
    }
    return true;
  }

  // Fixed inputs in, Fixed outputs out; `saturations` counts this call's clamps.
  Output predict(const Input& x, std::uint32_t& saturations) const {
    QuantInput q;
    for (std::size_t i = 0; i < S::kInputs; ++i) q[i] = quantise(x[i], in_[i], saturations);
    const typename Net::AccOutput acc = net_.forward_quantised(q, saturations);
    Output y;
    for (std::size_t j = 0; j < S::kOutputs; ++j) {
      const Rescale& r = out_[j];
      const std::int64_t v = shifted(static_cast<std::int64_t>(acc[j]) * r.scale.multiplier, r.scale.shift) + r.offset_raw;
      y[j] = Value::from_raw(numerics::fixed_detail::saturate(v));
    }
    return y;
  }
  Output predict(const Input& x) const {
    std::uint32_t saturations = 0;
    return predict(x, saturations);
  }

 private:
  using QuantInput = typename Net::QuantInput;
  struct Rescale {
    WideMultiplier scale;
    std::int64_t offset_raw = 0;  // inputs: B_i, at the product's scale; outputs: D_j, in raw counts
    bool offset_ok = true;
  };
  static constexpr double kRawLimit = 2147483648.0;  // 2^31

  static constexpr std::int64_t shifted(std::int64_t p, int k) { return k > 0 ? round_shift(p, k) : p; }

  static Activation quantise(Value x, const Rescale& r, std::uint32_t& saturations) {
    const std::int64_t v = shifted(static_cast<std::int64_t>(x.raw()) * r.scale.multiplier - r.offset_raw, r.scale.shift);
    if (v > kActivationMax) {
      ++saturations;
      return static_cast<Activation>(kActivationMax);
    }
    if (v < -kActivationMax) {
      ++saturations;
      return static_cast<Activation>(-kActivationMax);
    }
    return static_cast<Activation>(v);
  }

  const Net& net_;
  std::array<Rescale, S::kInputs> in_{};
  std::array<Rescale, S::kOutputs> out_{};
};

}  // namespace busrange::nn
