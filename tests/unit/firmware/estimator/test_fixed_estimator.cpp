// The estimator in fixed point (Estimator<ModelFixed>, estimator/units.hpp) against the double
// one on the same synthetic bus, and a saturation forced on purpose: counted, the output held
// at its bound. The demo logs and a range run: tests/system/accuracy/fixed_estimator_report.
#include <gtest/gtest.h>

#include <cmath>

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
