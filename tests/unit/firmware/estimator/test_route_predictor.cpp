// RoutePredictor on its own (issue 11's block ahead): the pass over the active route's rest and
// the block's later routes, laps of a loop route, the road behind against the energy window,
// and a new route dropping the old prediction. Oracles: the same road as one profile, and the
// model's constant-speed power by hand.
#include "firmware/estimator/route_predictor.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {
namespace {

using Bus = model::BusModel<double, model::RegenBlock<double>>;
using Predictor = RoutePredictor<double, model::RegenBlock<double>>;

const double kCapacityAs = kXcelsiorCharge40.capacity_As();

Bus bus() { return Bus(kXcelsiorCharge40, model::RegenBlock<double>(kXcelsiorCharge40)); }

RouteConfig every_tick() {
  RouteConfig c;
  c.every_ticks = 1;
  c.quota = 50;
  return c;
}

// Flat at a constant speed: two points.
std::vector<RouteSample<double>> flat(double length_m, double speed_m_s, double grade = 0.0) {
  return {{0.0, speed_m_s, grade}, {length_m, speed_m_s, grade}};
}
RouteView<double> view(const std::vector<RouteSample<double>>& v) { return {v.data(), v.size()}; }

// Steps until a pass is published (or gives up).
const RoutePrediction<double>& run_pass(Predictor& p, const Bus& b, double to_go_m, const EnergyWindow& w,
                                        double aux_W = 0.0) {
  const std::uint32_t g = p.prediction().generation;
  for (int i = 0; i < 100000 && p.prediction().generation == g; ++i) p.step(b, to_go_m, 0.8, kCapacityAs, aux_W, w);
  return p.prediction();
}

// The model's battery power at a constant speed on a grade (no aux, no acceleration).
double power_W(const Bus& b, double v, double grade = 0.0, double aux_W = 0.0) {
  model::ModelInputs<double> in;
  in.speed_m_s = v;
  in.grade = grade;
  in.aux_power_W = aux_W;
  return b.step(in, 0.8).battery_power_W;
}

const EnergyWindow kEmptyWindow{WindowConfig{}};

// The block [A, B]: 1000 m of A left (flat, 8 m/s) and all 3000 m of B (2 % up, 10 m/s): the
// distance to go of the block is 4000 m; the pass is the sum of the two by hand. Then 2000 m to go.
TEST(RoutePredictorBlock, TheRestOfTheActiveRouteAndTheLaterRoutes) {
  const Bus b = bus();
  const auto a = flat(2000.0, 8.0);
  const auto later = flat(3000.0, 10.0, 0.02);
  const RouteView<double> lv = view(later);
  Predictor p(every_tick());
  ASSERT_EQ(p.set_block(view(a), &lv, 1), Status::kOk);
  const RoutePrediction<double>& r = run_pass(p, b, 4000.0, kEmptyWindow);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.distance_m, 4000.0, 1e-6);
  const double want_J = power_W(b, 8.0) * 1000.0 / 8.0 + power_W(b, 10.0, 0.02) * 3000.0 / 10.0;
  EXPECT_NEAR(r.energy_J, want_J, 1e-3 * want_J);
  EXPECT_NEAR(r.time_s, 1000.0 / 8.0 + 3000.0 / 10.0, 1e-6);
  EXPECT_NEAR(r.traction_J, r.energy_J, 1.0);  // no aux
  // With aux: its energy is the energy less the traction, aux power x time.
  const RoutePrediction<double>& r2 = run_pass(p, b, 4000.0, kEmptyWindow, 5000.0);
  EXPECT_NEAR(r2.energy_J - r2.traction_J, 5000.0 * r2.time_s, 1e-3 * r2.energy_J);
  // The message further along than the active route (2000 m to go, all of it in B): the pass
  // starts inside the later routes.
  const RoutePrediction<double>& r3 = run_pass(p, b, 2000.0, kEmptyWindow);
  EXPECT_NEAR(r3.distance_m, 2000.0, 1e-6);
  const double b_J = power_W(b, 10.0, 0.02) * 2000.0 / 10.0;
  EXPECT_NEAR(r3.energy_J, b_J, 1e-3 * b_J);
}

