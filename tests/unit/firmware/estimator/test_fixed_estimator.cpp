// The estimator in fixed point (Estimator<ModelFixed>, estimator/units.hpp) against the double
// one on the same synthetic bus, and a saturation forced on purpose: counted, the output held
// at its bound. The demo logs and a range run: tests/system/accuracy/fixed_estimator_report.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "firmware/estimator/estimator.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/model/fixed_regen.hpp"
#include "firmware/model/fixed_units.hpp"
#include "firmware/numerics/fixed.hpp"
#include "tests/unit/firmware/estimator/synthetic.hpp"

namespace busrange::estimator {
namespace {

using model::ModelFixed;
using test::BusState;
using test::Driver;

BusState driving_bus() {
  BusState bus;
  bus[Signal::kVehicleSpeed] = 11.0;
  bus[Signal::kBatteryCurrent] = 120.0;
  bus[Signal::kBatteryVoltage] = test::pack_ocv(0.8) - 6.0;
  bus[Signal::kMotorInverterCurrent] = 105.0;
  bus[Signal::kAuxInverterCurrent] = 15.0;
  bus[Signal::kPackVoltage] = test::pack_ocv(0.8) - 6.0;
  return bus;
}

TEST(FixedEstimator, FollowsTheDoubleOnASyntheticDrive) {
  numerics::reset_fixed_saturations();
  const VehicleParams p = kXcelsiorCharge40;
  Estimator<double> ref(p, EstimatorConfig{});
  Estimator<ModelFixed> fix(p, EstimatorConfig{});
  Driver<double> dr;
  Driver<ModelFixed> dx;
  const BusState bus = driving_bus();
  const EstimatorOutputs<double> r = dr.run(ref, bus, 900.0);
  const EstimatorOutputs<ModelFixed> x = dx.run(fix, bus, 900.0);
  ASSERT_TRUE(r.soc_valid && x.soc_valid);
  EXPECT_NEAR(x.soc.to_double(), r.soc, 1e-4);  // 0.01 pp
  EXPECT_NEAR(x.distance_km.to_double(), r.distance_km, 1e-4 * r.distance_km);
  EXPECT_GT(r.distance_km, 9.0);
  EXPECT_NEAR(x.consumed_kWh.to_double(), r.consumed_kWh, 1e-4 * r.consumed_kWh);
  EXPECT_NEAR(x.range_km.to_double(), r.range_km, 1e-3 * r.range_km);
  EXPECT_NEAR(x.model_current_A.to_double() * EstimatorUnits<ModelFixed>::kCurrent_A, r.model_current_A, 0.1);
  EXPECT_NEAR(x.capacity_Ah.to_double(), r.capacity_Ah, 1e-4 * r.capacity_Ah);
  EXPECT_EQ(numerics::fixed_saturations(), 0u);
}

// The M3 image may hold no double at run time: its estimator must be built by the compiler, as
// the M4F's is (app::table_estimator). Built so, it is the one built at run time, bit for bit.
TEST(FixedEstimator, BuiltAtCompileTimeIsTheRunTimeOne) {
  static constexpr Estimator<ModelFixed> kBuilt(kXcelsiorCharge40, EstimatorConfig{},
                                                model::fixed_piml_regen(model::in_fixed_units(kXcelsiorCharge40)));
  Estimator<ModelFixed> from_constant = kBuilt;
  Estimator<ModelFixed> at_run_time(kXcelsiorCharge40, EstimatorConfig{},
                                    model::fixed_piml_regen(model::in_fixed_units(kXcelsiorCharge40)));
  Driver<ModelFixed> da;
  Driver<ModelFixed> db;
  const BusState bus = driving_bus();
  const EstimatorOutputs<ModelFixed> a = da.run(from_constant, bus, 120.0);
  const EstimatorOutputs<ModelFixed> b = db.run(at_run_time, bus, 120.0);
  EXPECT_EQ(a.soc.raw(), b.soc.raw());
  EXPECT_EQ(a.model_current_A.raw(), b.model_current_A.raw());
  EXPECT_EQ(a.range_km.raw(), b.range_km.raw());
  EXPECT_EQ(a.consumed_kWh.raw(), b.consumed_kWh.raw());
  EXPECT_GT(a.distance_km.to_double(), 1.0);
}

// At rest the SoC is pulled to the OCV's by dt / (tau + dt) a tick (3.3e-4): as a Fixed product
// that step rounds to 0 below 0.57 pp, so the blend runs on the counts.
TEST(FixedEstimator, TheRestBlendReachesTheOcvSoc) {
  const VehicleParams p = kXcelsiorCharge40;
  Estimator<double> ref(p, EstimatorConfig{});
  Estimator<ModelFixed> fix(p, EstimatorConfig{});
  const auto record = test::record_for(0.79);  // the count 1 pp below the pack's OCV
  ASSERT_EQ(ref.restore(Span<const std::uint8_t>(record.data(), record.size()), 60.0, 60'000'000), Status::kOk);
  ASSERT_EQ(fix.restore(Span<const std::uint8_t>(record.data(), record.size()), ModelFixed(60.0), 60'000'000), Status::kOk);
  BusState bus;
  bus[Signal::kBatteryCurrent] = 0.5;
  bus[Signal::kBatteryVoltage] = test::pack_ocv(0.8);
  bus[Signal::kPackVoltage] = test::pack_ocv(0.8);
  Driver<double> dr;
  Driver<ModelFixed> dx;
  const EstimatorConfig c{};
  const EstimatorOutputs<double> r = dr.run(ref, bus, c.rest.time_s + 20 * c.rest.ocv_blend_tau_s);
  const EstimatorOutputs<ModelFixed> x = dx.run(fix, bus, c.rest.time_s + 20 * c.rest.ocv_blend_tau_s);
  EXPECT_NEAR(r.soc, 0.8, 2e-4);
  EXPECT_NEAR(x.soc.to_double(), r.soc, 2e-5);  // 0.002 pp
  EXPECT_NEAR(x.soc_uncertainty.to_double(), r.soc_uncertainty, 2e-5);
}

// An 8 h night off: the off current's drift goes into the stated uncertainty in Fixed as in
// double (Q14.18's 8,192 s do not hold the night: the microseconds carry it).
TEST(FixedEstimator, ANightOffCountsItsDriftAsTheDoubleDoes) {
  const VehicleParams p = kXcelsiorCharge40;
  Estimator<double> ref(p, EstimatorConfig{});
  Estimator<ModelFixed> fix(p, EstimatorConfig{});
  const auto record = test::record_for(0.6);
  const std::int64_t night_us = 8LL * 3600 * 1'000'000;
  ASSERT_EQ(ref.restore(Span<const std::uint8_t>(record.data(), record.size()), 8.0 * 3600, night_us), Status::kOk);
  ASSERT_EQ(fix.restore(Span<const std::uint8_t>(record.data(), record.size()), ModelFixed(8000.0), night_us), Status::kOk);
  BusState bus = driving_bus();
  Driver<double> dr;
  Driver<ModelFixed> dx;
  const EstimatorOutputs<double> r = dr.run(ref, bus, 1.0);
  const EstimatorOutputs<ModelFixed> x = dx.run(fix, bus, 1.0);
  EXPECT_GT(r.soc_uncertainty, EstimatorConfig{}.soc.uncertainty_ocv + 1e-4);  // the night's drift is in it
  EXPECT_NEAR(x.soc_uncertainty.to_double(), r.soc_uncertainty, 2e-5);
}

// The block ahead needs more than the pack holds: range = its distance x usable / its energy,
// a product of 150 km and 880 units of 1.024 MJ if taken first.
TEST(FixedEstimator, ABlockBeyondTheUsableEnergyScalesItsDistance) {
  const VehicleParams p = kXcelsiorCharge40;
  const EstimatorConfig c{};
  const RangePredictor<double> ref(p, c);
  const RangePredictor<ModelFixed> fix(p, c);
  using UF = EstimatorUnits<ModelFixed>;
  const double trip_m = 20000, rate_J_m = 4500, soc = 0.45;
  RangeInputs<double> d;
  d.trip_m = trip_m;
  d.trip_J = trip_m * rate_J_m;
  d.trip_s = trip_m / 8.0;
  d.window.distance_um = static_cast<std::int64_t>(trip_m * 1e6);
  d.window.energy_mJ = static_cast<std::int64_t>(trip_m * rate_J_m * 1e3);
  d.window.model_energy_mJ = d.window.energy_mJ;
  d.window.time_ms = static_cast<std::int64_t>(trip_m / 8.0 * 1e3);
  d.soc = soc;
  d.soc_uncertainty = 0.01;
  d.capacity_As = p.capacity_As();
  d.block.valid = true;
  d.block.distance_m = 150000;
  d.block.energy_J = 300 * 3.6e6;
  d.block.time_s = 150000 / 8.0;
  d.block_to_go_m = 150000;
  RangeInputs<ModelFixed> x;
  x.trip_m = ModelFixed(d.trip_m / UF::kDistance_m);
  x.trip_J = ModelFixed(d.trip_J / UF::kEnergy_J);
  x.trip_s = ModelFixed(d.trip_s / UF::kTime_s);
  x.window = d.window;
  x.soc = ModelFixed(soc);
  x.soc_uncertainty = ModelFixed(0.01);
  x.capacity_As = ModelFixed(d.capacity_As / UF::kCharge_As);
  x.block.valid = true;
  x.block.distance_m = ModelFixed(d.block.distance_m / UF::kDistance_m);
  x.block.energy_J = ModelFixed(d.block.energy_J / UF::kEnergy_J);
  x.block.time_s = ModelFixed(d.block.time_s / UF::kTime_s);
  x.block_to_go_m = ModelFixed(d.block_to_go_m / UF::kDistance_m);
  numerics::reset_fixed_saturations();
  const RangePrediction<double> r = ref(d);
  const RangePrediction<ModelFixed> f = fix(x);
  ASSERT_TRUE(r.block_valid && f.block_valid);
  ASSERT_LT(r.usable_kWh * 3.6e6, d.block.energy_J);  // the branch under test
  EXPECT_NEAR(f.range_km.to_double(), r.range_km, 1e-3 * r.range_km);
  EXPECT_GT(r.range_km, 40.0);
  EXPECT_EQ(numerics::fixed_saturations(), 0u);
}

TEST(FixedEstimator, AForcedSaturationIsCountedAndTheOutputHeldAtItsBound) {
  // 39 m/s for 2.5 days with no current: 8,420 km of trip, beyond the 8,388 km (8,192 x 1,024 m)
  // the trip's distance unit holds in Q14.18.
  numerics::reset_fixed_saturations();
  Estimator<ModelFixed> fix(kXcelsiorCharge40, EstimatorConfig{});
  Driver<ModelFixed> dx(EstimatorConfig{}, 1.0);  // 1 s ticks
  BusState bus;
  bus[Signal::kVehicleSpeed] = 39.0;
  EstimatorOutputs<ModelFixed> x = dx.run(fix, bus, 200000.0);
  EXPECT_EQ(numerics::fixed_saturations(), 0u);  // 7,800 km: still inside
  EXPECT_NEAR(x.distance_km.to_double(), 7800.0, 1.0);
  x = dx.run(fix, bus, 16000.0);
  EXPECT_GT(numerics::fixed_saturations(), 0u);
  // Held at the format's top (8,192 km), not wrapped: the part's own output, before the output
  // guard's bound (8,000 for Fixed).
  EXPECT_NEAR(fix.raw_outputs().distance_km.to_double(), 8192.0, 0.01);
  EXPECT_TRUE(x.soc_valid);
  EXPECT_GE(x.range_km.to_double(), 0.0);
}

}  // namespace
}  // namespace busrange::estimator
