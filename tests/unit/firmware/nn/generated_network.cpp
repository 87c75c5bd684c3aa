#include "tests/unit/firmware/nn/generated_network.hpp"

#include "firmware/nn/mlp.hpp"
#include "firmware/nn/quantized.hpp"
#include "nn/regen_synthetic.hpp"

namespace busrange::nn::test {

namespace gen = busrange::nn::generated::regen_synthetic;
static_assert(valid(gen::kInt8) && valid(gen::kInt16), "the generated integers follow the rule");

float generated_float(const std::array<float, 3>& x) { return Mlp<float, gen::NetShape>(gen::kFloat).predict(x)[0]; }
float generated_int16(const std::array<float, 3>& x, std::uint32_t& saturations) {
  return QuantMlp<std::int16_t, gen::NetShape>(gen::kInt16).predict(x, saturations)[0];
}
float generated_int8(const std::array<float, 3>& x, std::uint32_t& saturations) {
  return QuantMlp<std::int8_t, gen::NetShape>(gen::kInt8).predict(x, saturations)[0];
}

}  // namespace busrange::nn::test
