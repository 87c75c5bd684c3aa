// Whole-cycle checks of the simulator against physical laws and published figures.
#include "sim/simulate/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "firmware/model/battery.hpp"
#include "firmware/model/model_flags.hpp"

using namespace busrange;
using namespace busrange::sim;

namespace {

DriveCycle load(const char* file) {
  DriveCycle c;
  std::string error;
  EXPECT_EQ(load_drive_cycle(std::string(BUSRANGE_DATA_DIR) + "/cycles/" + file, c, error), Status::kOk) << error;
  return c;
}

VehicleParams bus_with_aux_kw(double kw) {
  VehicleParams p = kXcelsiorCharge40;
  p.aux_power_W = kw * 1000.0;
  return p;
}

struct CycleRun {
  SimulationSummary summary;
  std::vector<TraceRow> rows;
};

template <typename T>
CycleRun run(const char* file, const VehicleParams& p) {
  CycleRun r;
  const DriveCycle c = load(file);
  r.summary = simulate<T>(c, p, SimulationOptions{}, [&](const TraceRow& row) { r.rows.push_back(row); });
  return r;
}

constexpr double kJ_per_kWh = 3.6e6, kM_per_mi = 1609.344;

}  // namespace

class WholeCycle : public ::testing::TestWithParam<const char*> {};

// Battery energy = wheel energy + every named loss + aux, to within 0.1 %.
TEST_P(WholeCycle, EnergyBalanceCloses) {
  const CycleRun r = run<double>(GetParam(), bus_with_aux_kw(5));
  const auto& e = r.summary.energy;
  EXPECT_GT(e.friction_brake, 0.0);  // every named loss is exercised
  EXPECT_GT(e.machine, 0.0);
  EXPECT_NEAR(e.chemical, e.losses_and_uses(), 1e-3 * e.chemical);
}

// The wheel energy, recomputed from the trace's speed and acceleration with eq. 1 by
// hand (independent of the model's code), matches what the simulator integrated.
TEST_P(WholeCycle, WheelEnergyMatchesRoadLoadFromTheTrace) {
  const VehicleParams p = bus_with_aux_kw(5);
  const CycleRun r = run<double>(GetParam(), p);
  const double m = p.curb_mass_kg + p.payload_kg, m_eff = m + 0.1 * p.curb_mass_kg;
  const double aero = 0.5 * p.air_density_kg_m3 * p.drag_coefficient * p.frontal_area_m2;
  double wheel = 0;
  for (const TraceRow& t : r.rows) {
    if (t.speed_m_s <= 0) continue;  // at rest the road takes no power
    const double f = m_eff * t.accel_m_s2 + aero * t.speed_m_s * t.speed_m_s + p.rolling_resistance * m * p.gravity_m_s2;
    wheel += f * t.speed_m_s * 0.01;
  }
  EXPECT_NEAR(wheel, r.summary.energy.wheel, 1e-3 * std::abs(r.summary.energy.wheel));
}

// The cells' energy follows from the SoC trace and the OCV curve alone:
// E = C_nom x integral of V_OC(SoC) dSoC.
TEST_P(WholeCycle, CellEnergyMatchesChargeCountedAgainstOcv) {
  const VehicleParams p = bus_with_aux_kw(5);
  const CycleRun r = run<double>(GetParam(), p);
  double soc = r.summary.initial_soc, energy = 0;
  for (const TraceRow& t : r.rows) {
    const double mid = 0.5 * (soc + t.soc);
    energy += p.pack_ocv_V(mid) * (soc - t.soc) * p.capacity_As();
    soc = t.soc;
  }
  EXPECT_NEAR(energy, r.summary.energy.chemical, 1e-3 * r.summary.energy.chemical);
}

