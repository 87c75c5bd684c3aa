#include "sim/vbus/scenarios/scenarios.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>

#include "sim/vbus/scenarios/mission.hpp"
#include "sim/vbus/scenarios/recorder.hpp"

namespace busrange::sim {
namespace {

constexpr double kDynoDuration_s = 1100.0;
constexpr std::uint16_t kRouteId = 42;

RouteInfo route_info(const VirtualBus& bus, double planned_m, std::uint16_t id) {
  RouteInfo r;
  r.route_id = id;
  r.distance_to_go_m = planned_m - bus.state().distance_m;
  r.trip_reset = bus.state().time_s <= 1.0;  // the first second of a trip
  return r;
}

}  // namespace

DriveCycle dyno_cycle() {
  // Idle, accelerate at 1 m/s^2, hold, coast (lift-off regen, ~0.4 m/s^2 with the
  // dyno's road load) to 2 m/s, brake to rest.
  const double speeds_kmh[] = {20, 30, 40, 50, 60, 70, 25, 35, 45, 55, 65, 80, 30, 50, 40, 60, 20};
  std::vector<CycleSample> s;
  double t = 0;
  const auto add = [&](double dt, double v) {
    t += dt;
    s.push_back({t, v, 0.0});
  };
  s.push_back({0.0, 0.0, 0.0});
  for (double kmh : speeds_kmh) {
    const double v0 = kmh / 3.6;
    if (t + 10 + v0 / 1.0 + 12 + (v0 - 2) / 0.4 + 2 / 1.2 + 8 > kDynoDuration_s) break;
    add(10, 0);
    add(v0 / 1.0, v0);
    add(12, v0);
    add((v0 - 2) / 0.4, 2);
    add(2 / 1.2, 0);
  }
  add(kDynoDuration_s - t, 0);
  return DriveCycle("dyno_coastdown", std::move(s));
}

ScenarioResult run_dyno(const ScenarioConfig& c) {
  const DriveCycle cycle = dyno_cycle();
  ScenarioConfig cfg = c;
  cfg.plant.vehicle.payload_kg = 0;  // the dyno bus is empty
  VirtualBus bus(cfg.plant, c.initial_soc);
  MissionOptions o;
  o.step_s = c.step_s;
  o.layover_s = 0;
  o.min_stop_s = 1e9;  // no doors on the dyno
  o.passengers = false;
  o.seed = c.seed;
  Mission m(cycle, bus, o);
  Recorder rec(cfg, "dyno");
  const double initial = bus.soc();
  bool more = true;
  while (more) {
    more = m.step();
    rec.step(bus.state(), m.context(), route_info(bus, 0, 0), -1);
  }
  ScenarioResult r = rec.finish(bus, initial);
  r.laps = 1;
  return r;
}

ScenarioResult run_drive(const ScenarioConfig& c, const DriveCycle& cycle, int laps, double layover_s) {
  VirtualBus bus(c.plant, c.initial_soc);
  MissionOptions o;
  o.step_s = c.step_s;
  o.laps = laps;
  o.layover_s = layover_s;
  o.seed = c.seed;
  Mission m(cycle, bus, o);
  Recorder rec(c, "drive");
  const double planned = laps * cycle.distance_m();
  const double initial = bus.soc();
  bool more = true;
  while (more) {
    more = m.step();
    rec.step(bus.state(), m.context(), route_info(bus, planned, kRouteId), -1);
  }
  ScenarioResult r = rec.finish(bus, initial);
  r.laps = laps;
  return r;
}

namespace {

// The range scenario's laps: `cycle`, or then_after_laps of it and then `then_cycle`.
class RangeMission {
 public:
  RangeMission(const DriveCycle& cycle, VirtualBus& bus, const MissionOptions& o, const DriveCycle* then_cycle,
               int then_after_laps)
      : bus_(bus), options_(o), then_cycle_(then_cycle) {
    MissionOptions first = o;
    if (then_cycle) first.laps = then_after_laps;
    first_.emplace(cycle, bus, first);
  }
  bool step() {
    if (!second_) {
      if (first_->step()) return true;
      if (!then_cycle_) return false;
      MissionOptions second = options_;
      second.seed = options_.seed + 1;  // its own passengers
      laps_before_ = first_->context().lap;
      second_.emplace(*then_cycle_, bus_, second);
      return true;
    }
    return second_->step();
  }
  MissionContext context() const {
    if (!second_) return first_->context();
    MissionContext c = second_->context();
    c.lap += laps_before_;
    return c;
  }

 private:
  VirtualBus& bus_;
  MissionOptions options_;
  const DriveCycle* then_cycle_;
  std::optional<Mission> first_, second_;
  int laps_before_ = 0;
};

}  // namespace

ScenarioResult run_range(const ScenarioConfig& c, const DriveCycle& cycle, double layover_s,
                         const DriveCycle* then_cycle, int then_after_laps) {
  const double reserve = c.plant.vehicle.reserve_soc;
  if (!(c.initial_soc > reserve)) throw ScenarioError("the start SoC must be above the reserve SoC");
  if (then_cycle && then_after_laps <= 0) throw ScenarioError("a route change needs then_after_laps > 0");
  constexpr int kMaxLaps = 100000;
  MissionOptions o;
  o.step_s = c.step_s;
  o.laps = kMaxLaps;
  o.layover_s = layover_s;
  o.seed = c.seed;
  // Pass 1: where the reserve is reached. Pass 2 repeats it exactly (same seed), now
  // knowing the true remaining range at every step.
  double range_m = 0;
  {
    VirtualBus bus(c.plant, c.initial_soc);
    RangeMission m(cycle, bus, o, then_cycle, then_after_laps);
    while (m.step() && bus.soc() > reserve) {
    }
    range_m = bus.state().distance_m;
  }
  VirtualBus bus(c.plant, c.initial_soc);
  RangeMission m(cycle, bus, o, then_cycle, then_after_laps);
  Recorder rec(c, "range");
  const double initial = bus.soc();
  bool more = true;
  while (more) {
    more = m.step() && bus.soc() > reserve;
    rec.step(bus.state(), m.context(), route_info(bus, range_m, kRouteId), range_m - bus.state().distance_m);
  }
  ScenarioResult r = rec.finish(bus, initial);
  r.true_range_km = range_m * 1e-3;
  r.laps = m.context().lap;
  return r;
}

ScenarioResult run_charge(const ScenarioConfig& c, double charge_s, double charger_kW) {
  VirtualBus bus(c.plant, c.initial_soc);
  Recorder rec(c, "charge");
  const double initial = bus.soc();
  MissionContext ctx;
  // Arrive at the depot, key off, plug in, charge, unplug, key on again.
  struct Phase {
    double duration_s;
    bool key_on;
    double charger_W;
  };
  const Phase phases[] = {{60, true, 0}, {120, false, 0}, {charge_s, false, charger_kW * 1e3}, {60, false, 0},
                          {60, true, 0}};
  for (const Phase& ph : phases) {
    PlantInputs in;
    in.key_on = ph.key_on;
    in.charger_power_W = ph.charger_W;
    const auto steps = static_cast<std::uint64_t>(std::llround(ph.duration_s / c.step_s));
    for (std::uint64_t k = 0; k < steps; ++k) {
      bus.step(in, c.step_s);
      RouteInfo route;
      route.trip_reset = bus.state().time_s <= 1.0;
      rec.step(bus.state(), ctx, route, -1);
    }
  }
  return rec.finish(bus, initial);
}

}  // namespace busrange::sim
