// Benchmarks of the 10 ms task (Google Benchmark):
//   BM_AppTick          one EcuApp tick on a loopback wire with the inputs of a tick
//                       flowing in (4 frames of 10 ms, speed/body every 10th tick,
//                       temperature/route every 100th) and the Est_* frames drained
//   BM_ReplayFile       busrange-ecu's replay loop: ReplayCanBus over the gzip log
//                       (read, parse, deliver) + EcuApp, the whole log per iteration
//   BM_ReplayMemory     the same log held in memory: the app alone
// The log: `busrange vbus drive --cycle CYC_OCC --laps 2 --mode drive` (4418 s), written
// into the build folder by the bench_replay_log target (not committed).
#include <benchmark/benchmark.h>

#include <string>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/app/ecu_app.hpp"
#include "hal/loopback/loopback_can_bus.hpp"
#include "hal/replay/replay_can_bus.hpp"
#include "tests/support/bus_frames.hpp"
#include "tests/system/replay/replay_harness.hpp"

namespace {

using namespace busrange;
namespace bus = dbc::bus;
const std::string kLog = BUSRANGE_BENCH_LOG;

// The loopback queue is sized for a tick's frames: a refused frame would show in the outputs.
template <typename M>
void send(hal::CanBus& b, const M& m) {
  static_cast<void>(testing::send(b, m));
}

void BM_AppTick(benchmark::State& state) {
  hal::LoopbackCanBus<512> ecu_side, node_side;
  ecu_side.connect_to(node_side);
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  app::EcuApp app(kXcelsiorCharge40, ecu_side, nv);
  std::int64_t now = 1'700'000'000'000'000;
  static_cast<void>(app.power_up(now));  // an empty NV store: kNotFound, a first start
  long k = 0;
  for (auto _ : state) {
    bus::BMS_BattCurrent c{};
    c.BattCurrent_A = (k / 3000) % 2 ? 150.0f : 5.0f;
    send(node_side, c);
    bus::TractionInverter_Current m{};
    m.MotorInverterCurrent_A = c.BattCurrent_A - 8.0f;
    send(node_side, m);
    bus::AuxInverter_Current a{};
    a.AuxInverterCurrent_A = 8.0f;
    send(node_side, a);
    bus::DcDc_Voltage v{};
    v.DcDcVoltage_V = 600.0f;
    send(node_side, v);
    if (k % 10 == 0) {
      bus::VehicleSpeed s{};
      s.VehicleSpeed_kph = (k / 3000) % 2 ? 30.0f : 0.0f;
      send(node_side, s);
      bus::Body_Status b{};
      b.KeyState = 2;
      send(node_side, b);
    }
    if (k % 100 == 0) {
      bus::BMS_Temperature t{};
      t.BattTemp_degC = t.BattTempMin_degC = t.BattTempMax_degC = 25.0f;
      send(node_side, t);
      bus::Route_Command r{};
      r.RouteId = 42;
      r.RouteDistanceToGo_km = 10.0f;
      send(node_side, r);
    }
    benchmark::DoNotOptimize(app.tick(now));  // a loopback bus never ends: always kOk
    hal::CanFrame f;
    while (node_side.try_receive(f) == Status::kOk) benchmark::DoNotOptimize(f);
    now += app::kTickPeriod_us;
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AppTick);

void report(benchmark::State& state, double virtual_s, std::uint64_t frames) {
  state.counters["log_s"] = virtual_s;
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["x_realtime"] =
      benchmark::Counter(virtual_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_ReplayFile(benchmark::State& state) {
  double virtual_s = 0;
  std::uint64_t frames = 0;
  for (auto _ : state) {
    hal::ReplayCanBus replay;
    if (replay.open(kLog) != Status::kOk) {
      state.SkipWithError(("cannot open " + kLog).c_str());
      return;
    }
    hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
    app::EcuApp app(kXcelsiorCharge40, replay, nv);
    const std::int64_t t0 = replay.clock().now_us();
    std::int64_t t = t0;
    static_cast<void>(app.power_up(t));  // an empty NV store: kNotFound, a first start
    for (;;) {
      replay.advance_to(t);
      if (app.tick(t) == Status::kEndOfStream) break;
      t += app::kTickPeriod_us;
    }
    virtual_s = static_cast<double>(t - t0) * 1e-6;
    frames = app.counters().frames_received;
  }
  report(state, virtual_s, frames);
}
BENCHMARK(BM_ReplayFile)->Unit(benchmark::kMillisecond);

void BM_ReplayMemory(benchmark::State& state) {
  static const replaytest::Log log = replaytest::load_log(kLog);
  if (log.frames.empty()) {
    state.SkipWithError(("cannot open " + kLog).c_str());
    return;
  }
  double virtual_s = 0;
  for (auto _ : state) {
    replaytest::VectorBus can(log.frames);
    can.keep_sent = false;
    hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
    app::EcuApp app(kXcelsiorCharge40, can, nv);
    std::int64_t t = log.t0_us;
    can.set_now(t);
    static_cast<void>(app.power_up(t));  // an empty NV store: kNotFound, a first start
    for (;;) {
      can.set_now(t);
      if (app.tick(t) == Status::kEndOfStream) break;
      t += app::kTickPeriod_us;
    }
    virtual_s = log.rel_s(t);
  }
  report(state, virtual_s, log.frames.size());
}
BENCHMARK(BM_ReplayMemory)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
