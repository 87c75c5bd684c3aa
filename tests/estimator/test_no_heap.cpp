// No heap at run time: this binary replaces operator new and malloc with counting
// versions and checks that many estimator ticks allocate nothing after initialisation.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "firmware/estimator/estimator.hpp"
#include "tests/estimator/synthetic.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

extern "C" void* __libc_malloc(std::size_t);  // glibc's own, for the interposed malloc
extern "C" void* malloc(std::size_t n) {
  ++g_allocations;
  return __libc_malloc(n);
}
void* operator new(std::size_t n) {
  ++g_allocations;
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace busrange::estimator {
namespace {

TEST(NoHeap, CountingWorks) {
  const long before = g_allocations;
  // Volatile pointers: an optimising build may otherwise elide a new/delete or
  // malloc/free pair whose memory is never used.
  int* volatile p = new int(3);
  delete p;
  void* volatile q = std::malloc(16);
  std::free(q);
  EXPECT_EQ(g_allocations - before, 2);
}

template <typename T>
void run_ticks() {
  EstimatorConfig c;
  c.rest_time_s = 5.0;  // exercise the rest and capacity paths too
  auto* est = new Estimator<T>(kXcelsiorCharge40, c);  // initialisation may allocate
  RouteProfile route;
  route.add({0.0, 10.0, 0.0});
  route.add({5000.0, 10.0, 0.01});
  est->set_route(route);
  test::Driver<T> drv(c);
  test::BusState bus;
  bus[Signal::kRouteDistanceToGo] = 4000.0;
  const long before = g_allocations;
  for (int k = 0; k < 200000; ++k) {
    const bool stopped = (k / 2000) % 2 == 0;
    bus[Signal::kVehicleSpeed] = stopped ? 0.0 : 10.0;
    bus[Signal::kBatteryCurrent] = stopped ? 1.0 : 120.0;
    bus.present[index(Signal::kBatteryCurrent)] = (k / 30000) % 3 != 2;  // exercise fallback
    est->step(drv.inputs(bus), static_cast<T>(test::kDt));
  }
  EXPECT_EQ(g_allocations - before, 0);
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
