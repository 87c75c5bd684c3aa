// The regen block chosen at run time: the table (PBM) or a network (PIML) held to the
// physical envelope, and the inputs the network sees, which training must see too.
#include "firmware/model/regen_block.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "firmware/model/bus_model.hpp"
#include "firmware/nn/shape.hpp"

using busrange::VehicleParams;
using namespace busrange::model;

namespace {
const VehicleParams kBus{};

// A regen block that records what the model passes it and answers like the table.
struct RecordingRegen {
  explicit RecordingRegen(const VehicleParams& p) : table(p) {}
  double electric_power_W(const RegenInputs<double>& in) const {
    calls.push_back(in);
    return table.electric_power_W(in);
  }
  RegenEfficiencyTable<double> table;
  mutable std::vector<RegenInputs<double>> calls;
};

// A stand-in network with the interface of nn::Mlp: returns a set value and keeps its input.
template <std::size_t N>
struct FixedNetwork {
  using NetShape = busrange::nn::Shape<N, 1>;
  using Input = std::array<double, N>;
  std::array<double, 1> predict(const Input& x) const {
    last = x;
    ++calls;
    return {value};
  }
  double value = 0.0;
  mutable Input last{};
  mutable int calls = 0;
};

RegenInputs<double> braking(double torque_Nm, double speed_rad_s) {
  return RegenInputs<double>{torque_Nm, speed_rad_s, 0.9, 0.6, 12.0};
}
}  // namespace

TEST(RegenBlock, ExtractionGivesTheInputsTheModelPasses) {
  const BusModel<double, RecordingRegen> model(kBus, RecordingRegen(kBus));
  int regen_points = 0;
  for (double v : {2.0, 6.0, 11.0, 17.0}) {
    for (double a : {-0.25, -0.8, -1.6, -3.0}) {
      for (double soc : {0.3, 0.9}) {
        ModelInputs<double> in;
        in.speed_m_s = v;
        in.accel_m_s2 = a;
        in.grade = 0.01;
        in.aux_power_W = 4000.0;
        in.battery_temperature_C = 7.5;
        model.regen().calls.clear();
        static_cast<void>(model.step(in, soc));
        bool in_regen = false;
        const RegenInputs<double> x = model.regen_inputs(in, soc, &in_regen);
        ASSERT_EQ(in_regen, !model.regen().calls.empty()) << v << " " << a;
        if (!in_regen) continue;
        ++regen_points;
        const RegenInputs<double>& first = model.regen().calls.front();  // before any charge-limit scaling
        EXPECT_EQ(x.motor_torque_Nm, first.motor_torque_Nm);
        EXPECT_EQ(x.motor_speed_rad_s, first.motor_speed_rad_s);
        EXPECT_EQ(x.willans_efficiency, first.willans_efficiency);
        EXPECT_EQ(x.soc, first.soc);
        EXPECT_EQ(x.battery_temperature_C, 7.5);
        EXPECT_EQ(first.battery_temperature_C, 7.5);
      }
    }
  }
  EXPECT_GE(regen_points, 24);
}

TEST(RegenBlock, TractionIsNotRegen) {
  const BusModel<double> model(kBus);
  bool in_regen = true;
  const RegenInputs<double> x = model.regen_inputs({10.0, 0.5, 0.0, 0.0, 3000.0}, 0.5, &in_regen);
  EXPECT_FALSE(in_regen);
  EXPECT_EQ(x.motor_torque_Nm, 0.0);
}

TEST(RegenBlock, FeaturesInTheNetworksOrder) {
  const RegenInputs<double> in{-300.0, 200.0, 0.93, 0.55, -4.0};
  const auto three = regen_features<double, 3>(in);
  EXPECT_EQ(three, (std::array<double, 3>{-300.0, 200.0, 0.93}));
  const auto five = regen_features<double, 5>(in);
  EXPECT_EQ(five, (std::array<double, 5>{-300.0, 200.0, 0.93, 0.55, -4.0}));
}

TEST(RegenBlock, WithoutANetworkItIsTheTable) {
  const RegenBlock<double> block(kBus);
  const RegenEfficiencyTable<double> table(kBus);
  EXPECT_EQ(block.mode(), RegenMode::kTable);
  const RegenInputs<double> in = braking(-500.0, 150.0);
  EXPECT_EQ(block.electric_power_W(in), table.electric_power_W(in));
}

TEST(RegenBlock, TheNetworkInsideTheEnvelopePassesUnchanged) {
  FixedNetwork<5> net;
  net.value = -40000.0;  // mech = -500 * 150 = -75 kW
  const RegenBlock<double> block(kBus, regen_network_ref<double>(net));
  EXPECT_EQ(block.mode(), RegenMode::kNetwork);
  EXPECT_EQ(block.electric_power_W(braking(-500.0, 150.0)), -40000.0);
  EXPECT_EQ(net.last, (std::array<double, 5>{-500.0, 150.0, 0.9, 0.6, 12.0}));
  EXPECT_EQ(block.counters().envelope_clamps, 0u);
}

