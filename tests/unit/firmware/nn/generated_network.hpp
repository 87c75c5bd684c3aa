// The synthetic regen network that busrange-train generates at build time (CMakeLists.txt),
// run through the firmware kernels in a translation unit compiled with the core's flags
// and warnings (generated_network.cpp): the generated header is ECU-clean.
#pragma once

#include <array>
#include <cstdint>

namespace busrange::nn::test {

float generated_float(const std::array<float, 3>& x);
float generated_int16(const std::array<float, 3>& x, std::uint32_t& saturations);
float generated_int8(const std::array<float, 3>& x, std::uint32_t& saturations);

}  // namespace busrange::nn::test
