// The bundled regen network (PIML) for the bus model in fixed point: its int16 kernel with the
// integer input and output rescales of nn::FixedQuantMlp, its inputs and output in the model's
// fixed units (fixed_units.hpp: the torque in kNm, P_EM in kW). Built at compile time: the M3
// image holds the rescales in flash and runs no float.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/model/fixed_units.hpp"
#include "firmware/model/regen_block.hpp"
#include "firmware/nn/bundled_regen.hpp"
#include "firmware/nn/fixed_quantized.hpp"
#include "firmware/nn/regen_shapes.hpp"

namespace busrange::model {

using FixedRegenNetwork = nn::FixedQuantMlp<std::int16_t, nn::BundledRegenShape, ModelFixed::kFractionBits>;

// The SI value of one fixed unit of each regen input, in the network's input order.
constexpr std::array<double, nn::BundledRegenShape::kInputs> fixed_regen_input_units() {
  std::array<double, nn::BundledRegenShape::kInputs> u{};
  for (double& x : u) x = 1.0;  // rad/s, fractions, degC: the same in both unit systems
  u[nn::kRegenTorque] = FixedUnits::kTorque_Nm;
  return u;
}

inline constexpr FixedRegenNetwork kBundledRegenFixed{nn::kBundledRegenInt16, fixed_regen_input_units(),
                                                      {FixedUnits::kPower_W}};
static_assert(kBundledRegenFixed.valid(), "every rescale of the bundled network is representable in Q14.18");

// The regen block of the fixed model with the bundled network (`fu`: the vehicle in fixed units).
constexpr RegenBlock<ModelFixed> fixed_piml_regen(const VehicleParams& fu) {
  return RegenBlock<ModelFixed>(fu, regen_network_ref<ModelFixed>(kBundledRegenFixed));
}

}  // namespace busrange::model
