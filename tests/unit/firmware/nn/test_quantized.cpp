// The integer kernels (firmware/nn/quantized.hpp) on cases small enough to compute by hand:
// rounding (ties away from zero, on both signs), saturation and its count, the leaky
// slope as the negative multiplier, input quantisation. A change to the rounding rule
// fails here.
#include "firmware/nn/quantized.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace busrange::nn {
namespace {

TEST(RoundShift, RoundsToNearestTiesAwayFromZero) {
  EXPECT_EQ(round_shift(5, 1), 3);    // 2.5
  EXPECT_EQ(round_shift(-5, 1), -3);  // -2.5
  EXPECT_EQ(round_shift(3, 1), 2);    // 1.5
  EXPECT_EQ(round_shift(-3, 1), -2);  // -1.5
  EXPECT_EQ(round_shift(1, 1), 1);    // 0.5
  EXPECT_EQ(round_shift(-1, 1), -1);  // -0.5
  EXPECT_EQ(round_shift(5, 2), 1);    // 1.25
  EXPECT_EQ(round_shift(7, 2), 2);    // 1.75
  EXPECT_EQ(round_shift(-7, 2), -2);  // -1.75
  EXPECT_EQ(round_shift(-5, 2), -1);  // -1.25
  EXPECT_EQ(round_shift(0, 62), 0);
  // The largest |p| the rule allows (< 2^62) and the largest shift.
  const std::int64_t big = (std::int64_t{1} << 62) - 1;
  EXPECT_EQ(round_shift(big, 62), 1);   // just below 1: rounds to 1
  EXPECT_EQ(round_shift(-big, 62), -1);
  EXPECT_EQ(round_shift(std::int64_t{3} << 60, 61), 2);  // 1.5
}

TEST(QuantiseInput, RoundsExactlyAndCountsSaturations) {
  std::uint32_t sat = 0;
  EXPECT_EQ(quantise_input(0.5f, 1.0f, sat), 1);
  EXPECT_EQ(quantise_input(-0.5f, 1.0f, sat), -1);
  EXPECT_EQ(quantise_input(2.5f, 1.0f, sat), 3);
  EXPECT_EQ(quantise_input(-2.5f, 1.0f, sat), -3);
  EXPECT_EQ(quantise_input(0.49999997f, 1.0f, sat), 0);  // float(0.49999997 + 0.5) would be 1
  EXPECT_EQ(quantise_input(1.4999999f, 1.0f, sat), 1);
  EXPECT_EQ(quantise_input(0.25f, 10.0f, sat), 3);  // 2.5
  EXPECT_EQ(quantise_input(32767.25f, 1.0f, sat), 32767);
  EXPECT_EQ(sat, 0u);
  EXPECT_EQ(quantise_input(32767.5f, 1.0f, sat), 32767);  // would round to 32768
  EXPECT_EQ(quantise_input(-1e9f, 1.0f, sat), -32767);
  EXPECT_EQ(quantise_input(std::nanf(""), 1.0f, sat), 0);
  EXPECT_EQ(quantise_input(INFINITY, 1.0f, sat), 32767);
  EXPECT_EQ(sat, 4u);
}

// Shape<2, 2, 1> in int16. Layer 0: W = [[100, -200], [300, 50]], b = [1000, -500]; both
// units requantise by 0.375 = 49152 / 2^17 (acc >= 0) or 1/32 = 32768 / 2^20 (acc < 0:
// the leaky slope 1/12 folded in). Layer 1: W = [[7, -3]], b = [11].
using Tiny = Shape<2, 2, 1>;
constexpr std::int16_t kW0[4] = {100, -200, 300, 50};
constexpr std::int64_t kB0[2] = {1000, -500};
constexpr UnitRequant kR0[2] = {{{49152, 17}, {32768, 20}}, {{49152, 17}, {32768, 20}}};
constexpr std::int16_t kW1[2] = {7, -3};
constexpr std::int64_t kB1[1] = {11};
// x_n = (x - (1, -2)) * (0.5, 2); q = x_n * (4, 2.5); y = y_n * 2 + 100.
constexpr QuantParams<std::int16_t, Tiny> kTiny16{
    {{kW0, kW1}}, {{kB0, kB1}}, {{kR0}}, {{4.0f, 2.5f}}, {{0.25f}},
    {{{1.0f, -2.0f}}, {{0.5f, 2.0f}}, {{2.0f}}, {{100.0f}}}};
static_assert(valid(kTiny16), "the hand-made network follows the rule");

TEST(QuantMlpInt16, HandComputedTiesOnBothSigns) {
  const QuantMlp<std::int16_t, Tiny> net(kTiny16);
  std::uint32_t sat = 0;
  // unit 0: 1000 + 100*10 - 200*20 = -2000 < 0: -2000 * 32768 / 2^20 = -62.5 -> -63
  // unit 1: -500 + 300*10 + 50*20 = 3500: 3500 * 49152 / 2^17 = 1312.5 -> 1313
  // out: 11 + 7*(-63) - 3*1313 = -4369
  // (round half up gives -62, truncation -62 and 1312, half to even -62 and 1312.)
  EXPECT_EQ(net.forward_quantised({10, 20}, sat)[0], -4369);
  EXPECT_EQ(sat, 0u);
  // The float edges: x = (6, 2) -> x_n = (2.5, 8) -> q = (10, 20); y_n = -4369 * 0.25 =
  // -1092.25; y = -1092.25 * 2 + 100 = -2084.5 (all exact in float).
  EXPECT_EQ(net.quantise({2.5f, 8.0f}, sat), (std::array<Activation, 2>{10, 20}));
  EXPECT_EQ(net.predict({6.0f, 2.0f}, sat)[0], -2084.5f);
  EXPECT_EQ(sat, 0u);
}

TEST(QuantMlpInt16, SaturatesAndCounts) {
  const QuantMlp<std::int16_t, Tiny> net(kTiny16);
  std::uint32_t sat = 0;
  // unit 0: 1000 - 100*32767 = -3275700 -> /32 = -102365.6 -> -32767 (saturated)
  // unit 1: -500 + 350*32767 = 11467950 -> *0.375 = 4300481.25 -> 32767 (saturated)
  // out: 11 + 7*(-32767) - 3*32767 = -327659
  EXPECT_EQ(net.forward_quantised({32767, 32767}, sat)[0], -327659);
  EXPECT_EQ(sat, 2u);
  // An input beyond the range saturates at quantisation too: x_n = 10000 -> v = 40000.
  sat = 0;
  const auto q = net.quantise({10000.0f, 0.0f}, sat);
  EXPECT_EQ(q[0], 32767);
  EXPECT_EQ(sat, 1u);
}

TEST(QuantMlpInt16, ZeroAndNegativeAccumulators) {
  // unit 0: 1000 + 100*(-10) - 200*0 = 0 -> 0 (either multiplier gives 0);
  // unit 1: -500 + 300*(-10) + 0 = -3500 -> -3500 / 32 = -109.375 -> -109;
  // out: 11 + 0 - 3*(-109) = 338
  const QuantMlp<std::int16_t, Tiny> net(kTiny16);
  std::uint32_t sat = 0;
  EXPECT_EQ(net.forward_quantised({-10, 0}, sat)[0], 338);
  EXPECT_EQ(sat, 0u);
}

// The same shape with int8 weights (16-bit activations, int32 accumulators); both units
// requantise by 0.5 = 32768 / 2^16 or 1/16 = 32768 / 2^19.
constexpr std::int8_t kW0q8[4] = {100, -50, 20, 10};
constexpr std::int32_t kB0q8[2] = {63, -3};
constexpr UnitRequant kR0q8[2] = {{{32768, 16}, {32768, 19}}, {{32768, 16}, {32768, 19}}};
constexpr std::int8_t kW1q8[2] = {3, -2};
constexpr std::int32_t kB1q8[1] = {5};
constexpr QuantParams<std::int8_t, Tiny> kTiny8{
    {{kW0q8, kW1q8}}, {{kB0q8, kB1q8}}, {{kR0q8}}, {{1.0f, 1.0f}}, {{1.0f}},
    {{{0.0f, 0.0f}}, {{1.0f, 1.0f}}, {{1.0f}}, {{0.0f}}}};
static_assert(valid(kTiny8), "the hand-made network follows the rule");

TEST(QuantMlpInt8, HandComputed) {
  const QuantMlp<std::int8_t, Tiny> net(kTiny8);
  std::uint32_t sat = 0;
  // 63 + 200 - 150 = 113 -> 56.5 -> 57; -3 + 40 + 30 = 67 -> 33.5 -> 34; 5 + 171 - 68 = 108
  EXPECT_EQ(net.forward_quantised({2, 3}, sat)[0], 108);
  // 63 - 200 - 150 = -287 -> -17.9375 -> -18; -3 - 40 + 30 = -13 -> -0.8125 -> -1;
  // 5 - 54 + 2 = -47
  EXPECT_EQ(net.forward_quantised({-2, 3}, sat)[0], -47);
  EXPECT_EQ(sat, 0u);
  // 63 + 150*32767 -> 32767 (sat); -3 + 10*32767 = 327667 -> 163833.5 -> 32767 (sat);
  // 5 + 3*32767 - 2*32767 = 32772
  EXPECT_EQ(net.forward_quantised({32767, -32767}, sat)[0], 32772);
  EXPECT_EQ(sat, 2u);
  EXPECT_EQ(net.predict({2.0f, 3.0f})[0], 108.0f);
}

constexpr std::int8_t kBadW[4] = {-128, 0, 0, 0};
constexpr QuantParams<std::int8_t, Tiny> kBad{
    {{kBadW, kW1q8}}, {{kB0q8, kB1q8}}, {{kR0q8}}, {{1.0f, 1.0f}}, {{1.0f}},
    {{{0.0f, 0.0f}}, {{1.0f, 1.0f}}, {{1.0f}}, {{0.0f}}}};
constexpr std::int32_t kBigB[2] = {QuantTraits<std::int8_t>::kBiasLimit + 1, 0};
constexpr QuantParams<std::int8_t, Tiny> kBig{
    {{kW0q8, kW1q8}}, {{kBigB, kB1q8}}, {{kR0q8}}, {{1.0f, 1.0f}}, {{1.0f}},
    {{{0.0f, 0.0f}}, {{1.0f, 1.0f}}, {{1.0f}}, {{0.0f}}}};

TEST(Valid, RejectsOutOfRuleValues) {
  EXPECT_TRUE(valid(Multiplier{0, 1}));
  EXPECT_TRUE(valid(Multiplier{32768, 62}));
  EXPECT_FALSE(valid(Multiplier{32767, 20}));  // below 2^15 and not 0
  EXPECT_FALSE(valid(Multiplier{40000, 0}));
  EXPECT_FALSE(valid(Multiplier{40000, 63}));
  static_assert(!valid(kBad), "-128 is outside the symmetric range");
  static_assert(!valid(kBig), "a bias beyond the accumulator bound");
  EXPECT_TRUE(valid(kTiny8));
}

}  // namespace
}  // namespace busrange::nn