// One route and more to go than it is long: laps of it (2.5 laps of 2000 m, half of it uphill).
TEST(RoutePredictorBlock, ALoopRouteIsDrivenAgain) {
  const Bus b = bus();
  const std::vector<RouteSample<double>> lap = {{0.0, 8.0, 0.0}, {1000.0, 8.0, 0.0}, {1000.001, 8.0, 0.03},
                                                {2000.0, 8.0, 0.03}};
  Predictor p(every_tick());
  ASSERT_EQ(p.set_block(view(lap), nullptr, 0), Status::kOk);
  const RoutePrediction<double>& r = run_pass(p, b, 5000.0, kEmptyWindow);
  EXPECT_NEAR(r.distance_m, 5000.0, 1e-6);
  // Half a lap first (the uphill half), then two whole laps.
  const double flat_J = power_W(b, 8.0) * 1000.0 / 8.0, up_J = power_W(b, 8.0, 0.03) * 1000.0 / 8.0;
  const double want_J = up_J + 2.0 * (flat_J + up_J);
  EXPECT_NEAR(r.energy_J, want_J, 1e-2 * want_J);  // the steps across the grade changes: half-half
}

// A block is the same road as one profile of it.
TEST(RoutePredictorBlock, SameAsOneProfileOfTheWholeRoad) {
  const Bus b = bus();
  const std::vector<RouteSample<double>> a = {{0.0, 5.0, 0.0}, {800.0, 12.0, 0.01}, {1500.0, 3.0, -0.02}};
  const std::vector<RouteSample<double>> c = {{0.0, 3.0, -0.02}, {700.0, 9.0, 0.0}, {2000.0, 9.0, 0.04}};
  RouteProfile joined;
  for (const auto& s : a) ASSERT_EQ(joined.add({s.distance_m, s.speed_m_s, s.grade}), Status::kOk);
  for (std::size_t i = 1; i < c.size(); ++i) {
    ASSERT_EQ(joined.add({1500.0 + c[i].distance_m, c[i].speed_m_s, c[i].grade}), Status::kOk);
  }
  RouteConfig cfg = every_tick();
  cfg.step_m = 10.0;  // 1500 and 2000 m: whole steps either way
  Predictor one(cfg), two(cfg);
  ASSERT_EQ(one.set_profile(joined), Status::kOk);
  const RouteView<double> cv = view(c);
  ASSERT_EQ(two.set_block(view(a), &cv, 1), Status::kOk);
  for (const double to_go : {3500.0, 2600.0, 1200.0}) {
    const RoutePrediction<double>& x = run_pass(one, b, to_go, kEmptyWindow, 3000.0);
    const double e1 = x.energy_J, t1 = x.time_s;
    const RoutePrediction<double>& y = run_pass(two, b, to_go, kEmptyWindow, 3000.0);
    EXPECT_NEAR(y.energy_J, e1, 1e-6 * std::abs(e1) + 1.0) << to_go;
    EXPECT_NEAR(y.time_s, t1, 1e-9) << to_go;
  }
}

