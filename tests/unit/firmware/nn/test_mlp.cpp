// Mlp (firmware/nn/mlp.hpp) and Shape: the counts per size, the float kernel on a network
// small enough to compute by hand, double against float.
#include "firmware/nn/mlp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "firmware/nn/quantized.hpp"
#include "firmware/nn/regen_shapes.hpp"

namespace busrange::nn {
namespace {

// The MAC count is what a budget is checked against (docs/nn.md).
static_assert(RegenCompactShape::kMacs == 320, "3x16 + 16x16 + 16x1");
static_assert(RegenThesisShape::kMacs == 95400, "3x100 + 100x250 + 250x200 + 200x100 + 100x1");

TEST(Shape, CountsFollowFromTheSizes) {
  using C = RegenCompactShape;
  EXPECT_EQ(C::kLayers, 3u);
  EXPECT_EQ(C::kInputs, 3u);
  EXPECT_EQ(C::kOutputs, 1u);
  EXPECT_EQ(C::kWeights, 320u);
  EXPECT_EQ(C::kBiases, 33u);
  EXPECT_EQ(C::kMaxWidth, 16u);
  EXPECT_EQ(C::kMaxFanIn, 16u);
  using T = RegenThesisShape;
  EXPECT_EQ(T::kLayers, 5u);
  EXPECT_EQ(T::kBiases, 651u);
  EXPECT_EQ(T::kMaxWidth, 250u);
  EXPECT_EQ(T::kMaxFanIn, 250u);
  EXPECT_EQ(T::inputs_of(2), 250u);
  EXPECT_EQ(T::outputs_of(2), 200u);
  // Flash and stack per kernel.
  EXPECT_EQ((Mlp<float, C>::kParameterBytes), 353u * 4u);
  EXPECT_EQ((Mlp<float, C>::kScratchBytes), 2u * 16u * 4u);
  EXPECT_EQ((Mlp<float, T>::kParameterBytes), (95400u + 651u) * 4u);
  EXPECT_EQ(sizeof(UnitRequant), 8u);
  EXPECT_EQ((QuantMlp<std::int8_t, C>::kParameterBytes), 320u + 33u * 4u + 32u * 8u);
  EXPECT_EQ((QuantMlp<std::int16_t, T>::kParameterBytes), 95400u * 2u + 651u * 8u + 650u * 8u);
  EXPECT_EQ((QuantMlp<std::int16_t, T>::kScratchBytes), 2u * 250u * 2u + 8u);
}

using Tiny = Shape<2, 2, 1>;
// x_n = ((3, 6) - (1, 2)) * (0.5, 0.25) = (1, 1)
// u = (0.5 + 1 - 2, -1 + 0.5 + 1) = (-0.5, 0.5); leaky (slope 0.125): (-0.0625, 0.5)
// y_n = 0.25 + 2 (-0.0625) - 3 (0.5) = -1.375; y = -1.375 * 10 - 5 = -18.75
// Every value is a short binary fraction: float and double give it exactly.
template <typename T>
struct TinyNetwork {
  static constexpr T kW0[4] = {T(1), T(-2), T(0.5), T(1)};
  static constexpr T kB0[2] = {T(0.5), T(-1)};
  static constexpr T kW1[2] = {T(2), T(-3)};
  static constexpr T kB1[1] = {T(0.25)};
  static constexpr MlpParams<T, Tiny> kParams{
      {{kW0, kW1}}, {{kB0, kB1}}, T(0.125), {{{T(1), T(2)}}, {{T(0.5), T(0.25)}}, {{T(10)}}, {{T(-5)}}}};
};

TEST(Mlp, TinyNetworkByHandInFloatAndDouble) {
  const Mlp<float, Tiny> f(TinyNetwork<float>::kParams);
  EXPECT_EQ(f.predict({3.0f, 6.0f})[0], -18.75f);
  EXPECT_EQ(f.forward_normalised({1.0f, 1.0f})[0], -1.375f);
  const Mlp<double, Tiny> d(TinyNetwork<double>::kParams);
  EXPECT_EQ(d.predict({3.0, 6.0})[0], -18.75);
  // Both hidden units positive: u = (0.5 + 2 - 0, -1 + 1 + 0) = (2.5, 0) -> leaky 0 stays 0;
  // y_n = 0.25 + 5 - 0 = 5.25.
  EXPECT_EQ(f.forward_normalised({2.0f, 0.0f})[0], 5.25f);
}

TEST(Mlp, NanPropagatesToTheOutput) {
  // The regen block clamps a NaN P_EM to 0 (bus_model.hpp): the network must not hide it.
  const Mlp<float, Tiny> f(TinyNetwork<float>::kParams);
  EXPECT_TRUE(std::isnan(f.predict({std::nanf(""), 6.0f})[0]));
}

TEST(Mlp, FloatFollowsDoubleOnAWideNetwork) {
  using S = Shape<3, 40, 30, 2>;
  static float wf[S::kWeights], bf[S::kBiases];
  static double wd[S::kWeights], bd[S::kBiases];
  std::uint32_t state = 12345u;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;  // LCG: any deterministic numbers will do
    return (static_cast<double>(state >> 8) / 16777216.0 - 0.5) * 0.8;
  };
  for (std::size_t k = 0; k < S::kWeights; ++k) {
    wf[k] = static_cast<float>(next());
    wd[k] = static_cast<double>(wf[k]);
  }
  for (std::size_t k = 0; k < S::kBiases; ++k) {
    bf[k] = static_cast<float>(next());
    bd[k] = static_cast<double>(bf[k]);
  }
  MlpParams<float, S> pf{{{wf, wf + 120, wf + 1320}}, {{bf, bf + 40, bf + 70}}, 0.01f,
                         {{{0.f, 0.f, 0.f}}, {{1.f, 1.f, 1.f}}, {{1.f, 1.f}}, {{0.f, 0.f}}}};
  MlpParams<double, S> pd{{{wd, wd + 120, wd + 1320}}, {{bd, bd + 40, bd + 70}}, double(0.01f),
                          {{{0., 0., 0.}}, {{1., 1., 1.}}, {{1., 1.}}, {{0., 0.}}}};
  const Mlp<float, S> f(pf);
  const Mlp<double, S> d(pd);
  for (int k = 0; k < 100; ++k) {
    const std::array<float, 3> x{static_cast<float>(next() * 5), static_cast<float>(next() * 5),
                                 static_cast<float>(next() * 5)};
    const auto yf = f.predict(x);
    const auto yd = d.predict({double(x[0]), double(x[1]), double(x[2])});
    for (int o = 0; o < 2; ++o) EXPECT_NEAR(double(yf[o]), yd[o], 1e-5 * (1.0 + std::fabs(yd[o])));
  }
}

}  // namespace
}  // namespace busrange::nn
