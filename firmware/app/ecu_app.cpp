#include "firmware/app/ecu_app.hpp"

#include <limits>

#include "firmware/app/ecu_table.hpp"
#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/common/version.hpp"

namespace busrange::app {

namespace bus = dbc::bus;
using estimator::Signal;

namespace {

constexpr bool ok(dbc::Validity v) { return v == dbc::Validity::kValid; }

// The Est_* messages' cycle times, in EcuApp::Output order.
constexpr std::uint32_t kCycle_ms[] = {bus::Est_Soc::kCycleTime_ms,    bus::Est_Energy::kCycleTime_ms,
                                       bus::Est_Consumption::kCycleTime_ms, bus::Est_Range::kCycleTime_ms,
                                       bus::Est_Route::kCycleTime_ms,  bus::Est_Status::kCycleTime_ms,
                                       bus::Est_FaultCounters::kCycleTime_ms, bus::Est_Version::kCycleTime_ms,
                                       bus::Est_Diag::kCycleTime_ms};

// Key states of Body_Status (docs/can.md): 2 Run, 3 Start.
constexpr bool key_on(std::uint8_t k) { return k == 2 || k == 3; }
// Awake: the key on, or the depot charger connected (KeyState 4 "Charging": the charge is counted).
constexpr bool awake(std::uint8_t k) { return key_on(k) || k == 4; }

}  // namespace

// The estimator counts the measured current exactly in its steps (CoulombCounter::
// measured_counts): every current it counts must come in those steps, offset included.
template <typename Meta>
constexpr bool in_current_steps() {
  using C = numerics::CoulombCounter<Scalar>;
  const double steps = static_cast<double>(Meta::kOffset) / C::kCurrentLsb_A;
  return static_cast<double>(Meta::kFactor) == static_cast<double>(static_cast<float>(C::kCurrentLsb_A)) &&
         steps == static_cast<double>(static_cast<long long>(steps));
}
static_assert(in_current_steps<bus::BMS_BattCurrent::Meta::BattCurrent_A>() &&
                  in_current_steps<bus::TractionInverter_Current::Meta::MotorInverterCurrent_A>() &&
                  in_current_steps<bus::AuxInverter_Current::Meta::AuxInverterCurrent_A>(),
              "the DBC's current signals in the Coulomb counter's 0.05 A steps");

// One message, one handler: dispatch_to_Estimator calls on_<Message>, the function the
// message's DBC comment names; a message without its handler here does not compile. Raw CAN
// units end here. age_s: the frame's age at this tick (tick time - its timestamp, >= 0).
struct EcuApp::RxHandler {
  EcuApp& app;

  void store(estimator::SignalSample<Scalar>& x, float value, bool valid, float age_s) {
    x.value = value;
    x.fresh = true;
    x.valid = valid;
    x.age_s = age_s;
  }
  void store(Signal s, float value, bool valid, float age_s) { store(app.inputs_[s], value, valid, age_s); }

