// Eq. 1-3 against hand-computed values (default bus, empty: M = 13086 kg).
#include "firmware/model/road_load.hpp"
#include "firmware/model/fixed_units.hpp"
#include "firmware/numerics/fixed.hpp"

#include <gtest/gtest.h>

#include <cmath>

using busrange::VehicleParams;
using busrange::model::RoadLoad;

namespace {
const VehicleParams kBus{};
}

TEST(RoadLoad, FlatRoadAtTenMetresPerSecond) {
  const RoadLoad<double> road(kBus);
  // M_eff = 13086 + 0.1 x 13086 = 14394.6 kg
  EXPECT_DOUBLE_EQ(road.effective_mass_kg(), 14394.6);
  const auto f = road.forces(10.0, 0.5, 0.0, 0.0);
  EXPECT_NEAR(f.inertia_N, 7197.3, 1e-9);          // 14394.6 x 0.5
  EXPECT_NEAR(f.aero_N, 307.3525, 1e-9);           // 0.5 x 1.225 x 0.65 x 7.72 = 3.073525; x 10^2
  EXPECT_NEAR(f.rolling_N, 1026.6385752, 1e-6);    // 0.008 x 13086 x 9.80665 = 0.008 x 128329.8219
  EXPECT_DOUBLE_EQ(f.grade_N, 0.0);
  EXPECT_NEAR(f.total(), 8531.2910752, 1e-6);
}

TEST(RoadLoad, GradeUsesCosAndSinOfAtan) {
  const RoadLoad<double> road(kBus);
  const double grade = 0.05;  // 5 %
  const auto f = road.forces(10.0, 0.0, grade, 0.0);
  // Oracle: libm's cos(atan(g)) and sin(atan(g)); the model uses 1/sqrt(1+g^2).
  const double weight = 13086.0 * 9.80665;
  EXPECT_NEAR(f.rolling_N, 0.008 * weight * std::cos(std::atan(grade)), 1e-9);  // 1025.35768
  EXPECT_NEAR(f.grade_N, weight * std::sin(std::atan(grade)), 1e-9);            // 6408.48549
  const auto down = road.forces(10.0, 0.0, -grade, 0.0);
  EXPECT_NEAR(down.grade_N, -f.grade_N, 1e-9);
}

TEST(RoadLoad, WindChangesTheEffectiveSpeed) {
  const RoadLoad<double> road(kBus);
  // Headwind 5 m/s (V_wind = -5): V_eff = 15, 3.073525 x 225 = 691.543125 N
  EXPECT_NEAR(road.forces(10.0, 0.0, 0.0, -5.0).aero_N, 691.543125, 1e-9);
  // Tailwind 15 m/s at 10 m/s: V_eff = -5, the air pushes: -3.073525 x 25 = -76.838125 N
  EXPECT_NEAR(road.forces(10.0, 0.0, 0.0, 15.0).aero_N, -76.838125, 1e-9);
}

TEST(RoadLoad, NoRollingResistanceAtRest) {
  const RoadLoad<double> road(kBus);
  EXPECT_DOUBLE_EQ(road.forces(0.0, 0.0, 0.0, 0.0).rolling_N, 0.0);
}

TEST(RoadLoad, PayloadAddsToMassButNotToRotatingMass) {
  VehicleParams loaded = kBus;
  loaded.payload_kg = 5727.0;  // fully loaded: 18813 kg
  const RoadLoad<double> road(loaded);
  // M_eff = 18813 + 1308.6 (rotating mass stays 0.1 x curb) = 20121.6
  EXPECT_NEAR(road.effective_mass_kg(), 20121.6, 1e-9);
}

// Fixed point's cos(atan g) takes no root and no division (Newton from a series): within two
// raw steps of 1 / sqrt(1 + g^2) over every grade a route can hold (|g| < 1).
TEST(RoadLoad, FixedInverseRootIsWithinTwoStepsForEveryGrade) {
  using Q = busrange::numerics::Fixed<18>;
  int worst = 0;
  for (int i = -999; i <= 999; ++i) {
    const double g = i / 1000.0;
    const Q x = Q(g) * Q(g);
    const double exact = 1.0 / std::sqrt(1.0 + x.to_double());
    const int error = std::abs(RoadLoad<Q>::inverse_root_1p(x).raw() - Q(exact).raw());
    worst = error > worst ? error : worst;
  }
  EXPECT_LE(worst, 2);
  const VehicleParams fu = busrange::model::in_fixed_units(kBus);
  const auto f = RoadLoad<Q>(fu).forces(Q(10.0), Q(0.0), Q(0.05), Q(0.0));
  const auto d = RoadLoad<double>(fu).forces(10.0, 0.0, 0.05, 0.0);
  EXPECT_NEAR(f.grade_N.to_double(), d.grade_N, 1e-4 * std::abs(d.grade_N));
  EXPECT_NEAR(f.rolling_N.to_double(), d.rolling_N, 1e-4 * std::abs(d.rolling_N));
}

// Beyond a 100 % grade (no route holds one) fixed point takes the root and the division.
TEST(RoadLoad, FixedCosOfSteepGradesIsTheRootsAndDivisions) {
  using Q = busrange::numerics::Fixed<18>;
  const VehicleParams fu = busrange::model::in_fixed_units(kBus);
  for (const double g : {1.2, 1.5, 3.0, -2.0}) {
    const auto f = RoadLoad<Q>(fu).forces(Q(10.0), Q(0.0), Q(g), Q(0.0));
    const auto d = RoadLoad<double>(fu).forces(10.0, 0.0, g, 0.0);
    EXPECT_NEAR(f.grade_N.to_double(), d.grade_N, 1e-4 * std::abs(d.grade_N)) << g;
  }
}
