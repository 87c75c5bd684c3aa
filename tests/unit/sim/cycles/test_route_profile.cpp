// route_from_cycle: a cycle as the estimator's route profile, checked by hand.
#include <gtest/gtest.h>

#include "sim/cycles/route_profile.hpp"

namespace busrange::sim {
namespace {

using estimator::RouteProfile;

// 0-10 s: stop; 10-20 s: 0 -> 10 m/s; 20-60 s: 10 m/s; 60-70 s: 10 -> 0 m/s; grade 0.02 then 0.
// Distance: 50 + 400 + 50 = 500 m.
DriveCycle square_cycle() {
  return DriveCycle("square", {{0, 0, 0.02}, {10, 0, 0.02}, {20, 10, 0.02}, {60, 10, 0}, {70, 0, 0}});
}

TEST(RouteFromCycle, PointsEvery50mWithTheMovingMeanSpeed) {
  RouteProfile r;
  ASSERT_EQ(route_from_cycle(square_cycle(), 1, r), Status::kOk);
  // 500 m at 50 m spacing: points at 0, 50, ..., 450 and the end at 500.
  ASSERT_EQ(r.size, 11u);
  EXPECT_DOUBLE_EQ(r.points[0].distance_m, 0.0);
  EXPECT_DOUBLE_EQ(r.points[9].distance_m, 450.0);
  EXPECT_NEAR(r.points[10].distance_m, 500.0, 0.01);
  // The first 50 m are the acceleration 0 -> 10 m/s over 10 s: mean moving speed 5 m/s (the
  // 10 s stop before it is dwell, not distance). The second step is at 10 m/s. Within 0.15 m/s:
  // the 100 ms integration steps are binned whole, and below 0.1 m/s is a stop.
  EXPECT_NEAR(r.points[0].speed_m_s, 5.0, 0.15);
  EXPECT_NEAR(r.points[1].speed_m_s, 10.0, 1e-6);
  // The last 50 m: the deceleration 10 -> 0, 5 m/s again.
  EXPECT_NEAR(r.points[9].speed_m_s, 5.0, 0.15);
  EXPECT_DOUBLE_EQ(r.points[0].grade, 0.02);
  EXPECT_DOUBLE_EQ(r.points[9].grade, 0.0);
}

TEST(RouteFromCycle, LapsRepeatAndALongRouteFitsTheProfile) {
  RouteProfile one, many;
  ASSERT_EQ(route_from_cycle(square_cycle(), 1, one), Status::kOk);
  ASSERT_EQ(route_from_cycle(square_cycle(), 40, many), Status::kOk);  // 20 km: > 127 steps of 50 m
  EXPECT_EQ(many.size, estimator::kRouteCapacity);
  EXPECT_NEAR(many.length_m(), 40 * one.length_m(), 0.5);
  for (std::size_t i = 1; i < many.size; ++i) EXPECT_GT(many.points[i].distance_m, many.points[i - 1].distance_m);
}

TEST(RouteFromCycle, NoLapsOrNoDistanceIsRefused) {
  RouteProfile r;
  EXPECT_EQ(route_from_cycle(square_cycle(), 0, r), Status::kInvalidArgument);
  EXPECT_EQ(route_from_cycle(DriveCycle("still", {{0, 0, 0}, {100, 0, 0}}), 1, r), Status::kInvalidArgument);
  EXPECT_EQ(r.size, 0u);
}

}  // namespace
}  // namespace busrange::sim
