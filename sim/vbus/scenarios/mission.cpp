#include "sim/vbus/scenarios/mission.hpp"

#include <algorithm>
#include <cmath>

namespace busrange::sim {

std::vector<Stop> find_stops(const DriveCycle& cycle, double min_stop_s) {
  std::vector<Stop> stops;
  const auto& s = cycle.samples();
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i].speed_m_s > 0) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < s.size() && s[j + 1].speed_m_s <= 0) ++j;
    if (s[j].time_s - s[i].time_s >= min_stop_s) stops.push_back({s[i].time_s, s[j].time_s});
    i = j + 1;
  }
  return stops;
}

Mission::Mission(const DriveCycle& cycle, VirtualBus& bus, const MissionOptions& options)
    : cycle_(cycle), bus_(bus), options_(options), stops_(find_stops(cycle, options.min_stop_s)),
      rng_(options.seed, 0x6d697373696f6eULL) {
  const PlantParams& p = bus.params();
  driver_.lag_s = p.driver_lag_s;
  driver_.max_accel_m_s2 = p.driver_max_accel_m_s2;
  driver_.max_decel_m_s2 = p.brakes.max_decel_m_s2;
  ctx_.passengers = static_cast<int>(std::lround(p.vehicle.payload_kg / p.passenger_kg));
  if (options.initial_passengers >= 0) {
    ctx_.passengers = options.initial_passengers;
    bus_.set_payload_kg(ctx_.passengers * p.passenger_kg);
  }
}

void Mission::at_door_opening() {
  const PlantParams& p = bus_.params();
  bus_.use_air_l(p.aux.air_per_door_cycle_l);
  if (!options_.passengers) return;
  const int capacity = static_cast<int>(p.vehicle.max_payload_kg / p.passenger_kg);
  // Everyone leaves at the terminus; along the route about a fifth alight.
  const int alight = ctx_.layover ? ctx_.passengers : rng_.binomial(ctx_.passengers, 0.2);
  const int board = rng_.binomial(20, p.mean_boarding_per_stop / 20.0);
  ctx_.passengers = std::min(capacity, std::max(0, ctx_.passengers - alight + board));
  bus_.set_payload_kg(ctx_.passengers * p.passenger_kg);
}

bool Mission::step() {
  if (ctx_.lap >= options_.laps) return false;
  const double dt = options_.step_s;
  const double t = cycle_.start_time_s() + lap_time_s_;
  ctx_.layover = lap_time_s_ >= cycle_.duration_s();
  const CycleSample here = cycle_.at(t);
  ctx_.cycle_speed_m_s = ctx_.layover ? 0.0 : here.speed_m_s;
  // The driver aims at where the cycle is now; the lag makes the bus trail it.
  const PlantState& s = bus_.state();
  in_.accel_request_m_s2 = driver_.accel_request(ctx_.cycle_speed_m_s, s.speed_m_s);
  in_.layover = ctx_.layover;
  bool doors = false;
  if (ctx_.layover) {
    doors = s.speed_m_s <= 0 && lap_time_s_ >= cycle_.duration_s() + 2.0 &&
            lap_time_s_ < lap_duration_s() - 5.0;
  } else {
    ctx_.stop_index = 0;
    for (const Stop& st : stops_) {
      if (t >= st.end_s) ++ctx_.stop_index;
      if (t >= st.start_s + 1.0 && t < st.end_s - 1.0 && s.speed_m_s <= 0) doors = true;
    }
  }
  if (doors && !doors_were_open_) at_door_opening();
  doors_were_open_ = doors;
  in_.doors_open = doors;
  bus_.step(in_, dt);
  ++steps_in_lap_;
  lap_time_s_ = static_cast<double>(steps_in_lap_) * dt;  // no drift over a long run
  if (lap_time_s_ >= lap_duration_s() - 0.5 * dt) {
    ++ctx_.lap;
    lap_time_s_ = 0;
    steps_in_lap_ = 0;
    ctx_.stop_index = 0;
  }
  return ctx_.lap < options_.laps;
}

}  // namespace busrange::sim
