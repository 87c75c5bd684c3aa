// The regen network's inference: one call of predict() (normalise, the network,
// de-normalise) in float, int16 and int8 (and the host's double), for the compact and
// the thesis size, on networks busrange-train generates at build time (CMakeLists.txt).
// Counters: MACs per inference, flash of the weight arrays (sizeof, from the generated
// header), RAM (the kernel's stack scratch and the network object), ns per MAC.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <vector>

#include "firmware/nn/mlp.hpp"
#include "firmware/nn/quantized.hpp"
#include "nn/bench_compact.hpp"
#include "nn/bench_thesis.hpp"
#include "firmware/nn/weights/regen_compact_soc.hpp"
#include "tools/train/synthetic.hpp"

namespace {

using namespace busrange;

// 1024 regen operating points of the synthetic map (not the training set's).
const std::vector<std::array<float, 3>>& inputs() {
  static const std::vector<std::array<float, 3>> x = [] {
    const train::Dataset d = train::synthetic_regen_dataset(1024, 99);
    std::vector<std::array<float, 3>> v;
    for (std::size_t k = 0; k < d.size(); ++k) {
      v.push_back({static_cast<float>(d.input(k)[0]), static_cast<float>(d.input(k)[1]),
                   static_cast<float>(d.input(k)[2])});
    }
    return v;
  }();
  return x;
}

// The same points with a SoC (0.50-0.95) for the bundled network (theta + SoC).
const std::vector<std::array<float, 4>>& inputs_with_soc() {
  static const std::vector<std::array<float, 4>> x = [] {
    std::vector<std::array<float, 4>> v;
    std::size_t k = 0;
    for (const auto& t : inputs()) v.push_back({t[0], t[1], t[2], 0.5f + 0.05f * static_cast<float>(k++ % 10)});
    return v;
  }();
  return x;
}

template <std::size_t N>
const std::vector<std::array<float, N>>& inputs_of_width() {
  if constexpr (N == 3) {
    return inputs();
  } else {
    return inputs_with_soc();
  }
}

template <typename Net>
void run(benchmark::State& state, const Net& net, std::size_t macs, std::size_t flash, std::size_t scratch) {
  const auto& x = inputs_of_width<Net::NetShape::kInputs>();
  std::size_t k = 0;
  for (auto _ : state) {
    auto y = net.predict(x[k]);
    benchmark::DoNotOptimize(y);
    k = (k + 1) & 1023u;
  }
  state.counters["MACs"] = static_cast<double>(macs);
  state.counters["flash_B"] = static_cast<double>(flash);
  state.counters["stack_B"] = static_cast<double>(scratch);
  state.counters["object_B"] = static_cast<double>(sizeof(Net));
  state.counters["ns_per_MAC"] = benchmark::Counter(static_cast<double>(macs) * static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

template <typename Gen>
struct Bench {
  using S = typename Gen::NetShape;
  static void float_net(benchmark::State& state) {
    const nn::Mlp<float, S> net(Gen::float_params());
    static_assert(Gen::kFloatBytes == nn::Mlp<float, S>::kParameterBytes, "sizeof the arrays");
    run(state, net, S::kMacs, Gen::kFloatBytes, nn::Mlp<float, S>::kScratchBytes);
  }
  static void int16_net(benchmark::State& state) {
    const nn::QuantMlp<std::int16_t, S> net(Gen::int16_params());
    static_assert(Gen::kInt16Bytes == nn::QuantMlp<std::int16_t, S>::kParameterBytes, "sizeof the arrays");
    run(state, net, S::kMacs, Gen::kInt16Bytes, nn::QuantMlp<std::int16_t, S>::kScratchBytes);
  }
  static void int8_net(benchmark::State& state) {
    const nn::QuantMlp<std::int8_t, S> net(Gen::int8_params());
    static_assert(Gen::kInt8Bytes == nn::QuantMlp<std::int8_t, S>::kParameterBytes, "sizeof the arrays");
    run(state, net, S::kMacs, Gen::kInt8Bytes, nn::QuantMlp<std::int8_t, S>::kScratchBytes);
  }
};

#define BUSRANGE_BENCH_GEN(Name, ns)                                                  \
  struct Name {                                                                       \
    using NetShape = ns::NetShape;                                                    \
    static constexpr std::size_t kFloatBytes = ns::kFloatParameterBytes;              \
    static constexpr std::size_t kInt16Bytes = ns::kInt16ParameterBytes;              \
    static constexpr std::size_t kInt8Bytes = ns::kInt8ParameterBytes;                \
    static const nn::MlpParams<float, NetShape>& float_params() { return ns::kFloat; } \
    static const nn::QuantParams<std::int16_t, NetShape>& int16_params() { return ns::kInt16; } \
    static const nn::QuantParams<std::int8_t, NetShape>& int8_params() { return ns::kInt8; } \
  };
BUSRANGE_BENCH_GEN(Compact, nn::generated::bench_compact)
BUSRANGE_BENCH_GEN(Thesis, nn::generated::bench_thesis)
BUSRANGE_BENCH_GEN(Bundled, nn::generated::regen_compact_soc)
#undef BUSRANGE_BENCH_GEN

void BM_CompactFloat(benchmark::State& s) { Bench<Compact>::float_net(s); }
void BM_CompactInt16(benchmark::State& s) { Bench<Compact>::int16_net(s); }
void BM_CompactInt8(benchmark::State& s) { Bench<Compact>::int8_net(s); }
void BM_ThesisFloat(benchmark::State& s) { Bench<Thesis>::float_net(s); }
void BM_ThesisInt16(benchmark::State& s) { Bench<Thesis>::int16_net(s); }
void BM_ThesisInt8(benchmark::State& s) { Bench<Thesis>::int8_net(s); }
void BM_BundledFloat(benchmark::State& s) { Bench<Bundled>::float_net(s); }
void BM_BundledInt16(benchmark::State& s) { Bench<Bundled>::int16_net(s); }
void BM_BundledInt8(benchmark::State& s) { Bench<Bundled>::int8_net(s); }

}  // namespace

BENCHMARK(BM_CompactFloat);
BENCHMARK(BM_CompactInt16);
BENCHMARK(BM_CompactInt8);
BENCHMARK(BM_ThesisFloat);
BENCHMARK(BM_ThesisInt16);
BENCHMARK(BM_ThesisInt8);
BENCHMARK(BM_BundledFloat);
BENCHMARK(BM_BundledInt16);
BENCHMARK(BM_BundledInt8);
BENCHMARK_MAIN();
