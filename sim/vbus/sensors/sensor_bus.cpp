#include "sim/vbus/sensors/sensor_bus.hpp"

#include <cmath>

#include "dbc/busrange_dbc_bus.hpp"

namespace busrange::sim {
namespace bus = busrange::dbc::bus;
namespace {

enum Src { kBattCurrent, kMotorCurrent, kAuxCurrent, kDcDc, kPackMeter, kSpeed, kLimits, kTemperature, kBody, kRoute };

constexpr double kPeriod_s[SensorBus::kSources] = {
    bus::BMS_BattCurrent::kCycleTime_ms * 1e-3,   bus::TractionInverter_Current::kCycleTime_ms * 1e-3,
    bus::AuxInverter_Current::kCycleTime_ms * 1e-3, bus::DcDc_Voltage::kCycleTime_ms * 1e-3,
    bus::PackMeter_Measure::kCycleTime_ms * 1e-3, bus::VehicleSpeed::kCycleTime_ms * 1e-3,
    bus::BMS_Limits::kCycleTime_ms * 1e-3,        bus::BMS_Temperature::kCycleTime_ms * 1e-3,
    bus::Body_Status::kCycleTime_ms * 1e-3,       bus::Route_Command::kCycleTime_ms * 1e-3,
};

constexpr double kCellSpreadLow_C = 1.5;   // coldest cell below the mean (edge of the pack)
constexpr double kCellSpreadHigh_C = 2.5;  // hottest above it (busbar side)

}  // namespace

SensorBus::SensorBus(const SensorParams& p, LogMode mode, std::uint64_t seed, double step_s, std::int64_t epoch_us)
    : p_(p), mode_(mode), rng_(seed, 0x73656e736f7273ULL), step_s_(step_s), epoch_us_(epoch_us) {
  const bool drive = mode == LogMode::kDrive;
  for (int i = 0; i < kSources; ++i) {
    sources_[i].period_s = kPeriod_s[i];
    // Drive: each source starts at its own phase and samples its value late.
    sources_[i].next_due_s = drive ? rng_.uniform(0, kPeriod_s[i]) : 0.0;
    sources_[i].latency_s = drive ? rng_.uniform(0, p.drive.max_latency_ms * 1e-3) : 0.0;
  }
  history_.resize(static_cast<std::size_t>(p.drive.max_latency_ms * 1e-3 / step_s) + 2);
  key_history_.resize(history_.size(), KeyState::kOff);
  heap_.reserve(512);
}

std::size_t SensorBus::delayed(double latency_s) const {
  auto back = static_cast<std::uint64_t>(latency_s / step_s_ + 0.5);
  back = std::min<std::uint64_t>({back, steps_ - 1, history_.size() - 1});
  return static_cast<std::size_t>((steps_ - 1 - back) % history_.size());
}

bool SensorBus::transmits(int source, const PlantState& now, KeyState key) const {
  if (source == kBody) return true;  // the telematics gateway reports the key state always
  if (now.key_on) return true;
  const bool charging = now.charger_connected || now.charger_current_A > 0 || key == KeyState::kCharging;
  return charging && (source == kBattCurrent || source == kPackMeter || source == kLimits || source == kTemperature);
}

template <typename Msg>
void SensorBus::emit(const Msg& msg, int order, double t_s) {
  Pending p{};
  p.frame.id = Msg::kId;
  p.frame.extended = Msg::kExtended;
  p.frame.length = static_cast<std::uint8_t>(Msg::kLength);
  const Status st = bus::encode(msg, Span<std::uint8_t>(p.frame.data.data(), Msg::kLength));
  if (st != Status::kOk) ++saturations_;
  double t = t_s + order * 250e-6;  // frames of one tick follow each other on the bus
  if (mode_ == LogMode::kDrive) t += p_.drive.jitter_std_ms * 1e-3 * rng_.normal();
  p.frame.timestamp_us = epoch_us_ + static_cast<std::int64_t>(std::llround(std::max(0.0, t) * 1e6));
  p.seq = seq_++;
  heap_.push_back(p);
  std::push_heap(heap_.begin(), heap_.end(), [](const Pending& a, const Pending& b) {
    return a.frame.timestamp_us != b.frame.timestamp_us ? a.frame.timestamp_us > b.frame.timestamp_us : a.seq > b.seq;
  });
}

static_assert(static_cast<int>(KeyState::kRun) == static_cast<int>(bus::Body_Status::KeyStateValues::kRun) &&
                  static_cast<int>(KeyState::kCharging) == static_cast<int>(bus::Body_Status::KeyStateValues::kCharging),
              "KeyState follows the DBC's VAL_ table");

void SensorBus::sample(const PlantState& truth, const RouteInfo& route, KeyState key) {
  history_[steps_ % history_.size()] = truth;
  key_history_[steps_ % history_.size()] = key;
  ++steps_;
  now_s_ = truth.time_s;
  run_sources(truth, route, key);
}

void SensorBus::sample_held(const PlantState& truth, const RouteInfo& route, KeyState key, int steps,
                            double t_before_s) {
  const std::size_t ring = history_.size();
  for (int j = 1; j <= steps; ++j) {
    // The ring holds the held state once it has gone round (emit takes its time from now_s_).
    if (static_cast<std::size_t>(j) <= ring) {
      history_[steps_ % ring] = truth;
      key_history_[steps_ % ring] = key;
    }
    ++steps_;
    now_s_ = j == steps ? truth.time_s : t_before_s + j * step_s_;
    if (now_s_ + 1e-9 >= next_due_s_) run_sources(truth, route, key);  // else no source is due
  }
}

void SensorBus::run_sources(const PlantState& truth, const RouteInfo& route, KeyState key) {
  const bool drive = mode_ == LogMode::kDrive;
  const DriveImpairments& imp = p_.drive;
  int order = 0;
  for (int i = 0; i < kSources; ++i) {
    Source& src = sources_[i];
    if (now_s_ + 1e-9 < src.next_due_s) continue;
    // Next time: on the grid (dyno) or a wandering period (drive).
    const double period = drive ? kPeriod_s[i] * (1.0 + imp.rate_spread * (rng_.uniform() - 0.5)) : kPeriod_s[i];
    src.next_due_s = drive ? std::max(src.next_due_s + period, now_s_ + 0.5 * step_s_) : src.next_due_s + period;
    if (!transmits(i, truth, key)) continue;
    if (drive) {
      if (now_s_ < src.gap_until_s || rng_.chance(imp.drop_probability)) {
        ++dropped_;
        continue;
      }
      if (rng_.chance(imp.gaps_per_hour / 3600.0 * kPeriod_s[i])) {
        src.gap_until_s = now_s_ + rng_.uniform(imp.gap_min_s, imp.gap_max_s);
        ++dropped_;
        continue;
      }
    }
    const std::size_t at = delayed(src.latency_s);
    const PlantState& s = history_[at];
    switch (i) {
      case kBattCurrent: {
        bus::BMS_BattCurrent m{};
        m.BattCurrent_A = static_cast<float>(reading(p_.battery_current, s.battery_current_A));
        emit(m, order, now_s_);
        break;
      }
      case kMotorCurrent: {
        bus::TractionInverter_Current m{};
        m.MotorInverterCurrent_A = static_cast<float>(reading(p_.motor_current, s.motor_current_A));
        emit(m, order, now_s_);
        break;
      }
      case kAuxCurrent: {
        bus::AuxInverter_Current m{};
        m.AuxInverterCurrent_A = static_cast<float>(reading(p_.aux_current, s.aux_current_A));
        emit(m, order, now_s_);
        break;
      }
      case kDcDc: {
        bus::DcDc_Voltage m{};
        m.DcDcVoltage_V = static_cast<float>(reading(p_.dcdc_voltage, s.dcdc_voltage_V));
        emit(m, order, now_s_);
        break;
      }
      case kPackMeter: {
        bus::PackMeter_Measure m{};
        m.PackVoltage_V = static_cast<float>(reading(p_.pack_voltage, s.battery_voltage_V));
        m.PackAbsCurrent_A = static_cast<float>(std::abs(reading(p_.pack_abs_current, std::abs(s.battery_current_A))));
        emit(m, order, now_s_);
        break;
      }
      case kSpeed: {
        bus::VehicleSpeed m{};
        m.VehicleSpeed_kph = static_cast<float>(std::max(0.0, reading(p_.speed, s.speed_m_s)) * 3.6);
        emit(m, order, now_s_);
        break;
      }
      case kLimits: {  // the BMS's own numbers: no sensor error
        bus::BMS_Limits m{};
        m.BattDischargeLimit_A = static_cast<float>(s.max_discharge_current_A);
        m.BattChargeLimit_A = static_cast<float>(s.max_charge_current_A);
        emit(m, order, now_s_);
        break;
      }
      case kTemperature: {
        bus::BMS_Temperature m{};
        const double mean = reading(p_.pack_temp, s.pack_temp_C);
        m.BattTemp_degC = static_cast<float>(mean);
        m.BattTempMin_degC = static_cast<float>(mean - kCellSpreadLow_C);
        m.BattTempMax_degC = static_cast<float>(mean + kCellSpreadHigh_C);
        emit(m, order, now_s_);
        break;
      }
      case kBody: {
        bus::Body_Status m{};
        m.KeyState = static_cast<std::uint8_t>(key_history_[at]);  // 2 Run, 0 Off, 4 Charging
        m.AmbientTemp_degC = static_cast<float>(reading(p_.ambient_temp, s.ambient_C));
        emit(m, order, now_s_);
        break;
      }
      case kRoute: {
        bus::Route_Command m{};
        m.RouteId = route.route_id;
        m.RouteDistanceToGo_km = static_cast<float>(std::max(0.0, route.distance_to_go_m) * 1e-3);
        m.TripReset = route.trip_reset ? 1 : 0;
        emit(m, order, now_s_);
        break;
      }
      default:
        break;
    }
    ++sent_[i];
    ++order;
  }
  next_due_s_ = sources_[0].next_due_s;
  for (const Source& src : sources_) next_due_s_ = std::min(next_due_s_, src.next_due_s);
}

}  // namespace busrange::sim
