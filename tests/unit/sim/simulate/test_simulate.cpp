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

// The balance above closes by construction: the simulator's losses are differences of the
// model's powers. Here each one is computed from its own formula on the trace (speed,
// acceleration, motor torque and speed, battery current and voltage, SoC) and the vehicle's
// parameters, apart from the model's code: road power from v and a (aero from v^3, rolling
// from v, inertia), the friction brakes from the motor's share of the force, the wheel-radius
// term and the final drive from the axle power, the machine from the Willans line (traction) or
// the regen table (regen), the inverter from its efficiency, the battery from I^2 R0. Their sum
// with the aux load must equal the cells' power V_OC I = (V + R0 I) I: it closes to 1e-14 of
// it in double; asserted within 1e-6 (an inverter 1 % off in the model misses by 1.2e-2).
TEST_P(WholeCycle, EnergyBalanceClosesWithEachLossFromItsOwnFormula) {
  const VehicleParams p = bus_with_aux_kw(5);
  const CycleRun r = run<double>(GetParam(), p);
  const double dt = 0.01;
  const double m = p.curb_mass_kg + p.payload_kg, m_eff = m + p.rotating_mass_fraction * p.curb_mass_kg;
  const double aero_k = 0.5 * p.air_density_kg_m3 * p.drag_coefficient * p.frontal_area_m2;
  const double r_loaded = p.loaded_radius_factor * p.tire_radius_m, r_eff = p.effective_radius_factor * p.tire_radius_m;
  const double eta_fd = p.final_drive_efficiency, eta_inv = p.inverter_efficiency;
  // The regen table, linear between its points (written out, not the model's lookup).
  const auto regen_eta = [&p](double soc) {
    const auto& t = p.regen_efficiency_vs_soc;
    if (soc <= t.x[0]) return t.y[0];
    for (std::size_t i = 1; i < t.size; ++i) {
      if (soc <= t.x[i]) return t.y[i - 1] + (soc - t.x[i - 1]) / (t.x[i] - t.x[i - 1]) * (t.y[i] - t.y[i - 1]);
    }
    return t.y[t.size - 1];
  };
  double cells = 0, road = 0, friction = 0, radius = 0, final_drive = 0, machine = 0, inverter = 0, resistive = 0,
         aux = 0;
  double soc_before = r.summary.initial_soc;
  for (const TraceRow& t : r.rows) {
    const double v = t.speed_m_s, i = t.battery_current_A;
    const double r0 = i >= 0 ? p.r_discharge_ohm : p.r_charge_ohm;
    cells += (t.battery_voltage_V + r0 * i) * i * dt;
    resistive += i * i * r0 * dt;
    aux += p.aux_power_W * dt;
    const double mech = t.motor_torque_Nm * t.motor_speed_rad_s;
    // Machine and inverter: traction on the Willans line, regen at the table's efficiency.
    double em = 0;
    if (t.motor_torque_Nm >= 0) {
      em = (t.motor_torque_Nm + p.willans_loss_torque_Nm) * t.motor_speed_rad_s / p.willans_efficiency;
      if (t.motor_torque_Nm == 0 && t.motor_speed_rad_s == 0) em = 0;
      inverter += em * (1 / eta_inv - 1) * dt;
    } else {
      em = regen_eta(soc_before) * mech;
      inverter += -em * (1 - eta_inv) * dt;
    }
    machine += (em - mech) * dt;
    // Final drive and wheel radius from the axle power; friction is the rest of the force.
    const double axle = mech >= 0 ? mech * eta_fd : mech / eta_fd;
    final_drive += (mech - axle) * dt;
    if (v > 0) {
      road += (m_eff * t.accel_m_s2 + aero_k * v * v + p.rolling_resistance * m * p.gravity_m_s2) * v * dt;
      const double motor_force = axle * r_eff / (v * r_loaded);  // T_w / R_loaded, T_w = axle / (v / R_eff)
      radius += (axle - motor_force * v) * dt;
      friction += (motor_force * v - t.wheel_force_N * v) * dt;
    }
    soc_before = t.soc;
  }
  const double sum = road + friction + radius + final_drive + machine + inverter + resistive + aux;
  EXPECT_GT(friction, 0.0);
  EXPECT_GT(machine, 0.0);
  EXPECT_NEAR(sum, cells, 1e-6 * std::abs(cells))
      << "road " << road << " friction " << friction << " radius " << radius << " final drive " << final_drive
      << " machine " << machine << " inverter " << inverter << " resistive " << resistive << " aux " << aux;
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
