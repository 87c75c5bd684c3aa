#include "tools/train/synthetic.hpp"

#include "sim/vbus/sensors/random.hpp"

namespace busrange::train {

double synthetic_machine_efficiency(double torque_Nm) {
  const double t = torque_Nm < 0 ? -torque_Nm : torque_Nm;
  return 0.95 * t / (t + 8.0);
}

double synthetic_regen_power_W(double torque_Nm, double speed_rad_s) {
  const double t = torque_Nm < 0 ? -torque_Nm : torque_Nm;
  const double s = speed_rad_s / 440.0 - 0.45;
  const double g = 0.92 - 0.25 * s * s - 0.08 * t / 1400.0;
  return torque_Nm * speed_rad_s * synthetic_machine_efficiency(torque_Nm) * g;
}

Dataset synthetic_regen_dataset(std::size_t n, std::uint64_t seed, double noise_W) {
  sim::Pcg32 rng(seed, 0x5eed5eedULL);
  Dataset d(3, 1);
  d.x.reserve(3 * n);
  d.y.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double speed = rng.uniform(10.0, 440.0);
    const double t_max = 160000.0 / speed < 1400.0 ? 160000.0 / speed : 1400.0;
    const double torque = -rng.uniform(0.02, 1.0) * t_max;
    const double in[3] = {torque, speed, synthetic_machine_efficiency(torque)};
    double out = synthetic_regen_power_W(torque, speed);
    if (noise_W > 0) out += rng.normal(0.0, noise_W);
    d.add(in, &out);
  }
  return d;
}

}  // namespace busrange::train