TEST(RegenBlock, TheNetworkIsHeldToTheEnvelope) {
  FixedNetwork<3> net;
  const RegenBlock<double> block(kBus, regen_network_ref<double>(net));
  net.value = -90000.0;  // more than the mechanical power
  EXPECT_EQ(block.electric_power_W(braking(-500.0, 150.0)), -75000.0);
  net.value = 2000.0;  // the wrong sign: the machine would motor
  EXPECT_EQ(block.electric_power_W(braking(-500.0, 150.0)), 0.0);
  EXPECT_EQ(block.counters().envelope_clamps, 2u);
}

TEST(RegenBlock, ANonFiniteOutputFallsBackToTheTable) {
  FixedNetwork<3> net;
  const RegenBlock<double> block(kBus, regen_network_ref<double>(net));
  const RegenEfficiencyTable<double> table(kBus);
  const RegenInputs<double> in = braking(-500.0, 150.0);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity()}) {
    net.value = bad;
    EXPECT_EQ(block.electric_power_W(in), table.electric_power_W(in));
  }
  EXPECT_EQ(block.counters().non_finite, 2u);
}

TEST(RegenBlock, TheNetworkIsNotAskedInTraction) {
  FixedNetwork<3> net;
  net.value = -1.0;
  const RegenBlock<double> block(kBus, regen_network_ref<double>(net));
  const BusModel<double> model(kBus, block);
  static_cast<void>(model.step({10.0, 0.5, 0.0, 0.0, 3000.0}, 0.5));
  EXPECT_EQ(net.calls, 0);
  const ModelOutputs<double> o = model.step({10.0, -1.0, 0.0, 0.0, 3000.0}, 0.5);
  EXPECT_EQ(net.calls, 1);
  EXPECT_EQ(o.em_power_W, -1.0);
}

// RegenHold: the block is asked again only when its operating point moves; the SoC's drift
// within kSocStep (0.01 pp: more than 100 ms of regen moves it) is held.
TEST(RegenHold, AsksTheBlockOnlyWhenTheOperatingPointMoves) {
  const RecordingRegen block(kBus);
  RegenHold<double> hold;
  RegenInputs<double> in = braking(-500.0, 150.0);
  const double first = hold.electric_power_W(block, in);
  EXPECT_EQ(first, block.table.electric_power_W(in));
  for (int k = 0; k < 9; ++k) {  // the ticks until the next speed sample, the SoC drifting
    in.soc += 0.5e-5;
    EXPECT_EQ(hold.electric_power_W(block, in), first);
  }
  EXPECT_EQ(block.calls.size(), 1u);
  EXPECT_EQ(hold.evaluations(), 1u);
  // Each input moving asks again, with the new inputs.
  const auto moved = [&](RegenInputs<double> x) {
    const std::size_t before = block.calls.size();
    static_cast<void>(hold.electric_power_W(block, x));
    return block.calls.size() == before + 1 && block.calls.back().motor_torque_Nm == x.motor_torque_Nm &&
           block.calls.back().soc == x.soc;
  };
  RegenInputs<double> x = in;
  x.motor_torque_Nm = -480.0;
  EXPECT_TRUE(moved(x));
  x.motor_speed_rad_s = 149.0;
  EXPECT_TRUE(moved(x));
  x.willans_efficiency = 0.91;
  EXPECT_TRUE(moved(x));
  x.battery_temperature_C = 13.0;
  EXPECT_TRUE(moved(x));
  x.soc += 1.5e-4;  // past kSocStep
  EXPECT_TRUE(moved(x));
  EXPECT_FALSE(moved(x));  // and then held again
  // A NaN input is never held: asked every time.
  x.motor_torque_Nm = std::numeric_limits<double>::quiet_NaN();
  const std::size_t before = block.calls.size();
  static_cast<void>(hold.electric_power_W(block, x));
  static_cast<void>(hold.electric_power_W(block, x));
  EXPECT_EQ(block.calls.size(), before + 2);
}

// Through the model: a braking bus between two speed samples (speed and acceleration held,
// the SoC counting down) asks its network once, and gets the same step as without the hold.
TEST(RegenHold, TheModelsStepWithAndWithoutTheHold) {
  const BusModel<double, RecordingRegen> model(kBus, RecordingRegen(kBus));
  RegenHold<double> hold;
  ModelInputs<double> in;
  in.speed_m_s = 9.0;
  in.accel_m_s2 = -1.2;
  in.aux_power_W = 6000.0;
  double soc = 0.6;
  for (int k = 0; k < 10; ++k, soc -= 2e-6) {
    in.aux_power_W += 10.0;  // the aux moves every tick: not a regen input
    const ModelOutputs<double> held = model.step(in, soc, &hold);
    const ModelOutputs<double> plain = model.step(in, soc);
    EXPECT_NEAR(held.battery_current_A, plain.battery_current_A, 1e-9);  // the table is flat in SoC here
    EXPECT_EQ(held.aux_power_W, plain.aux_power_W);
  }
  EXPECT_EQ(hold.evaluations(), 1u);
}
