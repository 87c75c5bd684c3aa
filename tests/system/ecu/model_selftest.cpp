// The float model on a fixed input sequence, hashed bit for bit. Built twice: for the
// host and as a Cortex-M4F image run under QEMU. The two hashes must be equal: float
// results are bit-exact across targets (-ffp-contract=off, no libm, sqrt only).
#include <cstdint>
#include <cstring>

#include "firmware/model/bus_model.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "tests/system/ecu/selftest_io.hpp"

namespace {

// A drive made of integer arithmetic only: 60 s cycles of accelerate, cruise, coast,
// brake, stand, on a grade that changes sign every cycle.
busrange::model::ModelInputs<float> input_at(int k) {
  const int t = k % 6000;  // 10 ms steps in a 60 s cycle
  float accel = 0.0f;
  if (t < 1500) accel = 1.0f;
  else if (t < 3000) accel = 0.0f;
  else if (t < 3500) accel = -0.2f;
  else if (t < 4500) accel = -1.4f;
  busrange::model::ModelInputs<float> in;
  in.accel_m_s2 = accel;
  in.grade = (k / 6000) % 2 ? 0.02f : -0.015f;
  in.wind_m_s = -2.0f;
  in.aux_power_W = 6000.0f;
  return in;
}

int run() {
  const busrange::model::BusModel<float> bus(busrange::kXcelsiorCharge40);
  busrange::numerics::CoulombCounter<float> charge(busrange::kXcelsiorCharge40.capacity_As(), 0.9);
  float speed = 0.0f;
  std::uint32_t h = 2166136261u;
  for (int k = 0; k < 60000; ++k) {  // 10 simulated minutes
    auto in = input_at(k);
    in.speed_m_s = speed;
    const auto out = bus.step(in, charge.soc());
    charge.add(out.battery_current_A, 0.01f);
    speed = speed + out.accel_m_s2 * 0.01f;
    if (speed < 0.0f) speed = 0.0f;
    h = hash_value(h, out.battery_current_A);
    h = hash_value(h, out.battery_voltage_V);
    h = hash_value(h, out.motor_torque_Nm);
    h = hash_value(h, out.flags);
  }
  h = hash_value(h, charge.counts());
  char line[] = "model-float-hash: 00000000\n";
  for (int i = 0; i < 8; ++i) line[18 + i] = "0123456789abcdef"[(h >> (28 - 4 * i)) & 0xF];
  write_text(line);
  return 0;
}

}  // namespace

#if defined(__arm__)
extern "C" int ecu_main() { return run(); }
#else
int main() { return run(); }
#endif
