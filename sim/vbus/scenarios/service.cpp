#include "sim/vbus/scenarios/service.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "sim/vbus/scenarios/recorder.hpp"

namespace busrange::sim {
namespace {

constexpr int kMaxLaps = 100000;

[[noreturn]] void usage(const std::string& what) { throw ScenarioUsageError("service: " + what); }

// Each leg's passengers from their own stream: splitmix64 of (seed, day, leg).
std::uint64_t leg_seed(std::uint64_t seed, int day, std::size_t leg) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (1 + static_cast<std::uint64_t>(day) * 1024 + leg);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

int rest_steps(const ScenarioConfig& c, const ServiceOptions& o) {
  if (!(c.step_s > 0) || !std::isfinite(c.step_s)) usage("step_s must be > 0");
  const double k = o.rest_step_s / c.step_s;
  if (!std::isfinite(k) || k < 1 - 1e-9 || std::fabs(k - std::round(k)) > 1e-6 || k > 1e6) {
    usage("rest_step_s must be a whole multiple of step_s (1 to 1e6 of them)");
  }
  return static_cast<int>(std::llround(k));
}

void validate(const ScenarioConfig& c, const ServiceOptions& o) {
  if (o.days < 1 || o.days > 10000) usage("days must be 1 to 10000");
  if (o.day_legs.empty()) usage("no duty day: day_legs is empty");
  for (std::size_t d = 0; d < o.day_legs.size(); ++d) {
    if (o.day_legs[d].empty()) usage("day " + std::to_string(d) + " has no leg");
    for (const RouteLeg& l : o.day_legs[d]) {
      if (l.cycle == nullptr || !(l.cycle->duration_s() > 0)) usage("a leg of day " + std::to_string(d) + " has no cycle");
      if (l.laps < 1 || l.laps > kMaxLaps) usage("a leg's laps must be 1 to " + std::to_string(kMaxLaps));
    }
  }
  const auto finite_nonneg = [](double x) { return std::isfinite(x) && x >= 0; };
  if (!finite_nonneg(o.layover_s)) usage("layover_s must be finite and >= 0");
  if (!finite_nonneg(o.depot_rest_before_charge_s)) usage("depot_rest_before_charge_s must be finite and >= 0");
  if (!(std::isfinite(o.charger_kW) && o.charger_kW > 0)) usage("charger_kW must be finite and > 0");
  if (!(o.charge_to_soc > 0 && o.charge_to_soc <= 1)) usage("charge_to_soc must be in (0, 1]");
  if (!(std::isfinite(o.day_length_s) && o.day_length_s > 0)) usage("day_length_s must be finite and > 0");
  if (!(c.initial_soc > 0 && c.initial_soc <= 1)) usage("the initial SoC must be in (0, 1]");
  if (c.truth_every < 1) usage("truth_every must be >= 1");
}

class ServiceRun {
 public:
  ServiceRun(const ScenarioConfig& c, const ServiceOptions& o)
      : c_(c), o_(o), rest_k_(rest_steps(c, o)), bus_(c.plant, c.initial_soc), rec_(c, "service", true) {}

  ScenarioResult run() {
    const double initial = bus_.soc();
    for (int d = 0; d < o_.days; ++d) {
      ServiceDay day;
      day.day = d;
      const bool last = d + 1 == o_.days;
      duty(d, last, day);
      if (!last) depot_night(d, day);
      days_.push_back(day);
      total_laps_ += day.laps;
      if (day.reached_reserve && d != o_.reserve_day) break;
    }
    ScenarioResult r = rec_.finish(bus_, initial);
    r.laps = total_laps_;
    r.days = std::move(days_);
    return r;
  }

 private:
  MissionContext depot_context(int d, const ServiceDay& day, ServicePhase phase) const {
    MissionContext m;
    m.day = d;
    m.lap = day.laps;
    m.phase = phase;
    m.route_id = 0;
    m.passengers = 0;
    m.ecu_powered = phase == ServicePhase::kCharging && o_.ecu_awake_while_charging;
    return m;
  }

  void check_soc(int d) const {
    if (!(bus_.soc() > 0)) {
      throw ScenarioUsageError("service: the pack is empty on day " + std::to_string(d) +
                               " (fewer laps, a higher initial SoC or charge_to_soc)");
    }
  }

  void duty(int d, bool last, ServiceDay& day) {
    const std::vector<RouteLeg>& legs = o_.day_legs[std::min<std::size_t>(static_cast<std::size_t>(d), o_.day_legs.size() - 1)];
    const PlantParams& p = c_.plant;
    const bool to_reserve = (last && o_.last_day_to_reserve) || d == o_.reserve_day;
    const double reserve = p.vehicle.reserve_soc;
    double planned_m = 0;
    for (const RouteLeg& l : legs) planned_m += l.laps * l.cycle->distance_m();
    day.key_on_s = bus_.state().time_s;
    day.soc_at_key_on = bus_.soc();
    const double distance0 = bus_.state().distance_m;
    const std::uint64_t key_on_tick = tick_;
    int passengers = static_cast<int>(std::lround(p.vehicle.payload_kg / p.passenger_kg));  // the morning's
    bool at_reserve = to_reserve && !(bus_.soc() > reserve);
    for (std::size_t l = 0; l < legs.size() && !at_reserve; ++l) {
      const RouteLeg& leg = legs[l];
      MissionOptions mo;
      mo.step_s = c_.step_s;
      mo.laps = to_reserve && l + 1 == legs.size() ? kMaxLaps : leg.laps;
      mo.layover_s = o_.layover_s;
      mo.seed = leg_seed(c_.seed, d, l);
      mo.initial_passengers = passengers;
      Mission m(*leg.cycle, bus_, mo);
      RouteInfo route;
      const bool announce = o_.announce_route_changes && d != o_.unannounced_day;
      route.route_id = announce ? leg.route_id : legs.front().route_id;
      bool more = true;
      while (more) {
        const double t_before = bus_.state().time_s;
        more = m.step();
        ++tick_;
        check_soc(d);
        if (to_reserve && !(bus_.soc() > reserve)) {
          more = false;
          at_reserve = true;
        }
        MissionContext mc = m.context();
        mc.lap += day.laps;
        mc.day = d;
        mc.phase = mc.layover ? ServicePhase::kLayover : ServicePhase::kDuty;
        mc.route_id = leg.route_id;
        mc.ecu_powered = true;
        route.distance_to_go_m = planned_m - (bus_.state().distance_m - distance0);
        route.trip_reset = static_cast<double>(tick_ - key_on_tick) * c_.step_s <= 1.0 + 1e-9;
        rec_.step_held(bus_.state(), mc, route, KeyState::kRun, 1, t_before);
      }
      day.laps += m.context().lap;
      passengers = m.context().passengers;
    }
    day.reached_reserve = at_reserve;
    day.key_off_s = bus_.state().time_s;
    day.soc_at_key_off = bus_.soc();
    day.distance_m = bus_.state().distance_m - distance0;
  }

