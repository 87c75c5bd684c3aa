// ServiceMemory on its own: today's bands folded into the learnt ones by distance weight,
// the fill of bands never driven, today's ratio, the range over the bands; and in the
// estimator: a charge on the depot charger is no trip, and a learnt day drives the range.
#include "firmware/estimator/service_memory.hpp"

#include <gtest/gtest.h>

#include "tests/unit/firmware/estimator/synthetic.hpp"

namespace busrange::estimator {
namespace {

using test::BusState;
using test::Driver;

constexpr std::int64_t kKm_um = 1000000000;

// d km at `J_m` in the band of `soc`.
void drive(ServiceMemory<double>& m, double soc, double km, double J_m) {
  const int steps = 100;
  for (int k = 0; k < steps; ++k) {
    const auto um = static_cast<std::int64_t>(km * 1e9 / steps);
    m.add(soc, static_cast<std::int64_t>(J_m * static_cast<double>(um) * 1e-3), um);
  }
}

TEST(ServiceMemory, AFirstDayIsTakenWholeAndLaterDaysByDistanceWeight) {
  const ServiceConfig c;
  ServiceMemory<double> m(c);
  EXPECT_FALSE(m.have_learnt());
  drive(m, 0.85, 20.0, 5000.0);
  drive(m, 0.75, 1.0, 9000.0);  // under min_band_m: teaches nothing
  m.fold();
  EXPECT_TRUE(m.have_learnt());
  EXPECT_EQ(m.learnt().J_m[8], 5000);
  EXPECT_EQ(m.learnt().km[8], 20);
  EXPECT_EQ(m.learnt().J_m[7], 0);
  // Day two: 5 km at 6000 J/m against 20 km x (1 - learn_rate) = 10 km of weight.
  drive(m, 0.85, 5.0, 6000.0);
  m.fold();
  EXPECT_EQ(m.learnt().J_m[8], static_cast<std::uint16_t>((5000.0 * 10 + 6000.0 * 5) / 15 + 0.5));
  EXPECT_EQ(m.learnt().km[8], 15);
}

TEST(ServiceMemory, ABandNeverDrivenTakesTheMeanBelowTheTopBand) {
  ServiceMemory<double> m(ServiceConfig{});
  drive(m, 0.95, 10.0, 7000.0);  // the top band: the BMS clips regen, its own rate
  drive(m, 0.85, 30.0, 5000.0);
  drive(m, 0.75, 10.0, 5400.0);
  m.fold();
  EXPECT_DOUBLE_EQ(m.learnt_J_m(9), 7000.0);
  EXPECT_DOUBLE_EQ(m.learnt_J_m(3), (5000.0 * 30 + 5400.0 * 10) / 40);
  // Only the top band learnt: it fills the rest.
  ServiceMemory<double> top(ServiceConfig{});
  drive(top, 0.95, 10.0, 7000.0);
  top.fold();
  EXPECT_DOUBLE_EQ(top.learnt_J_m(2), 7000.0);
}

TEST(ServiceMemory, TodaysRatioAndTheRangeOverTheBands) {
  const VehicleParams p = kXcelsiorCharge40;
  const PackEnergy<double> pack(p);
  ServiceMemory<double> m(ServiceConfig{});
  for (double soc = 0.15; soc < 1.0; soc += 0.1) drive(m, soc, 20.0, 5000.0);
  m.fold();
  // The range at ratio 1 is the usable energy at 5000 J/m.
  const double usable = pack.usable_J(0.9, p.capacity_As());
  EXPECT_NEAR(m.range_m(0.9, pack, p.capacity_As(), 1.0), usable / 5000.0, 1e-6 * usable / 5000.0);
  EXPECT_NEAR(m.range_m(0.9, pack, p.capacity_As(), 1.25), usable / 6250.0, 1e-6 * usable / 5000.0);
  EXPECT_DOUBLE_EQ(m.today_ratio().ratio, 1.0);  // nothing today
  drive(m, 0.85, 8.0, 5500.0);
  const auto r = m.today_ratio();
  EXPECT_NEAR(r.ratio, 1.1, 1e-6);
  EXPECT_NEAR(r.distance_m, 8000.0, 1e-3);
}

// The estimator on the depot charger (EstimatorInputs::charging): the SoC counts the charge,
// but no energy, regen or distance is added to the trip.
TEST(ServiceMemory, AChargeIsNoTrip) {
  Estimator<double> est(kXcelsiorCharge40, EstimatorConfig{});
  BusState bus;
  bus[Signal::kBatteryCurrent] = -250.0;
  bus[Signal::kBatteryVoltage] = test::pack_ocv(0.5);
  Driver<double> drv;
  EstimatorOutputs<double> out{};
  const double soc0 = drv.run(est, bus, 0.01).soc;
  for (int k = 0; k < 6000; ++k) {
    EstimatorInputs<double> in = drv.inputs(bus);
    in.charging = true;
    out = est.step(in, 0.01);
  }
  EXPECT_NEAR(out.soc - soc0, 250.0 * 60.0 / kXcelsiorCharge40.capacity_As(), 1e-6);
  EXPECT_LT(out.regenerated_kWh, 1e-3);  // one tick before the charger
  EXPECT_FALSE(est.memory().have_learnt());
}

}  // namespace
}  // namespace busrange::estimator
