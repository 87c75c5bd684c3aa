// Shared helpers for the virtual-bus tests.
#pragma once

#include <string>

#include <gtest/gtest.h>

#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/scenarios/mission.hpp"

namespace busrange::sim::test {

inline DriveCycle load_cycle(const std::string& name) {
  DriveCycle c;
  std::string error;
  EXPECT_EQ(load_drive_cycle(std::string(BUSRANGE_DATA_DIR) + "/cycles/advisor/" + name + ".csv", c, error),
            Status::kOk)
      << error;
  return c;
}

// One lap of a cycle through a plant, no layover.
inline PlantEnergy_J run_lap(const DriveCycle& cycle, const PlantParams& p, double soc, double* distance_m = nullptr,
                             VirtualBus* out = nullptr) {
  VirtualBus bus(p, soc);
  MissionOptions o;
  o.layover_s = 0;
  Mission m(cycle, bus, o);
  while (m.step()) {
  }
  if (distance_m) *distance_m = bus.state().distance_m;
  if (out) *out = bus;
  return bus.energy();
}

}  // namespace busrange::sim::test