  // Key off, contactors open, no charger, until tick `until`: coarse steps of rest_k_.
  void rest(int d, const ServiceDay& day, ServicePhase phase, std::uint64_t until) {
    const MissionContext m = depot_context(d, day, phase);
    PlantInputs in;
    in.key_on = false;
    while (tick_ < until) {
      const int k = static_cast<int>(std::min<std::uint64_t>(static_cast<std::uint64_t>(rest_k_), until - tick_));
      const double t_before = bus_.state().time_s;
      bus_.step(in, k * c_.step_s);
      tick_ += static_cast<std::uint64_t>(k);
      rec_.step_held(bus_.state(), m, RouteInfo{}, KeyState::kOff, k, t_before);
    }
  }

  void depot_night(int d, ServiceDay& day) {
    const auto to_tick = [&](double t_s) { return static_cast<std::uint64_t>(std::llround(t_s / c_.step_s)); };
    const std::uint64_t next_key_on = to_tick((d + 1) * o_.day_length_s);
    const std::uint64_t charger_on = tick_ + to_tick(o_.depot_rest_before_charge_s);
    if (charger_on >= next_key_on) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "service: day %d's duty and depot rest end at %.0f s, not before the next key-on at %.0f s "
                    "(a longer day_length_s, fewer laps or a shorter depot rest)",
                    d, static_cast<double>(charger_on) * c_.step_s, static_cast<double>(next_key_on) * c_.step_s);
      throw ScenarioUsageError(buf);
    }
    bus_.set_payload_kg(0);  // everyone has left at the depot
    rest(d, day, ServicePhase::kDepotRest, charger_on);

    // The charger: at step_s (the BMS frames are on the bus), until the SoC, the BMS or the morning.
    const MissionContext m = depot_context(d, day, ServicePhase::kCharging);
    const KeyState key = o_.ecu_awake_while_charging ? KeyState::kCharging : KeyState::kOff;
    PlantInputs in;
    in.key_on = false;
    in.charger_connected = true;
    day.charge_start_s = bus_.state().time_s;
    const auto handshake_steps = static_cast<std::uint64_t>(std::llround(o_.charger_handshake_s / c_.step_s));
    const std::uint64_t connected_tick = tick_;
    const double charger_J0 = bus_.energy().charger;
    double charge_As = 0;
    for (;;) {
      if (bus_.soc() >= o_.charge_to_soc) {
        day.charge_end = "soc";
        break;
      }
      if (!(bus_.charge_limit_A(bus_.soc(), bus_.state().pack_temp_C) > 0)) {
        day.charge_end = "bms_limit";
        break;
      }
      if (tick_ >= next_key_on) {
        day.charge_end = "next_key_on";
        break;
      }
      const double t_before = bus_.state().time_s;
      // The connector's handshake (cable check, pre-charge) comes before any current.
      in.charger_power_W = tick_ - connected_tick < handshake_steps ? 0.0 : o_.charger_kW * 1e3;
      bus_.step(in, c_.step_s);
      ++tick_;
      charge_As -= bus_.state().battery_current_A * c_.step_s;
      rec_.step_held(bus_.state(), m, RouteInfo{}, key, 1, t_before);
    }
    day.charge_end_s = bus_.state().time_s;
    day.charger_kWh = (bus_.energy().charger - charger_J0) / 3.6e6;
    day.charge_Ah = charge_As / 3600.0;
    day.soc_after_charge = bus_.soc();
    rest(d, day, ServicePhase::kNightRest, next_key_on);
  }

  const ScenarioConfig& c_;
  const ServiceOptions& o_;
  const int rest_k_;
  VirtualBus bus_;
  Recorder rec_;
  std::uint64_t tick_ = 0;  // plant time in steps of c.step_s
  int total_laps_ = 0;
  std::vector<ServiceDay> days_;
};

}  // namespace

const char* to_string(ServicePhase p) {
  switch (p) {
    case ServicePhase::kDuty: return "duty";
    case ServicePhase::kLayover: return "layover";
    case ServicePhase::kDepotRest: return "depot_rest";
    case ServicePhase::kCharging: return "charging";
    case ServicePhase::kNightRest: return "night_rest";
  }
  return "?";
}

ScenarioResult run_service(const ScenarioConfig& c, const ServiceOptions& o) {
  validate(c, o);
  return ServiceRun(c, o).run();
}

}  // namespace busrange::sim