  void on_BMS_BattCurrent(const bus::BMS_BattCurrent& m, const bus::BMS_BattCurrent::Validity& v, float age_s) {
    store(Signal::kBatteryCurrent, m.BattCurrent_A, ok(v.BattCurrent_A), age_s);
  }
  void on_TractionInverter_Current(const bus::TractionInverter_Current& m,
                                   const bus::TractionInverter_Current::Validity& v, float age_s) {
    store(Signal::kMotorInverterCurrent, m.MotorInverterCurrent_A, ok(v.MotorInverterCurrent_A), age_s);
  }
  void on_AuxInverter_Current(const bus::AuxInverter_Current& m, const bus::AuxInverter_Current::Validity& v,
                              float age_s) {
    store(Signal::kAuxInverterCurrent, m.AuxInverterCurrent_A, ok(v.AuxInverterCurrent_A), age_s);
  }
  void on_DcDc_Voltage(const bus::DcDc_Voltage& m, const bus::DcDc_Voltage::Validity& v, float age_s) {
    store(Signal::kBatteryVoltage, m.DcDcVoltage_V, ok(v.DcDcVoltage_V), age_s);
  }
  // PackAbsCurrent_A (a magnitude, sampled with the voltage): the resistance learner's steps;
  // the BMS current gives its sign.
  void on_PackMeter_Measure(const bus::PackMeter_Measure& m, const bus::PackMeter_Measure::Validity& v,
                            float age_s) {
    store(Signal::kPackVoltage, m.PackVoltage_V, ok(v.PackVoltage_V), age_s);
    app.inputs_.pack_abs_current_A = ok(v.PackAbsCurrent_A) ? m.PackAbsCurrent_A : -1.0f;
  }
  void on_VehicleSpeed(const bus::VehicleSpeed& m, const bus::VehicleSpeed::Validity& v, float age_s) {
    store(Signal::kVehicleSpeed, m.VehicleSpeed_kph / 3.6f, ok(v.VehicleSpeed_kph), age_s);
  }
  // The charge limit clips the model's regen; the discharge limit is not used.
  void on_BMS_Limits(const bus::BMS_Limits& m, const bus::BMS_Limits::Validity& v, float age_s) {
    store(app.inputs_.charge_limit_A, m.BattChargeLimit_A, ok(v.BattChargeLimit_A), age_s);
  }
  // The mean cell temperature; coldest and hottest are not used.
  void on_BMS_Temperature(const bus::BMS_Temperature& m, const bus::BMS_Temperature::Validity& v, float age_s) {
    store(Signal::kBatteryTemperature, m.BattTemp_degC, ok(v.BattTemp_degC), age_s);
  }
  // The key state drives the key-off save (tick); the ambient temperature is not used.
  void on_Body_Status(const bus::Body_Status& m, const bus::Body_Status::Validity& v, float /*age_s*/) {
    if (ok(v.KeyState)) app.key_state_ = m.KeyState;
  }
  void on_Route_Command(const bus::Route_Command& m, const bus::Route_Command::Validity& v, float age_s) {
    // RouteId 0 is "no route": a valid message meaning nothing to go (not a fault).
    const bool no_route = m.RouteId == 0 && ok(v.RouteId);
    if (ok(v.RouteId)) app.select_route(static_cast<std::uint16_t>(m.RouteId));
    store(Signal::kRouteDistanceToGo, no_route ? 0.0f : m.RouteDistanceToGo_km * 1000.0f,
          no_route || (ok(v.RouteDistanceToGo_km) && ok(v.RouteId)), age_s);
  }
};

namespace {
constexpr AppEstimator kTableEstimator = table_estimator();  // PBM
}  // namespace

EcuApp::EcuApp(hal::CanBus& can, hal::NvStorage& nv)
    : EcuApp(kTableEstimator, kTableParamHash, ConfigSource::kGeneratedTable, can, nv) {}

EcuApp::EcuApp(const AppEstimator& estimator, std::uint32_t param_hash, ConfigSource source, hal::CanBus& can,
               hal::NvStorage& nv)
    : bus_(can), nv_(nv), estimator_(estimator), param_hash_(param_hash), config_source_(source) {}

EcuApp::EcuApp(const VehicleParams& params, hal::CanBus& can, hal::NvStorage& nv)
    : EcuApp(params, estimator::EstimatorConfig{}, can, nv, ConfigSource::kBuiltIn) {}

EcuApp::EcuApp(const VehicleParams& params, const estimator::EstimatorConfig& config, hal::CanBus& can,
               hal::NvStorage& nv, ConfigSource source, model::RegenNetworkRef<Scalar> network)
    : bus_(can),
      nv_(nv),
      estimator_(params, dbc_estimator_config(config), model::RegenBlock<Scalar>(params, network)),
      param_hash_(estimator::loaded_hash(params, dbc_estimator_config(config))),
      config_source_(source) {}

Status EcuApp::power_up(std::int64_t now_us) {
  std::array<std::uint8_t, estimator::kNvRecordSize> buf{};
  std::size_t n = 0;
  const Status s = nv_.read(Span<std::uint8_t>(buf.data(), buf.size()), n);
  if (s != Status::kOk && s != Status::kBufferTooSmall) return s;
  // Too large a record is none: the SoC comes from the first voltage.
  const Span<const std::uint8_t> record(buf.data(), s == Status::kOk ? n : 0);
  const Result<estimator::NvFields> r = estimator::decode_nv_fields(record);
  const std::int64_t off_us = r.ok() && now_us > r.value().saved_at_us ? now_us - r.value().saved_at_us : 0;
  // In float without double: an off time beyond 16.7 s is whole seconds and the rest.
  const Scalar off_s = seconds_from_us(off_us);
  if (tap_ != nullptr) tap_->restore(record, off_s, off_us);
  return estimator_.restore(record, off_s, off_us);
}

void EcuApp::select_route(std::uint16_t id) {
  if (routes_ == nullptr || id == route_id_ || id == 0) return;
  route_id_ = id;
  const RouteTableRef<Scalar>& t = *routes_;
  for (std::size_t i = block_cursor_; i < t.block_size; ++i) {
    if (t.block_ids[i] != id) continue;
    block_cursor_ = i;
    const std::size_t later = t.block_size - i - 1;
    if (estimator_.set_route(t.block[i], later > 0 ? &t.block[i + 1] : nullptr, later) != Status::kOk) {
      estimator_.clear_route();
    }
    return;
  }
  for (std::size_t k = 0; k < t.route_count; ++k) {
    if (t.route_ids[k] != id) continue;
    if (estimator_.set_route(t.routes[k], nullptr, 0) != Status::kOk) estimator_.clear_route();
    return;
  }
  estimator_.clear_route();
}

Status EcuApp::shut_down(std::int64_t now_us) {
  if (key_on(key_state_)) end_of_drive();
  return save(now_us);
}

Status EcuApp::save(std::int64_t now_us) {
  std::array<std::uint8_t, estimator::kNvRecordSize> buf{};
  const Result<std::size_t> n = estimator::encode_nv_record(estimator_.nv_fields(now_us), buf);
  if (!n.ok()) {
    ++counters_.nv_errors;
    return n.status();
  }
  const Status s = nv_.write(Span<const std::uint8_t>(buf.data(), n.value()));
  if (s == Status::kOk) {
    ++counters_.nv_writes;
  } else {
    ++counters_.nv_errors;
  }
  return s;
}

void EcuApp::drain(std::int64_t now_us, bool& end_of_stream) {
  RxHandler handler{*this};
  std::size_t taken = 0;
  std::uint32_t dropped = 0;  // this tick's, over the budget
  hal::CanFrame f;  // one for the tick: a frame is cleared (a memset call) only once
  for (;;) {
    if (have_pending_) {  // held over from the last tick: taken first
      f = pending_;
      have_pending_ = false;
    } else {
      const Status s = bus_.try_receive(f);
      // A receive failure ends the stream too: a replayed log that cannot be read further (a
      // truncated or corrupt gzip) has no more frames, and its ticks must not run on empty.
      if (s == Status::kEndOfStream || s == Status::kIoError) end_of_stream = true;
      if (s == Status::kBusError) {
        ++counters_.frames_error;
        ++counters_.decode_errors;
        continue;
      }
      if (s != Status::kOk) break;
      ++counters_.frames_received;
      // A remote frame (a request, no data: its length is the requested DLC) and an error
      // frame delivered as data are never decoded: a signal sent only as RTR stays absent.
      if (f.remote) {
        ++counters_.frames_remote;
        continue;
      }
      if (f.error) {
        ++counters_.frames_error;
        ++counters_.decode_errors;
        continue;
      }
      if (taken == kMaxFramesPerTick) {
        // Over the tick's budget. A frame of this tick's period is dropped, not left for the
        // next tick (which would put every later frame late, stretching the log's time); one
        // stamped before it (the bus's time went back, or frames queued during a stall) is
        // held for the next tick and ends this one.
        if (f.timestamp_us > 0 && f.timestamp_us <= now_us - kTickPeriod_us) {
          pending_ = f;
          have_pending_ = true;
          break;
        }
        ++counters_.frames_dropped;
        ++dropped;
        continue;
      }
    }
    ++taken;
    // The signal's age starts at the frame's timestamp (stale: 3 cycles from there): the
    // frame waited for this tick, one period, or longer when the tick came late (the task
    // stalled: found on vcan under load, issue 16; clamped to one period, a frame 100 ms old
    // counted as 10 ms and its silent sender was not flagged). Unstamped frames (timestamp
    // <= 0) and frames from the future: 0; a receive clock far off the tick clock's: kMaxFrameAge_us.
    std::int64_t age_us = f.timestamp_us > 0 ? now_us - f.timestamp_us : 0;
    age_us = age_us < 0 ? 0 : (age_us > kMaxFrameAge_us ? kMaxFrameAge_us : age_us);
    if (age_us > counters_.max_frame_age_us) counters_.max_frame_age_us = age_us;
    const float age_s = seconds_from_us(age_us);
    const Status d = bus::dispatch_to_Estimator(f.id, f.extended, f.data.data(), f.length, handler, age_s);
    if (d == Status::kUnknownId) {
      ++counters_.frames_unknown;
    } else if (d != Status::kOk) {
      ++counters_.decode_errors;
    }
  }
  // Input the tick could not take is an overrun of the tick (kFaultOverrun, TickOverrunCount).
  if (dropped != 0) note_overrun();
  // Lost input, the tick's own drops and the bus's (a full receive queue: the kernel's drops,
  // reported with the frames received after them), is flagged (kFaultFramesLost): the inputs
  // carry no alive counter, so the estimator cannot see it by itself.
  const std::uint32_t bus_lost = bus_.frames_lost();
  const std::uint32_t lost = dropped + static_cast<std::uint32_t>(bus_lost - bus_lost_seen_);
  estimator_.note_frames_lost(lost);
  if (tap_ != nullptr) tap_->note_frames_lost(lost);
  bus_lost_seen_ = bus_lost;
}

Status EcuApp::tick(std::int64_t now_us) {
  for (auto& s : inputs_.signals) s.fresh = false;
  inputs_.charge_limit_A.fresh = false;
  const std::uint8_t key_before = key_state_;
  bool end_of_stream = false;
  drain(now_us, end_of_stream);

  // dt < 0 (the clock went back) and dt > kMaxTickGap_us (a gap) are the estimator's to count
  // and flag, once: the tick time is re-anchored here, so the ticks after are ordinary ones.
  const std::int64_t dt_us = have_tick_ ? now_us - last_tick_us_ : 0;
  last_tick_us_ = now_us;
  have_tick_ = true;
  inputs_.charging = key_state_ == 4;
  const Scalar dt_s = seconds_from_us(dt_us);
  // The exact microseconds too (a fixed-point estimator counts with them); -1: a gap beyond int32.
  const std::int32_t tick_us = dt_us >= 0 && dt_us <= 2147483647 ? static_cast<std::int32_t>(dt_us) : -1;
  if (tap_ != nullptr) tap_->step(inputs_, dt_s, tick_us);
  status_faults_ |= estimator_.step(inputs_, dt_s, tick_us).faults;
  ++counters_.ticks;
  send_outputs(now_us);
  // The end of driving (Run/Start to anything else, the charger included) folds the day's
  // consumption into the learnt one; it and the end of a charge save the record.
  const bool drive_ended = key_on(key_before) && key_state_ != 0xFF && !key_on(key_state_);
  const bool charge_ended = key_before == 4 && key_state_ != 0xFF && !awake(key_state_);
  if (drive_ended) end_of_drive();
  if (drive_ended || charge_ended) {
    // The power is about to go: no retry. save() counts the failure in nv_errors; the key-off
    // count is kept apart because this Status reaches no caller.
    if (save(now_us) != Status::kOk) ++counters_.key_off_save_errors;
  }
  return end_of_stream ? Status::kEndOfStream : Status::kOk;
}

void EcuApp::transmit(hal::CanFrame frame, std::int64_t now_us) {
  frame.timestamp_us = now_us;
  if (bus_.send(frame) == Status::kOk) {
    ++counters_.frames_sent;
  } else {
    ++counters_.send_errors;
  }
}

// Each Est_* message when due (its DBC cycle time), in the DBC's order.
void EcuApp::send_outputs(std::int64_t now_us) {
  // Nine of ten ticks send nothing (the fastest message is every 10th tick): for them one
  // comparison instead of nine slots' 64-bit arithmetic.
  static_assert(sizeof kCycle_ms / sizeof kCycle_ms[0] == kOutputs, "a cycle time for each Est_* message");
  if (now_us >= quiet_from_us_ && now_us < quiet_until_us_) return;
  const Outputs& o = estimator_.outputs();
  if (slots_[kSoc].due(now_us, kCycle_ms[kSoc])) {
    transmit(make_est_soc(o, slots_[kSoc].take_alive_counter()), now_us);
  }
  if (slots_[kEnergy].due(now_us, kCycle_ms[kEnergy])) {
    transmit(make_est_energy(o, slots_[kEnergy].take_alive_counter()), now_us);
  }
  if (slots_[kConsumption].due(now_us, kCycle_ms[kConsumption])) {
    transmit(make_est_consumption(o, slots_[kConsumption].take_alive_counter()), now_us);
  }
  if (slots_[kRange].due(now_us, kCycle_ms[kRange])) {
    transmit(make_est_range(o, slots_[kRange].take_alive_counter()), now_us);
  }
  if (slots_[kRoute].due(now_us, kCycle_ms[kRoute])) {
    transmit(make_est_route(o, slots_[kRoute].take_alive_counter()), now_us);
  }
  if (slots_[kStatus].due(now_us, kCycle_ms[kStatus])) {
    // The faults of every tick since the last Est_Status: a jump or a bad sample lasts a
    // tick or two, the status frame comes every 100 ms.
    transmit(make_est_status(o, status_faults_ | o.faults, estimator_.counters(), slots_[kStatus].take_alive_counter()),
             now_us);
    status_faults_ = 0;
  }
  if (slots_[kFaults].due(now_us, kCycle_ms[kFaults])) {
    transmit(make_est_fault_counters(estimator_.counters(), counters_.decode_errors, slots_[kFaults].take_alive_counter()),
             now_us);
  }
  if (slots_[kVersion].due(now_us, kCycle_ms[kVersion])) {
    transmit(make_est_version(kFirmwareVersion, param_hash_, slots_[kVersion].take_alive_counter()), now_us);
  }
  if (slots_[kDiag].due(now_us, kCycle_ms[kDiag])) {
    transmit(make_est_diag(estimator_.counters(), config_source_, slots_[kDiag].take_alive_counter()), now_us);
  }
  quiet_from_us_ = std::numeric_limits<std::int64_t>::min();
  quiet_until_us_ = std::numeric_limits<std::int64_t>::max();
  for (std::size_t k = 0; k < kOutputs; ++k) {
    const std::int64_t next = slots_[k].next_us();
    const std::int64_t from = next - static_cast<std::int64_t>(kCycle_ms[k]) * 1000;
    quiet_from_us_ = from > quiet_from_us_ ? from : quiet_from_us_;
    quiet_until_us_ = next < quiet_until_us_ ? next : quiet_until_us_;
  }
}

}  // namespace busrange::app
