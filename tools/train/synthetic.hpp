// A synthetic regen-like data set for the trainer's tests, the parity tests and the
// benchmarks, until `busrange extract` makes one from dyno logs (docs/nn.md).
//
// Operating points: motor speed omega uniform in [10, 440] rad/s, regen torque
// T = -u T_max(omega) with u uniform in [0.02, 1] and T_max = min(1400 Nm, 160 kW / omega)
// (the machine's envelope, Figure 5). Inputs theta = [T, omega, eta_EM] with a smooth
// Willans-like eta_EM = 0.95 |T| / (|T| + 8 Nm). Output
//   P_EM = T omega eta_EM g,  g = 0.92 - 0.25 (omega / 440 - 0.45)^2 - 0.08 |T| / 1400
// (W, <= 0): a speed- and torque-dependent loss the efficiency table does not know.
// + - * / only, so a seed gives the same samples everywhere.
#pragma once

#include <cstddef>
#include <cstdint>

#include "tools/train/dataset.hpp"

namespace busrange::train {

double synthetic_machine_efficiency(double torque_Nm);
double synthetic_regen_power_W(double torque_Nm, double speed_rad_s);

// n samples with 3 inputs (T_diff Nm, omega_diff rad/s, eta_EM) and 1 output (P_EM W);
// noise_W > 0 adds Irwin-Hall normal noise of that standard deviation to the output.
Dataset synthetic_regen_dataset(std::size_t n, std::uint64_t seed, double noise_W = 0.0);

}  // namespace busrange::train
