// The virtual bus: energy balance, the machine map, and how its regen differs from the
// firmware model's regen coefficient (each reason on its own).
#include <cmath>

#include <gtest/gtest.h>

#include "sim/vbus/plant/motor_map.hpp"
#include "sim/vbus/plant/plant_toml.hpp"
#include "sim/simulate/simulator.hpp"
#include "tests/unit/sim/vbus/vbus_test_util.hpp"

namespace busrange::sim {
namespace {

using test::load_cycle;
using test::run_lap;

void expect_balanced(const PlantEnergy_J& e) {
  // cells + charger = road + friction + every loss + aux
  const double in = e.cells + e.charger;
  EXPECT_NEAR(e.uses(), in, 1e-3 * std::abs(in));
  // The net road work is what the motion took: kinetic + aero + rolling + grade.
  const double scale = e.aero + e.rolling + std::abs(e.grade) + e.friction;
  EXPECT_NEAR(e.road, e.kinetic + e.aero + e.rolling + e.grade, 1e-2 * scale);
  EXPECT_GT(e.machine, 0);
  EXPECT_GT(e.inverter, 0);
  EXPECT_GT(e.resistive, 0);
  EXPECT_GT(e.aux, 0);
}

TEST(PlantEnergy, BalancesOnManhattan) {
  expect_balanced(run_lap(load_cycle("CYC_MANHATTAN"), PlantParams{}, 0.85));
}

TEST(PlantEnergy, BalancesInWinterWithGradeAndFullLoad) {
  PlantParams p;
  p.ambient_C = -10;
  p.pack.initial_temp_C = 2;  // the heater comes on
  p.vehicle.payload_kg = p.vehicle.max_payload_kg;
  p.grade_vs_distance = Curve{{0, 500, 1000, 1500, 2000}, {0, 0.04, 0, -0.04, 0}};
  const PlantEnergy_J e = run_lap(load_cycle("CYC_OCC"), p, 0.6);
  expect_balanced(e);
  EXPECT_GT(std::abs(e.grade), 0);
}

TEST(PlantEnergy, BalancesOnTheDepotCharger) {
  VirtualBus bus(PlantParams{}, 0.3);
  PlantInputs in;
  in.key_on = false;
  in.charger_power_W = 150e3;
  for (int k = 0; k < 60000; ++k) bus.step(in, 0.01);
  const PlantEnergy_J& e = bus.energy();
  EXPECT_GT(e.charger, 0);
  EXPECT_LT(e.cells, 0);  // the cells took charge
  EXPECT_NEAR(e.uses(), e.cells + e.charger, 1e-3 * e.charger);
  EXPECT_GT(bus.soc(), 0.35);  // 25 kWh into a 440 kWh pack
}

TEST(MotorMap, PeaksAt95To96PercentAndIsAMapNotAWillansLine) {
  const PlantParams p;
  const MotorMap m(p.vehicle, p.motor);
  double best = 0;
  for (double w = 5; w < p.vehicle.motor_max_speed_rad_s; w += 5) {
    for (double t = 10; t <= m.max_torque_Nm(w); t += 10) best = std::max(best, m.efficiency(t, w));
  }
  EXPECT_GT(best, 0.95);
  EXPECT_LT(best, 0.965);
  // Copper loss ~T^2: at fixed speed, doubling torque from 600 Nm more than triples
  // the loss increase over no-load (a Willans line's loss would not grow with torque).
  const double w = 100;
  const double l0 = m.loss_W(0, w), l1 = m.loss_W(600, w), l2 = m.loss_W(1200, w);
  EXPECT_NEAR((l2 - l0) / (l1 - l0), 4.0, 0.05);
  // Iron loss ~omega^1.5 at zero torque.
  const double z100 = m.loss_W(0, 100) - p.motor.standing_W - p.motor.windage_W_per_rad2_s2 * 1e4;
  const double z400 = m.loss_W(0, 400) - p.motor.standing_W - p.motor.windage_W_per_rad2_s2 * 16e4;
  EXPECT_NEAR(z400 / z100, 8.0, 0.05);
  // Generating at low speed and high torque is poor: below the firmware table's 0.88.
  EXPECT_LT(m.efficiency(-1200, 30), 0.75);
}

TEST(PlantBms, ChargeLimitFallsWithSocAndCold) {
  VirtualBus bus(PlantParams{}, 0.5);
  EXPECT_GT(bus.charge_limit_A(0.5, 25), bus.charge_limit_A(0.9, 25));
  EXPECT_GT(bus.charge_limit_A(0.5, 25), bus.charge_limit_A(0.5, 0));
  EXPECT_EQ(bus.charge_limit_A(1.0, 25), 0.0);
  EXPECT_NEAR(bus.r0_ohm(0, false), 2.0 * bus.r0_ohm(25, false), 1e-12);  // R doubles at 0 degC
}

double model_regen_per_m(const DriveCycle& c, double soc) {
  VehicleParams v = kXcelsiorCharge40;
  v.aux_power_W = 5000;
  // The analytical model with the thesis-style prior table (0.88 where the pack takes charge
  // freely): the plant is built to regenerate 40-70 % of that (the bundled table is fitted
  // to the plant's logs since, tools/train-regen.sh).
  v.regen_efficiency_vs_soc = {{0.0, 0.85, 0.90, 0.95, 1.0}, {0.88, 0.88, 0.80, 0.50, 0.0}, 5};
  SimulationOptions o;
  o.initial_soc = soc;
  const SimulationSummary s = simulate<double>(c, v, o);
  return s.energy.terminal_regenerated / s.distance_m;
}

double plant_regen_per_m(const DriveCycle& c, const PlantParams& p, double soc) {
  double d = 0;
  const PlantEnergy_J e = run_lap(c, p, soc, &d);
  return e.terminal_regenerated / d;
}

TEST(PlantRegen, IsFortyToSeventyPercentOfTheFirmwareModels) {
  for (const char* name : {"CYC_MANHATTAN", "CYC_OCC"}) {
    const DriveCycle c = load_cycle(name);
    const double ratio = plant_regen_per_m(c, PlantParams{}, 0.85) / model_regen_per_m(c, 0.85);
    EXPECT_GT(ratio, 0.40) << name;
    EXPECT_LT(ratio, 0.70) << name;
  }
}

TEST(PlantRegen, LowSpeedFadeCostsRegen) {
  const DriveCycle c = load_cycle("CYC_MANHATTAN");
  PlantParams no_fade;
  no_fade.brakes.fade_end_m_s = 0;
  no_fade.brakes.fade_start_m_s = 1e-3;
  EXPECT_GT(plant_regen_per_m(c, no_fade, 0.85), 1.05 * plant_regen_per_m(c, PlantParams{}, 0.85));
}

TEST(PlantRegen, BrakeBlendingSendsHardBrakingToFriction) {
  const DriveCycle c = load_cycle("CYC_MANHATTAN");
  PlantParams all_regen;
  all_regen.brakes.regen_max_decel_m_s2 = 10;
  EXPECT_GT(plant_regen_per_m(c, all_regen, 0.85), 1.1 * plant_regen_per_m(c, PlantParams{}, 0.85));
}

TEST(PlantRegen, BmsChargeLimitCutsRegenAtHighSocAndInTheCold) {
  const DriveCycle c = load_cycle("CYC_OCC");
  const PlantParams warm;
  PlantParams cold;
  cold.ambient_C = 0;
  cold.pack.initial_temp_C = 0;
  cold.pack.heater_on_C = -30;  // no heater: the pack stays cold
  cold.pack.heater_off_C = -25;
  const double mid = plant_regen_per_m(c, warm, 0.6);
  EXPECT_LT(plant_regen_per_m(c, warm, 0.93), 0.8 * mid);
  EXPECT_LT(plant_regen_per_m(c, cold, 0.6), 0.8 * mid);
  // The firmware's table barely changes between these SoCs (0.88 -> ~0.68 only above 0.9).
}

TEST(PlantRegen, EfficiencyMapCostsRegenAgainstTheTableCoefficient) {
  // With fade, blending and the BMS out of the way, only the map (and inverter) remain:
  // the plant still regenerates less at the motor than 0.88 x mechanical.
  const DriveCycle c = load_cycle("CYC_MANHATTAN");
  PlantParams p;
  p.brakes.regen_max_decel_m_s2 = 10;
  p.brakes.fade_end_m_s = 0;
  p.brakes.fade_start_m_s = 1e-3;
  p.bms.charge_current_vs_soc = Curve{{0, 1}, {2000, 2000}};
  VirtualBus bus(p, 0.5);
  double mech_regen = 0;
  MissionOptions o;
  o.layover_s = 0;
  Mission m(c, bus, o);
  while (m.step()) {
    const PlantState& s = bus.state();
    if (s.motor_torque_Nm < 0) mech_regen += -s.motor_torque_Nm * s.motor_speed_rad_s * 0.01;
  }
  const double eff = bus.energy().regen_at_motor / mech_regen;
  EXPECT_LT(eff, 0.87);
  EXPECT_GT(eff, 0.6);
}

TEST(PlantToml, BundledFilesLoadAndErrorsNameTheLine) {
  for (const char* f : {"mild_summer.toml", "winter.toml", "full_load.toml"}) {
    PlantParams p;
    std::string error;
    EXPECT_EQ(load_plant_file(std::string(BUSRANGE_DATA_DIR) + "/plant/" + f, p, error), Status::kOk) << error;
  }
  PlantParams p;
  std::string error;
  EXPECT_FALSE(parse_plant_toml("[plant]\nambient_C = 1\n[plant.aux]\nbogus = 2\n", "x.toml", "", p, error));
  EXPECT_EQ(error.rfind("x.toml:4:", 0), 0u) << error;
  EXPECT_FALSE(parse_plant_toml("[plant.brakes]\nfade_start_m_s = 0.5\n", "y.toml", "", p, error));
  EXPECT_NE(error.find("fade_start_m_s"), std::string::npos) << error;
  EXPECT_TRUE(parse_plant_toml("[plant]\nambient_C = -5\n", "z.toml", "", p, error)) << error;
  EXPECT_EQ(p.ambient_C, -5);
}

// Absurd finite values and NaN (issue 15): refused at the key's line, with the key and the bound.
TEST(PlantToml, AbsurdValuesAreRefusedAtTheirLine) {
  const struct {
    const char* text;
    const char* starts;
  } cases[] = {
      {"[plant]\nambient_C = nan\n", "p.toml:2:13: plant.ambient_C must be a finite number"},
      {"[plant]\nambient_C = 300\n", "p.toml:2:13: plant.ambient_C is implausible: within -50..60 degC"},
      {"[plant]\npayload_kg = 1e30\n", "p.toml:2:14: plant.payload_kg is implausible: within 0..max_payload_kg"},
      {"[plant.pack]\nheater_W = 1e30\n", "p.toml:2:12: plant.pack.heater_W is implausible: within 0..100 kW"},
      {"[plant.pack]\nheat_capacity_J_K = -1\n", "p.toml:2:21: plant.pack.heat_capacity_J_K is implausible"},
      {"[plant.pack]\nheater_on_C = 20\nheater_off_C = 10\n", "p.toml:2:15: plant.pack.heater_on_C is implausible"},
      {"[plant.motor]\ncopper_W_per_Nm2 = 0.5\n", "p.toml:2:20: plant.motor is implausible: the losses"},
      {"[plant.aux]\nheating_cop = 1e6\n", "p.toml:2:15: plant.aux.heating_cop is implausible"},
      {"[plant.bms]\ncharge_current_vs_soc = { x = [0, 100], y = [420, 0] }\n",
       "p.toml:2:25: plant.bms.charge_current_vs_soc is implausible: soc within 0..1"},
      {"[plant.bms]\ncharge_current_vs_soc = { x = [0, 1], y = [nan, 0] }\n",
       "p.toml:2:25: plant.bms.charge_current_vs_soc: every point must be a finite number"},
      {"[plant.route]\ngrade_vs_distance = { x = [0, 1000], y = [0, 5] }\n",  // percent, not a fraction
       "p.toml:2:21: plant.route.grade_vs_distance is implausible"},
      {"[plant.battery_current]\ngain_error = 3\n", "p.toml:2:14: plant.battery_current is implausible"},
      {"[plant.drive_mode]\ndrop_probability = 2\n", "p.toml:2:20: plant.drive_mode is implausible"},
  };
  for (const auto& c : cases) {
    PlantParams p;
    std::string error;
    EXPECT_FALSE(parse_plant_toml(c.text, "p.toml", "", p, error)) << c.text;
    EXPECT_EQ(error.rfind(c.starts, 0), 0u) << c.text << " gave: " << error;
  }
  EXPECT_TRUE(check_plant_params(PlantParams{}).key.empty()) << check_plant_params(PlantParams{}).key;
}

}  // namespace
}  // namespace busrange::sim