// The window's newest 2 km measured at 1.5 x the model's traction over the same road behind the
// bus: the ratio is 1.5; then the road behind at 3.5 x: clamped to route.ratio_max (3) and the
// look-ahead found wrong (more than route.lookback_ratio from the first ratio). A new route
// measures its own ratio again.
TEST(RoutePredictorBlock, TheRoadBehindCorrectsTheLookAhead) {
  const Bus b = bus();
  const auto a = flat(10000.0, 8.0);
  Predictor p(every_tick());
  ASSERT_EQ(p.set_block(view(a), nullptr, 0), Status::kOk);
  const double model_J_m = power_W(b, 8.0) / 8.0;
  const auto window_at = [&](double k) {
    EnergyWindow w{WindowConfig{}};
    for (int i = 0; i < 3000; ++i) {  // 3 km in 1 m steps
      Segment d;
      d.distance_um = 1000000;
      d.energy_mJ = static_cast<std::int64_t>(k * model_J_m * 1e3);
      d.aux_mJ = 0;
      w.add(d);
    }
    return w;
  };
  const EnergyWindow w15 = window_at(1.5);
  const RoutePrediction<double>& r = run_pass(p, b, 5000.0, w15);
  ASSERT_TRUE(r.ratio_measured);
  EXPECT_NEAR(r.ratio, 1.5, 0.01);
  EXPECT_FALSE(r.lookahead_wrong);
  EXPECT_NEAR(r.back_rate_J_m, 1.5 * model_J_m, 0.01 * model_J_m);
  EXPECT_NEAR(r.distance_m, 5000.0, 1e-6);  // the road behind is not in the pass's distance ahead
  const double ahead_J = r.traction_J;
  EXPECT_NEAR(ahead_J, model_J_m * 5000.0, 1e-3 * ahead_J);  // nor in its energy
  const EnergyWindow w35 = window_at(3.5);
  const RoutePrediction<double>& r2 = run_pass(p, b, 5000.0, w35);
  EXPECT_NEAR(r2.ratio, 3.0, 1e-12);
  EXPECT_TRUE(r2.lookahead_wrong);
  // Too little route behind the bus (1 km of it, the window's tail is 2 km): no new ratio.
  const RoutePrediction<double>& r3 = run_pass(p, b, 9000.0, w15);
  EXPECT_NEAR(r3.ratio, 3.0, 1e-12);
  // A new route: not measured until its own road behind is.
  ASSERT_EQ(p.set_block(view(a), nullptr, 0), Status::kOk);
  const RoutePrediction<double>& r4 = run_pass(p, b, 9000.0, w15);
  EXPECT_FALSE(r4.ratio_measured);
  EXPECT_FALSE(r4.lookahead_wrong);
  const RoutePrediction<double>& r5 = run_pass(p, b, 5000.0, w35);
  EXPECT_TRUE(r5.ratio_measured);
  EXPECT_FALSE(r5.lookahead_wrong);  // its first ratio is its reference
}

// A new route: the old prediction is gone at once (nothing published for the new route until
// its own pass), the next pass is the new route's; the ratio learnt is kept.
TEST(RoutePredictorBlock, ANewRouteDropsTheOldPrediction) {
  const Bus b = bus();
  const auto a = flat(3000.0, 8.0);
  const auto c = flat(3000.0, 8.0, 0.04);
  Predictor p(every_tick());
  ASSERT_EQ(p.set_block(view(a), nullptr, 0), Status::kOk);
  const double flat_J = run_pass(p, b, 3000.0, kEmptyWindow).energy_J;
  ASSERT_TRUE(p.prediction().valid);
  ASSERT_EQ(p.set_block(view(c), nullptr, 0), Status::kOk);
  EXPECT_FALSE(p.prediction().valid);
  // One slice is not a pass: still nothing.
  p.step(b, 3000.0, 0.8, kCapacityAs, 0.0, kEmptyWindow);
  EXPECT_FALSE(p.prediction().valid);
  const RoutePrediction<double>& r = run_pass(p, b, 3000.0, kEmptyWindow);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.energy_J, power_W(b, 8.0, 0.04) * 3000.0 / 8.0, 1e-3 * r.energy_J);
  EXPECT_GT(r.energy_J, 1.5 * flat_J);
  p.clear();
  EXPECT_FALSE(p.has_profile());
  EXPECT_FALSE(p.prediction().valid);
}

TEST(RoutePredictorBlock, RefusesBadBlocks) {
  const auto a = flat(2000.0, 8.0);
  const std::vector<RouteSample<double>> one = {{0.0, 8.0, 0.0}};
  const RouteView<double> bad = view(one);
  Predictor p(every_tick());
  EXPECT_EQ(p.set_block(view(one), nullptr, 0), Status::kInvalidArgument);
  EXPECT_EQ(p.set_block(view(a), &bad, 1), Status::kInvalidArgument);
  EXPECT_EQ(p.set_block(view(a), nullptr, 1), Status::kInvalidArgument);
  EXPECT_FALSE(p.has_profile());
}

}  // namespace
}  // namespace busrange::estimator
