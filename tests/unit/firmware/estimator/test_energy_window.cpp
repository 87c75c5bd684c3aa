// EnergyWindow and Segment: every field is added and taken away, the oldest segment leaves.
#include "firmware/estimator/energy_window.hpp"

#include <gtest/gtest.h>

#include <array>

namespace busrange::estimator {
namespace {

// The fields as an array, in declaration order (written out here, apart from Segment::each).
std::array<std::int64_t, 9> fields(const Segment& s) {
  return {s.distance_um, s.energy_mJ, s.model_energy_mJ, s.regen_mJ, s.model_regen_limit_mJ, s.model_regen_free_mJ,
          s.heater_mJ, s.aux_mJ, s.time_ms};
}

Segment distinct(std::int64_t base) {
  Segment s;
  s.distance_um = base + 1;
  s.energy_mJ = base + 2;
  s.model_energy_mJ = base + 3;
  s.regen_mJ = base + 4;
  s.model_regen_limit_mJ = base + 5;
  s.model_regen_free_mJ = base + 6;
  s.heater_mJ = base + 7;
  s.aux_mJ = base + 8;
  s.time_ms = base + 9;
  return s;
}

TEST(Segment, PlusAndMinusReachEveryField) {
  Segment s = distinct(100);
  s += distinct(1000);
  const auto sum = fields(s);
  for (std::size_t i = 0; i < sum.size(); ++i) EXPECT_EQ(sum[i], 1100 + 2 * static_cast<std::int64_t>(i + 1)) << i;
  s -= distinct(100);
  EXPECT_EQ(fields(s), fields(distinct(1000)));
  s -= distinct(1000);
  EXPECT_EQ(fields(s), fields(Segment{}));
}

// 20 km window: 49 segments of 408.163 m. Ticks of 1 m (and 1 ms, 10 mJ); after 30 km the
// sum holds the 49 closed segments before the open one, and the open one.
TEST(EnergyWindow, TheOldestSegmentLeaves) {
  WindowConfig c;
  c.length_m = 20000.0;
  EnergyWindow w(c);
  const std::int64_t segment_um = static_cast<std::int64_t>(20000.0 / 49.0 * 1e6);  // 408163265
  Segment tick;
  tick.distance_um = 1000000;
  tick.energy_mJ = 10;
  tick.time_ms = 1;
  const int n = 30000;
  for (int k = 0; k < n; ++k) w.add(tick);
  // Segments close on the tick that reaches segment_um: 409 ticks each.
  const int per_segment = static_cast<int>((segment_um + tick.distance_um - 1) / tick.distance_um);
  ASSERT_EQ(per_segment, 409);
  const int closed = n / per_segment;          // 73
  const int open = n - closed * per_segment;   // 157
  const int in_window = 49 * per_segment + open;  // the closed ones still in the ring, and the open one
  EXPECT_EQ(w.sum().distance_um, static_cast<std::int64_t>(in_window) * tick.distance_um);
  EXPECT_EQ(w.sum().energy_mJ, 10 * static_cast<std::int64_t>(in_window));
  EXPECT_EQ(w.sum().time_ms, in_window);
  EXPECT_EQ(w.sum().aux_mJ, 0);
}

// Before the ring has wrapped, the sum is everything added.
TEST(EnergyWindow, SumsEverythingUntilFull) {
  EnergyWindow w(WindowConfig{});
  Segment total;
  for (int k = 0; k < 1000; ++k) {
    const Segment d = distinct(k);
    w.add(d);
    total += d;
  }
  EXPECT_EQ(fields(w.sum()), fields(total));
}

}  // namespace
}  // namespace busrange::estimator
