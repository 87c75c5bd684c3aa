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
//   input i:  q = clamp(round(raw * a_i + b_i), -Amax, Amax)          numerics::AffineRescale
//             a_i = unit_i 2^-F * scale_i / s_a[0][i]     (a 29-bit multiplier for the raw int32;
//             b_i = -offset_i / (unit_i 2^-F) * a_i        the offset at the product's scale: one rounding)
//   output j: raw_y = saturate(round_shift(acc_j * m_j, k_j) + D_j)
//             m_j 2^-k_j = c_j * out_scale_j * 2^F / unit_j       16-bit m_j (|acc| < 2^46)
//             D_j = round(out_offset_j * 2^F / unit_j)
//
// Rounding is the network rule's (round_shift: to nearest, ties away from zero). Against the
// rule evaluated in double at the same Fixed inputs, a quantised input differs only where it
// lies within the multiplier's resolution (2^-28 relative) of a half step, and the output by
// the 16-bit multiplier's 2^-16 relative (0.033 W at most over the regen envelope). Against
// QuantMlp at the SI point the Fixed inputs' own rounding (2^-F of a unit) adds more: an input
// step flips at some points (62.8 W at most; test_fixed_quantized.cpp). Every clamp counts one
// saturation, as in QuantMlp; a Fixed output beyond the raw range saturates and counts in
// numerics::fixed_saturations() too.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/nn/quantized.hpp"
#include "firmware/numerics/fixed.hpp"
#include "firmware/numerics/rescale.hpp"

namespace busrange::nn {

template <typename W, typename S, int F>
class FixedQuantMlp {
 public:
  using NetShape = S;
  using Value = numerics::Fixed<F>;
  using Input = std::array<Value, S::kInputs>;
  using Output = std::array<Value, S::kOutputs>;
  using Net = QuantMlp<W, S>;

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
      const double a = step * static_cast<double>(n.input_scale[i]) * static_cast<double>(p.input_inv_scale[i]);
      // q = raw a - offset / step * a. The offset goes in at the product's scale, rounded once
      // (rounded to a raw count first it moved a fine input, the machine efficiency, by up to a
      // fifth of a step).
      in_[i] = numerics::AffineRescale(a, -static_cast<double>(n.input_offset[i]) / step * a, 32);  // a raw int32
    }
    for (std::size_t j = 0; j < S::kOutputs; ++j) {
      const double per_raw = 1.0 / (unit_out[j] * kRaw);  // raw counts per SI unit
      out_[j].scale = numerics::wide_multiplier_of(
          static_cast<double>(p.output_scale[j]) * static_cast<double>(n.output_scale[j]) * per_raw, kOutputBits);
      out_[j].offset_raw = numerics::round_to_int64(static_cast<double>(n.output_offset[j]) * per_raw);
    }
  }

  // Every rescale representable (a factor that rounds to no multiplier would silence an input).
  constexpr bool valid() const {
    for (const auto& r : in_) {
      if (!r.valid()) return false;
    }
    for (const auto& r : out_) {
      if (r.scale.multiplier == 0) return false;
    }
    return true;
  }

  // Fixed inputs in, Fixed outputs out; `saturations` counts this call's clamps.
  Output predict(const Input& x, std::uint32_t& saturations) const {
    QuantInput q;
    for (std::size_t i = 0; i < S::kInputs; ++i) q[i] = clamp_activation(in_[i](x[i].raw()), saturations);
    const typename Net::AccOutput acc = net_.forward_quantised(q, saturations);
    Output y;
    for (std::size_t j = 0; j < S::kOutputs; ++j) {
      const OutputRescale& r = out_[j];
      const std::int64_t v =
          numerics::round_shift_signed(static_cast<std::int64_t>(acc[j]) * r.scale.multiplier, r.scale.shift) +
          r.offset_raw;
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
  // The output's offset is added after the rounding: at the product's scale it could
  // overflow (|acc m| is up to 2^62 already).
  struct OutputRescale {
    numerics::WideMultiplier scale;
    std::int64_t offset_raw = 0;  // D_j, in raw counts
  };

  const Net& net_;
  std::array<numerics::AffineRescale, S::kInputs> in_{};
  std::array<OutputRescale, S::kOutputs> out_{};
};

}  // namespace busrange::nn