// Traction draws positive battery current, regen negative.
TEST_P(WholeCycle, SignConvention) {
  const CycleRun r = run<double>(GetParam(), bus_with_aux_kw(0));
  int traction = 0, regen = 0;
  for (const TraceRow& t : r.rows) {
    if (t.em_power_W > 1000) {
      EXPECT_GT(t.battery_current_A, 0.0);
      ++traction;
    } else if (t.em_power_W < -1000) {
      EXPECT_LT(t.battery_current_A, 0.0);
      ++regen;
    }
  }
  EXPECT_GT(traction, 1000);
  EXPECT_GT(regen, 1000);
}

TEST_P(WholeCycle, FloatModelAgreesWithDouble) {
  const SimulationSummary d = run<double>(GetParam(), bus_with_aux_kw(5)).summary;
  const SimulationSummary f = run<float>(GetParam(), bus_with_aux_kw(5)).summary;
  EXPECT_NEAR(f.energy.terminal_net(), d.energy.terminal_net(), 2e-3 * d.energy.terminal_net());
  EXPECT_NEAR(f.terminal_soc, d.terminal_soc, 1e-4);
  EXPECT_NEAR(f.distance_m, d.distance_m, 1e-3 * d.distance_m);
}

INSTANTIATE_TEST_SUITE_P(BusCycles, WholeCycle,
                         ::testing::Values("advisor/CYC_MANHATTAN.csv", "advisor/CYC_OCC.csv",
                                           "advisor/CYC_UDDSHDV.csv"));

// Published 40-ft battery-electric bus figures: 1.4-2.8 kWh/mi net (NREL Foothill
// Transit 2.15 kWh/mi in service; thesis Tables 7 and 9: 2.1-2.2 kWh/mi).
TEST(PublishedFigures, ManhattanAndOrangeCountyNetConsumptionInBand) {
  for (const char* c : {"advisor/CYC_MANHATTAN.csv", "advisor/CYC_OCC.csv"}) {
    const SimulationSummary s = run<double>(c, bus_with_aux_kw(5)).summary;
    const double kwh_per_mi = s.energy.terminal_net() / kJ_per_kWh / (s.distance_m / kM_per_mi);
    EXPECT_GE(kwh_per_mi, 1.4) << c;
    EXPECT_LE(kwh_per_mi, 2.8) << c;
  }
}

// The bus cycles ask for more than 1400 Nm can give: the speed lags, catches up, and
// the miss is reported.
TEST(TraceMiss, ManhattanLagsAndCatchesUp) {
  const DriveCycle c = load("advisor/CYC_MANHATTAN.csv");
  const SimulationSummary s = simulate<double>(c, bus_with_aux_kw(5), SimulationOptions{});
  EXPECT_TRUE(s.flags_seen & model::kTorqueLimited);
  EXPECT_GT(s.miss.seconds_off_cycle, 0.0);
  EXPECT_GT(s.miss.max_shortfall_m_s, 0.5);
  EXPECT_LT(s.miss.max_shortfall_m_s, 5.0);
  EXPECT_GT(s.miss.traction_missed_J(), 0.0);
  EXPECT_NEAR(s.distance_m, c.distance_m(), 0.03 * c.distance_m());  // it catches up
}

TEST(TraceMiss, AGentleCycleIsFollowedExactly) {
  // 0 -> 10 m/s in 20 s (0.5 m/s^2), cruise, stop: well inside the envelope.
  std::vector<CycleSample> samples;
  for (int t = 0; t <= 60; ++t) {
    const double v = t < 20 ? 0.5 * t : (t < 40 ? 10.0 : std::max(0.0, 10.0 - 0.5 * (t - 40)));
    samples.push_back({double(t), v, 0.0});
  }
  const DriveCycle c("gentle", samples);
  const SimulationSummary s = simulate<double>(c, bus_with_aux_kw(5), SimulationOptions{});
  EXPECT_FALSE(s.flags_seen & model::kTorqueLimited);
  EXPECT_DOUBLE_EQ(s.miss.seconds_off_cycle, 0.0);
  EXPECT_LT(s.miss.max_shortfall_m_s, 0.01);
  EXPECT_NEAR(s.distance_m, c.distance_m(), 0.01);
}
