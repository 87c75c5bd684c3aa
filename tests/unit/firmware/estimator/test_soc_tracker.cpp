// SocTracker on its own: first voltage, refinement, counting, the blend's rate, the
// power-up snap and the stated uncertainty, each by hand.
#include "firmware/estimator/soc_tracker.hpp"

#include <gtest/gtest.h>

#include "firmware/estimator/pack_energy.hpp"

namespace busrange::estimator {
namespace {

const double kCapacityAs = kXcelsiorCharge40.capacity_As();
constexpr double kR0 = 1.5e-3;

SocTracker<double> tracker(const EstimatorConfig& c = {}) {
  const PackEnergy<double> pack(kXcelsiorCharge40);
  return SocTracker<double>(kXcelsiorCharge40, c.soc, c.rest, pack.ocv());
}

SocMeasurement<double> at(double current_A, double voltage_V, bool pack_meter = true) {
  SocMeasurement<double> m;
  m.current_A = current_A;
  m.current_measured = true;
  m.ocv_voltage_V = voltage_V;
  m.ocv_voltage_measured = true;
  m.pack_meter_usable = pack_meter;
  m.pack_meter_V = voltage_V;
  return m;
}

TEST(SocTracker, FirstVoltageThenCoulombCounting) {
  auto t = tracker();
  EXPECT_FALSE(t.known());
  // 50 A at the terminals of a pack at SoC 0.6: V = OCV - R0 I.
  const auto m = at(50.0, kXcelsiorCharge40.pack_ocv_V(0.6) - kR0 * 50.0);
  t.count(m, 0.0, 0.01);
  ASSERT_TRUE(t.known());
  EXPECT_NEAR(t.soc(), 0.6 - 50.0 * 0.01 / kCapacityAs, 1e-7);
  for (int k = 0; k < 36000; ++k) t.count(m, 0.0, 0.01);  // 6 min at 50 A = 18000 As
  EXPECT_NEAR(t.soc(), 0.6 - 50.0 * 360.01 / kCapacityAs, 1e-7);
  // Drift: (0.3 A + 0.5 % x 50 A) x 360.01 s over the capacity, plus the OCV point's 0.5 %.
  EXPECT_NEAR(t.uncertainty(), 0.005 + (0.3 + 0.25) * 360.01 / kCapacityAs, 1e-9);
}

// From the link voltage (no pack meter yet), the first pack-meter sample within 5 s sets it
// again; after 5 s it does not.
TEST(SocTracker, TheLinkVoltageSocIsRefinedByThePackMeter) {
  auto t = tracker();
  t.count(at(0.0, kXcelsiorCharge40.pack_ocv_V(0.7), false), 0.0, 0.01);
  EXPECT_NEAR(t.soc(), 0.7, 1e-6);
  SocMeasurement<double> m = at(0.0, kXcelsiorCharge40.pack_ocv_V(0.65));
  m.pack_meter_accepted = true;
  t.count(m, 0.0, 1.0);
  EXPECT_NEAR(t.soc(), 0.65, 1e-6);
  auto late = tracker();
  late.count(at(0.0, kXcelsiorCharge40.pack_ocv_V(0.7), false), 0.0, 0.01);
  late.count(at(0.0, kXcelsiorCharge40.pack_ocv_V(0.7), false), 0.0, 5.5);
  late.count(m, 0.0, 0.01);
  EXPECT_NEAR(late.soc(), 0.7, 1e-6);
}

// After rest.time_s below rest.current_A the blend moves dt / (tau + dt) of the error per
// tick; the start of the rest is an anchor for the capacity learner.
TEST(SocTracker, RestBlendRateAndAnchor) {
  EstimatorConfig c;
  c.rest.time_s = 9.995;  // rested on the 1000th tick of 10 ms
  auto t = tracker(c);
  t.restore(0.8, 0.0, 0, kCapacityAs, 0.0);
  const auto m = at(0.0, kXcelsiorCharge40.pack_ocv_V(0.7));
  int anchors = 0;
  for (int k = 0; k < 999; ++k) {
    t.count(m, 0.0, 0.01);
    if (t.rest(m, 0.01, 1.0).anchor.valid()) ++anchors;
  }
  EXPECT_FALSE(t.rested());
  EXPECT_NEAR(t.soc(), 0.8, 1e-9);
  EXPECT_EQ(anchors, 0);
  t.count(m, 0.0, 0.01);
  EXPECT_NEAR(t.rest(m, 0.01, 1.0).anchor.soc, 0.7, 1e-6);  // the rest starts: anchor
  EXPECT_TRUE(t.rested());
  EXPECT_TRUE(t.correcting());
  const double alpha = 0.01 / (30.0 + 0.01);
  EXPECT_NEAR(t.soc(), 0.8 + alpha * (0.7 - 0.8), 1e-10);
  t.count(m, 0.0, 0.01);
  EXPECT_FALSE(t.rest(m, 0.01, 1.0).anchor.valid());  // one anchor per rest
  EXPECT_NEAR(t.soc(), 0.8 + (1 - (1 - alpha) * (1 - alpha)) * (0.7 - 0.8), 1e-10);
}

// A rested key-off: the first measurement below power_up_current_A is an OCV point. With a
// count of no weight (sigma 1) the OCV is taken, 8 pp away from the record: within 3 sigma.
TEST(SocTracker, PowerUpSnapAfterARestedKeyOff) {
  auto rested = tracker();
  rested.restore(0.8, 0.0, 0, kCapacityAs, 3600.0);
  const auto m = at(20.0, kXcelsiorCharge40.pack_ocv_V(0.72) - kR0 * 20.0);
  rested.count(m, 0.0, 0.01);
  const auto r = rested.rest(m, 0.01, 1.0);
  EXPECT_NEAR(r.anchor.soc, 0.72, 1e-6);
  EXPECT_NEAR(r.anchor.sigma, rested.ocv_sigma(0.72, true, 20.0), 1e-12);
  EXPECT_FALSE(r.count_broken);
  EXPECT_NEAR(rested.soc(), 0.72, 1e-4);
  auto short_off = tracker();
  short_off.restore(0.8, 0.0, 0, kCapacityAs, 60.0);
  short_off.count(m, 0.0, 0.01);
  EXPECT_FALSE(short_off.rest(m, 0.01, 1.0).anchor.valid());
  EXPECT_NEAR(short_off.soc(), 0.8 - 20.0 * 0.01 / kCapacityAs, 1e-7);
}

TEST(SocTracker, NoBlendOutsideTheOcvTablesTemperature) {
  EstimatorConfig c;
  c.rest.time_s = 1.0;
  auto t = tracker(c);
  t.restore(0.8, 0.0, 0, kCapacityAs, 0.0);
  SocMeasurement<double> m = at(0.0, kXcelsiorCharge40.pack_ocv_V(0.7));
  m.temp_ok = false;
  for (int k = 0; k < 1000; ++k) {
    t.count(m, 0.0, 0.01);
    EXPECT_FALSE(t.rest(m, 0.01, 1.0).anchor.valid());
  }
  EXPECT_TRUE(t.rested());
  EXPECT_NEAR(t.soc(), 0.8, 1e-9);
}

// At a snap the count and the OCV are blended by their variances: on the flat top of the
// curve (OCV sigma ~1.2 pp at 0.87) a count of sigma 0.5 pp keeps most of its value.
TEST(SocTracker, PowerUpSnapBlendsCountAndOcvByVariance) {
  auto t = tracker();
  t.restore(0.88, 0.0, 0, kCapacityAs, 3600.0);
  const auto m = at(0.0, kXcelsiorCharge40.pack_ocv_V(0.87));
  t.count(m, 0.0, 0.01);
  const double so = t.ocv_sigma(0.87, true);
  EXPECT_GT(so, 0.008);  // the flat top: the voltage error is a large SoC error
  const double sc = 0.005;
  const auto r = t.rest(m, 0.01, sc);
  EXPECT_FALSE(r.count_broken);
  const double k = sc * sc / (sc * sc + so * so);
  EXPECT_NEAR(t.soc(), 0.88 + k * (0.87 - 0.88), 1e-5);
  EXPECT_LT(k, 0.3);
  EXPECT_LT(t.ocv_sigma(0.35, true), 0.5 * so);  // the steep middle: a far better point
}

// An OCV far beyond 3 sigma of the count: the pack was charged while the ECU was off. The
// OCV is taken and the count reported broken (the capacity learner drops its window).
TEST(SocTracker, PowerUpSnapFarFromTheCountSaysTheCountIsBroken) {
  auto t = tracker();
  t.restore(0.30, 0.0, 0, kCapacityAs, 8 * 3600.0);
  const auto m = at(0.0, kXcelsiorCharge40.pack_ocv_V(0.95));
  t.count(m, 0.0, 0.01);
  const auto r = t.rest(m, 0.01, 0.01);
  EXPECT_TRUE(r.count_broken);
  EXPECT_NEAR(t.soc(), 0.95, 1e-4);
}

// A new capacity keeps the SoC; counting then goes at the new capacity.
TEST(SocTracker, SetCapacityKeepsTheSoc) {
  auto t = tracker();
  t.restore(0.5, 0.0, 0, kCapacityAs, 0.0);
  t.set_capacity(0.5 * kCapacityAs);
  EXPECT_NEAR(t.soc(), 0.5, 1e-9);
  t.count(at(100.0, 600.0), 0.0, 1.0);
  EXPECT_NEAR(t.soc(), 0.5 - 100.0 / (0.5 * kCapacityAs), 1e-9);
}

}  // namespace
}  // namespace busrange::estimator
