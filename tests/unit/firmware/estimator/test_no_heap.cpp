// No heap at run time: with allocations counted (tests/support), checks that many estimator ticks allocate nothing after initialisation.
#include <gtest/gtest.h>

#include <cstdlib>

#include "firmware/estimator/estimator.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/unit/firmware/estimator/synthetic.hpp"

namespace busrange::estimator {
namespace {

TEST(NoHeap, CountingWorks) {
  const long before = busrange::testing::allocations();
  // Volatile pointers: an optimising build may otherwise elide a new/delete or
  // malloc/free pair whose memory is never used.
  int* volatile p = new int(3);
  delete p;
  void* volatile q = std::malloc(16);
  std::free(q);
  EXPECT_EQ(busrange::testing::allocations() - before, 2);
}

template <typename T>
void run_ticks() {
  EstimatorConfig c;
  c.rest.time_s = 5.0;  // exercise the rest and capacity paths too
  auto* est = new Estimator<T>(kXcelsiorCharge40, c);  // initialisation may allocate
  RouteProfile route;
  ASSERT_EQ(route.add({0.0, 10.0, 0.0}), Status::kOk);
  ASSERT_EQ(route.add({5000.0, 10.0, 0.01}), Status::kOk);
  ASSERT_EQ(est->set_route(route), Status::kOk);
  test::Driver<T> drv(c);
  test::BusState bus;
  bus[Signal::kRouteDistanceToGo] = 4000.0;
  const long before = busrange::testing::allocations();
  for (int k = 0; k < 200000; ++k) {
    const bool stopped = (k / 2000) % 2 == 0;
    bus[Signal::kVehicleSpeed] = stopped ? 0.0 : 10.0;
    bus[Signal::kBatteryCurrent] = stopped ? 1.0 : 120.0;
    bus.present[index(Signal::kBatteryCurrent)] = (k / 30000) % 3 != 2;  // exercise fallback
    est->step(drv.inputs(bus), static_cast<T>(test::kDt));
  }
  EXPECT_EQ(busrange::testing::allocations() - before, 0);
  EXPECT_TRUE(est->outputs().route_valid);
  delete est;
}

TEST(NoHeap, EstimatorTicksDoubleAllocateNothing) { run_ticks<double>(); }
TEST(NoHeap, EstimatorTicksFloatAllocateNothing) { run_ticks<float>(); }

}  // namespace
}  // namespace busrange::estimator

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
