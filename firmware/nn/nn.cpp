// Instantiates every kernel for the network sizes the project builds, so that the
// host and the ECU build compile every line of mlp.hpp and quantized.hpp under the
// core's warnings.
#include <cstdint>

#include "firmware/nn/bundled_regen.hpp"
#include "firmware/nn/mlp.hpp"
#include "firmware/nn/quantized.hpp"
#include "firmware/nn/regen_shapes.hpp"

namespace busrange::nn {

template class Mlp<float, RegenCompactShape>;
template class Mlp<double, RegenCompactShape>;
template class QuantMlp<std::int8_t, RegenCompactShape>;
template class QuantMlp<std::int16_t, RegenCompactShape>;

template class Mlp<float, RegenThesisShape>;
template class Mlp<double, RegenThesisShape>;
template class QuantMlp<std::int8_t, RegenThesisShape>;
template class QuantMlp<std::int16_t, RegenThesisShape>;

template class Mlp<float, RegenCompactExtendedShape>;
template class Mlp<double, RegenCompactExtendedShape>;
template class QuantMlp<std::int8_t, RegenCompactExtendedShape>;
template class QuantMlp<std::int16_t, RegenCompactExtendedShape>;
template class Mlp<float, RegenCompactSocShape>;
template class Mlp<double, RegenCompactSocShape>;
template class QuantMlp<std::int8_t, RegenCompactSocShape>;
template class QuantMlp<std::int16_t, RegenCompactSocShape>;
template class Mlp<float, RegenThesisExtendedShape>;
template class Mlp<double, RegenThesisExtendedShape>;
template class QuantMlp<std::int8_t, RegenThesisExtendedShape>;
template class QuantMlp<std::int16_t, RegenThesisExtendedShape>;

// The bundled network's integers are within the rule (checked at compile time).
static_assert(valid(bundled::kInt16) && valid(bundled::kInt8), "the bundled network's quantised weights");

static_assert(RegenCompactShape::kMacs == 3 * 16 + 16 * 16 + 16 * 1, "compact MAC count");
static_assert(RegenThesisShape::kMacs == 3 * 100 + 100 * 250 + 250 * 200 + 200 * 100 + 100 * 1, "thesis MAC count");

}  // namespace busrange::nn
