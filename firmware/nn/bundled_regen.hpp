// The bundled bus's regen network (PIML), built into every program: the compact network
// over theta + SoC (4-16-16-1; docs/nn.md says why not battery temperature), trained by
// tools/train-regen.sh on the virtual bus's default plant (data/nn/training.txt says on
// what). The same weights are in data/nn/regen_compact_soc.brnn for --weights; a
// test checks that the two give the same outputs bit for bit.
#pragma once

#include <cstdint>

#include "firmware/nn/mlp.hpp"
#include "firmware/nn/quantized.hpp"
#include "firmware/nn/weights/regen_compact_soc.hpp"

namespace busrange::nn {

namespace bundled = generated::regen_compact_soc;
using BundledRegenShape = bundled::NetShape;

inline constexpr Mlp<float, BundledRegenShape> kBundledRegenFloat{bundled::kFloat};
inline constexpr QuantMlp<std::int16_t, BundledRegenShape> kBundledRegenInt16{bundled::kInt16};
inline constexpr QuantMlp<std::int8_t, BundledRegenShape> kBundledRegenInt8{bundled::kInt8};

}  // namespace busrange::nn
