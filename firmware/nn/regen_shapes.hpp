// The regen network's inputs and the two sizes the project builds (docs/nn.md).
//
// The regen block (firmware/model/regen.hpp) will call the network with the thesis's
// theta = [T_diff, omega_diff, eta_EM] (Figure 11), normalised by the constants that
// travel with the weights, and read P_EM (W, <= 0 in regen) from its one output.
// T_diff is the motor torque (the machine drives the differential directly) and
// omega_diff the motor speed. A network that also takes SoC and battery temperature
// (inputs 4 and 5) is another Shape, with kInputs = 5; the input order below stays.
#pragma once

#include <cstddef>

#include "firmware/nn/shape.hpp"

namespace busrange::nn {

enum RegenInput : std::size_t {
  kRegenTorque = 0,             // T_diff (Nm), < 0 in regen
  kRegenSpeed = 1,              // omega_diff (rad/s)
  kRegenMachineEfficiency = 2,  // eta_EM of the Willans line at the operating point
  kRegenSoc = 3,                // optional
  kRegenBatteryTemperature = 4, // optional (degC)
};
inline constexpr std::size_t kRegenPowerOutput = 0;  // P_EM (W)

// The compact default: best test RMSE per MAC on the synthetic regen map (docs/nn.md).
using RegenCompactShape = Shape<3, 16, 16, 1>;
// The thesis's network (Table 4): fully connected layers [100, 250, 200, 100].
using RegenThesisShape = Shape<3, 100, 250, 200, 100, 1>;
// The same with the extended inputs (theta + SoC + battery temperature): the thesis's
// inputs cannot see the BMS charge limit, which depends on both.
using RegenCompactExtendedShape = Shape<5, 16, 16, 1>;
// theta + SoC: the bundled network (docs/nn.md: a temperature input needs training data
// that vary the temperature; the BMS's measured charge limit carries it in the model).
using RegenCompactSocShape = Shape<4, 16, 16, 1>;
using RegenThesisExtendedShape = Shape<5, 100, 250, 200, 100, 1>;

}  // namespace busrange::nn
