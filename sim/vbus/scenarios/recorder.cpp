#include "sim/vbus/scenarios/recorder.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace busrange::sim {

Recorder::Recorder(const ScenarioConfig& c, const char* name, bool service_columns)
    : c_(c), name_(name), service_columns_(service_columns),
      sensors_(c.plant.sensors, c.mode, c.seed, c.step_s, c.epoch_us), truth_(nullptr, &std::fclose),
      steps_per_hour_(static_cast<std::uint64_t>(std::llround(3600.0 / c.step_s))) {
  if (!c.log_path.empty() && log_.open(c.log_path) != Status::kOk) {
    throw ScenarioError("cannot write the CAN log: " + log_.error());
  }
  if (!c.truth_path.empty()) {
    truth_.reset(std::fopen(c.truth_path.c_str(), "w"));
    if (!truth_) throw ScenarioError("cannot write " + c.truth_path + ": " + std::strerror(errno));
    std::setvbuf(truth_.get(), nullptr, _IOFBF, 1 << 16);
    std::fputs("time_s,cycle_speed_m_s,speed_m_s,accel_m_s2,distance_m,grade,battery_current_A,"
               "motor_current_A,aux_current_A,charger_current_A,battery_voltage_V,ocv_V,soc,pack_temp_C,"
               "motor_temp_C,ambient_C,aux_power_W,hvac_power_W,compressor_power_W,heater_power_W,payload_kg,"
               "passengers,doors_open,key_on,max_charge_current_A,max_discharge_current_A,motor_torque_Nm,"
               "motor_speed_rad_s,friction_force_N,lap,stop,layover,true_remaining_range_km",
               truth_.get());
    std::fputs(service_columns ? ",day,phase\n" : "\n", truth_.get());
  }
}

void Recorder::step_held(const PlantState& s, const MissionContext& m, const RouteInfo& route, KeyState key,
                         int steps, double t_before_s) {
  if (steps <= 1) {
    sensors_.sample(s, route, key);
  } else {
    sensors_.sample_held(s, route, key, steps, t_before_s);
  }
  record(s, m, -1, std::max(1, steps));
}

void Recorder::record(const PlantState& s, const MissionContext& m, double remaining_range_m, int steps) {
  sensors_.drain(false, [this](const hal::CanFrame& f) { write(f); });
  if (c_.on_step) c_.on_step(s, m, remaining_range_m);
  result_.min_voltage_V = steps_ == 0 ? s.battery_voltage_V : std::min(result_.min_voltage_V, s.battery_voltage_V);
  result_.max_current_A = std::max(result_.max_current_A, s.battery_current_A);
  result_.min_current_A = std::min(result_.min_current_A, s.battery_current_A);
  const auto n = static_cast<std::uint64_t>(steps);
  // Does a multiple of `every` fall in [steps_, steps_ + n)? (n = 1: steps_ % every == 0.)
  const auto crosses = [&](std::uint64_t every) { return steps_ % every == 0 || steps_ / every != (steps_ + n - 1) / every; };
  if (truth_ && crosses(static_cast<std::uint64_t>(c_.truth_every))) {
    char range[32] = "";
    if (remaining_range_m >= 0) std::snprintf(range, sizeof range, "%.4f", remaining_range_m * 1e-3);
    std::fprintf(truth_.get(),
                 "%.2f,%.4f,%.4f,%.4f,%.3f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.7f,%.3f,%.3f,%.2f,%.1f,%.1f,"
                 "%.1f,%.1f,%.1f,%d,%d,%d,%.2f,%.2f,%.2f,%.3f,%.1f,%d,%d,%d,%s",
                 s.time_s, m.cycle_speed_m_s, s.speed_m_s, s.accel_m_s2, s.distance_m, s.grade, s.battery_current_A,
                 s.motor_current_A, s.aux_current_A, s.charger_current_A, s.battery_voltage_V, s.ocv_V, s.soc,
                 s.pack_temp_C, s.motor_temp_C, s.ambient_C, s.aux_power_W, s.hvac_power_W, s.compressor_power_W,
                 s.heater_power_W, s.payload_kg, m.passengers, s.doors_open ? 1 : 0, s.key_on ? 1 : 0,
                 s.max_charge_current_A, s.max_discharge_current_A, s.motor_torque_Nm, s.motor_speed_rad_s,
                 s.friction_force_N, m.lap, m.stop_index, m.layover ? 1 : 0, range);
    if (service_columns_) {
      std::fprintf(truth_.get(), ",%d,%d\n", m.day, static_cast<int>(m.phase));
    } else {
      std::fputc('\n', truth_.get());
    }
    ++result_.truth_rows;
  }
  const std::uint64_t before = steps_;
  steps_ += n;
  if (c_.progress && before / steps_per_hour_ != steps_ / steps_per_hour_) {
    std::fprintf(stderr, "busrange vbus %s: %.0f h simulated, %.1f km, SoC %.4f\n", name_, s.time_s / 3600.0,
                 s.distance_m * 1e-3, s.soc);
  }
}

ScenarioResult Recorder::finish(const VirtualBus& bus, double initial_soc) {
  sensors_.drain(true, [this](const hal::CanFrame& f) { write(f); });
  if (log_.is_open() && log_.close() != Status::kOk) throw ScenarioError(log_.error());
  if (truth_) {
    if (std::fflush(truth_.get()) != 0 || std::ferror(truth_.get())) {
      throw ScenarioError("writing " + c_.truth_path + " failed: " + std::strerror(errno));
    }
    truth_.reset();
  }
  ScenarioResult& r = result_;
  r.scenario = name_;
  r.duration_s = bus.state().time_s;
  r.distance_m = bus.state().distance_m;
  r.initial_soc = initial_soc;
  r.final_soc = bus.soc();
  r.energy = bus.energy();
  for (int i = 0; i < SensorBus::kSources; ++i) r.frames += sensors_.frames_sent(i);
  r.frames_dropped = sensors_.frames_dropped();
  return r;
}

void Recorder::write(const hal::CanFrame& f) {
  if (c_.on_frame) c_.on_frame(f);
  if (log_.is_open() && log_.write(f, "can0") != Status::kOk) throw ScenarioError(log_.error());
}

}  // namespace busrange::sim
