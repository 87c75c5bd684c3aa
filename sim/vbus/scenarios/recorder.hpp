// What a scenario produces, in one place for all of them (scenarios.cpp, service.cpp): the
// sensors' frames (to ScenarioConfig::on_frame and the CAN log), the hooks' steps
// (on_step) and the truth CSV (columns in docs/vbus.md). Internal to the scenarios library.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>

#include "hal/log/candump_writer.hpp"
#include "sim/vbus/scenarios/scenarios.hpp"

namespace busrange::sim {

class Recorder {
 public:
  // service_columns: the truth CSV gains day and phase (0..4, ServicePhase) after
  // true_remaining_range_km (the other columns as in every scenario).
  Recorder(const ScenarioConfig& c, const char* name, bool service_columns = false);

  // After each plant step of c.step_s, with its truth.
  void step(const PlantState& s, const MissionContext& m, const RouteInfo& route, double remaining_range_m) {
    sensors_.sample(s, route);
    record(s, m, remaining_range_m, 1);
  }
  // After a plant step of `steps` x c.step_s that began at t_before_s (a coarse rest step,
  // or one of c.step_s with steps = 1), Body_Status reporting `key`: the sensors see the state
  // held at each c.step_s within it, so every frame keeps its cycle time; the hook and the
  // truth see the step once (a truth row if a multiple of truth_every steps falls in it).
  void step_held(const PlantState& s, const MissionContext& m, const RouteInfo& route, KeyState key, int steps,
                 double t_before_s);

  ScenarioResult finish(const VirtualBus& bus, double initial_soc);

 private:
  void record(const PlantState& s, const MissionContext& m, double remaining_range_m, int steps);
  void write(const hal::CanFrame& f);

  const ScenarioConfig& c_;
  const char* name_;
  bool service_columns_;
  SensorBus sensors_;
  hal::CandumpWriter log_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> truth_;
  std::uint64_t steps_ = 0;  // in c.step_s
  std::uint64_t steps_per_hour_;
  ScenarioResult result_;
};

}  // namespace busrange::sim
