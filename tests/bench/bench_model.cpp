// Model throughput: steps per second in double and float, and a simulated hour.
// Target (issue 2): one hour at 10 ms (360,000 steps) in under 30 ms.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <vector>

#include "firmware/model/bus_model.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "sim/simulate/simulator.hpp"

using namespace busrange;

namespace {

sim::DriveCycle load(const char* file) {
  sim::DriveCycle c;
  std::string error;
  if (sim::load_drive_cycle(std::string(BUSRANGE_DATA_DIR) + "/cycles/" + file, c, error) != Status::kOk) {
    std::fprintf(stderr, "%s\n", error.c_str());
    std::abort();
  }
  return c;
}

// One hour of 10 ms inputs: the Orange County cycle (1909 s) repeated, as the
// estimator would feed them (speed and the acceleration between samples).
template <typename T>
std::vector<model::ModelInputs<T>> one_hour_of_inputs() {
  const sim::DriveCycle c = load("advisor/CYC_OCC.csv");
  std::vector<model::ModelInputs<T>> in(360000);
  for (std::size_t k = 0; k < in.size(); ++k) {
    const double t = std::fmod(static_cast<double>(k) * 0.01, c.duration_s());
    const double v = c.speed_at(t), v_next = c.speed_at(t + 0.01);
    in[k] = {static_cast<T>(v), static_cast<T>((v_next - v) / 0.01), T(0), T(0), T(5000)};
  }
  return in;
}

// The model step plus the Coulomb counter: what the 10 ms task runs for the model.
template <typename T>
void BM_ModelHour(benchmark::State& state) {
  const model::BusModel<T> bus(kXcelsiorCharge40);
  const auto inputs = one_hour_of_inputs<T>();
  for (auto _ : state) {
    numerics::CoulombCounter<T> charge(kXcelsiorCharge40.capacity_As(), 0.9);
    for (const auto& in : inputs) {
      const auto out = bus.step(in, charge.soc());
      charge.add(out.battery_current_A, T(0.01));
    }
    benchmark::DoNotOptimize(charge.counts());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(inputs.size()));
  state.counters["ns_per_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(inputs.size()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK_TEMPLATE(BM_ModelHour, double)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_ModelHour, float)->Unit(benchmark::kMillisecond);

// The whole forward simulation (cycle interpolation, driver, energy accounting), per
// simulated hour of the Orange County cycle.
template <typename T>
void BM_SimulateCycle(benchmark::State& state) {
  const sim::DriveCycle c = load("advisor/CYC_OCC.csv");
  for (auto _ : state) {
    const auto s = sim::simulate<T>(c, kXcelsiorCharge40, sim::SimulationOptions{});
    benchmark::DoNotOptimize(s.terminal_soc);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(c.duration_s() * 100));
  state.counters["per_simulated_hour"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * c.duration_s() / 3600.0,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK_TEMPLATE(BM_SimulateCycle, double)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_SimulateCycle, float)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
