// Time per estimator tick on the host (double and float), with every signal present
// and a route look-ahead running.
#include <benchmark/benchmark.h>

#include "firmware/estimator/estimator.hpp"
#include "tests/unit/firmware/estimator/synthetic.hpp"

namespace busrange::estimator {
namespace {

template <typename T>
void BM_EstimatorTick(benchmark::State& state) {
  Estimator<T> est(kXcelsiorCharge40, EstimatorConfig{});
  RouteProfile route;
  if (route.add({0.0, 10.0, 0.0}) != Status::kOk || route.add({20000.0, 10.0, 0.0}) != Status::kOk ||
      est.set_route(route) != Status::kOk) {
    state.SkipWithError("route refused");
    return;
  }
  test::Driver<T> drv;
  test::BusState bus;
  bus[Signal::kVehicleSpeed] = 10.0;
  bus[Signal::kBatteryCurrent] = 120.0;
  bus[Signal::kRouteDistanceToGo] = 15000.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(est.step(drv.inputs(bus), static_cast<T>(test::kDt)));
  }
}
BENCHMARK_TEMPLATE(BM_EstimatorTick, double);
BENCHMARK_TEMPLATE(BM_EstimatorTick, float);

}  // namespace
}  // namespace busrange::estimator

BENCHMARK_MAIN();
