// Read and decode a candump log of the bus: hal::CandumpReader + the generated dispatcher.
// Target (issue 3): at least 5 M frames/s, and 50x python-can + canmatrix on the same log
// (tools/bench-log-decode.sh runs both). The log is made by `busrange log synth`'s
// generator in the build folder: --frames=N (default 1 M), --log=PATH.
#include <benchmark/benchmark.h>

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "dbc/busrange_dbc_bus.hpp"
#include "hal/log/candump_reader.hpp"
#include "tools/busrange/log/log_synth.hpp"

using namespace busrange;
namespace bus = busrange::dbc::bus;

namespace {

std::string g_log;
std::uint64_t g_frames = 1'000'000;

// Touches one decoded value per message so the decode cannot be optimised away.
struct SumHandler {
  double sum = 0;
  std::uint64_t invalid = 0;
  void operator()(const bus::BMS_BattCurrent& m, const bus::BMS_BattCurrent::Validity& v) {
    sum += m.BattCurrent_A;
    invalid += v.BattCurrent_A != dbc::Validity::kValid;
  }
  template <typename M, typename V>
  void operator()(const M& m, const V&) {
    benchmark::DoNotOptimize(m);
  }
};

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "bench_log_decode: %s\n", what);
    std::exit(1);
  }
}

// Reader only: where the time goes when decode is added.
void BM_ReadLog(benchmark::State& state) {
  std::uint64_t frames = 0;
  for (auto _ : state) {
    hal::CandumpReader reader;
    check(reader.open(g_log) == Status::kOk, "cannot open the log");
    hal::CanFrame frame;
    while (reader.next(frame) == Status::kOk) benchmark::DoNotOptimize(frame.data[0]);
    frames = reader.counters().frames;
    check(frames == g_frames && reader.counters().malformed == 0, "log does not hold the frames asked for");
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames));
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_ReadDecodeLog(benchmark::State& state) {
  std::uint64_t frames = 0;
  for (auto _ : state) {
    hal::CandumpReader reader;
    check(reader.open(g_log) == Status::kOk, "cannot open the log");
    hal::CanFrame frame;
    SumHandler handler;
    std::uint64_t decoded = 0;
    while (reader.next(frame) == Status::kOk) {
      decoded += bus::dispatch(frame.id, frame.extended, frame.data.data(), frame.length, handler) == Status::kOk;
    }
    frames = reader.counters().frames;
    check(decoded == g_frames && handler.invalid == 0, "not every frame decoded");
    benchmark::DoNotOptimize(handler.sum);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames));
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(frames) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_ReadLog)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadDecodeLog)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--frames=", 9) == 0) {
      g_frames = std::strtoull(argv[i] + 9, nullptr, 10);
    } else if (std::strncmp(argv[i], "--log=", 6) == 0) {
      g_log = argv[i] + 6;
    } else {
      std::fprintf(stderr, "usage: bench_log_decode [benchmark flags] [--frames=N] [--log=PATH]\n");
      return 2;
    }
  }
  if (g_log.empty()) g_log = std::string(BUSRANGE_BENCH_DIR) + "/bench_log_" + std::to_string(g_frames) + ".log";
  struct stat st;
  if (stat(g_log.c_str(), &st) != 0) {
    logtool::SynthOptions options;
    options.frames = g_frames;
    std::string error;
    check(logtool::write_synth_log(g_log, options, error) == Status::kOk, error.c_str());
  }
  std::fprintf(stderr, "log: %s (%llu frames)\n", g_log.c_str(), static_cast<unsigned long long>(g_frames));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
