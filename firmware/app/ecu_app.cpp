#include "firmware/app/ecu_app.hpp"

#include <limits>
#include <type_traits>

#include "firmware/app/ecu_table.hpp"
#include "dbc/busrange_dbc_bus.hpp"
#include "dbc/fixed_decode.hpp"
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
// measured_counts, the same 0.05 A steps in either scalar): every current it counts must come
// in those steps, offset included.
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
static_assert(numerics::CoulombCounter<FixedScalar>::kCurrentLsb_A == numerics::CoulombCounter<Scalar>::kCurrentLsb_A,
              "the fixed counter's steps are the float one's");

// One message, one handler: dispatch_to_Estimator calls on_<Message>, the function the
// message's DBC comment names; a message without its handler here does not compile. Raw CAN
// units end here. age_s: the frame's age at this tick (tick time - its timestamp, >= 0).
template <typename App>
struct DecodedRxHandler {
  using S = typename App::ScalarType;
  App& app;

  void store(estimator::SignalSample<S>& x, float value, bool valid, S age_s) {
    x.value = static_cast<S>(value);
    x.fresh = true;
    x.valid = valid;
    x.age_s = age_s;
  }
  void store(Signal s, float value, bool valid, S age_s) { store(app.inputs_[s], value, valid, age_s); }

  void on_BMS_BattCurrent(const bus::BMS_BattCurrent& m, const bus::BMS_BattCurrent::Validity& v, S age_s) {
    store(Signal::kBatteryCurrent, m.BattCurrent_A, ok(v.BattCurrent_A), age_s);
  }
  void on_TractionInverter_Current(const bus::TractionInverter_Current& m,
                                   const bus::TractionInverter_Current::Validity& v, S age_s) {
    store(Signal::kMotorInverterCurrent, m.MotorInverterCurrent_A, ok(v.MotorInverterCurrent_A), age_s);
  }
  void on_AuxInverter_Current(const bus::AuxInverter_Current& m, const bus::AuxInverter_Current::Validity& v,
                              S age_s) {
    store(Signal::kAuxInverterCurrent, m.AuxInverterCurrent_A, ok(v.AuxInverterCurrent_A), age_s);
  }
  void on_DcDc_Voltage(const bus::DcDc_Voltage& m, const bus::DcDc_Voltage::Validity& v, S age_s) {
    store(Signal::kBatteryVoltage, m.DcDcVoltage_V, ok(v.DcDcVoltage_V), age_s);
  }
  // PackAbsCurrent_A (a magnitude, sampled with the voltage): the resistance learner's steps;
  // the BMS current gives its sign.
  void on_PackMeter_Measure(const bus::PackMeter_Measure& m, const bus::PackMeter_Measure::Validity& v,
                            S age_s) {
    store(Signal::kPackVoltage, m.PackVoltage_V, ok(v.PackVoltage_V), age_s);
    app.inputs_.pack_abs_current_A = static_cast<S>(ok(v.PackAbsCurrent_A) ? m.PackAbsCurrent_A : -1.0f);
  }
  void on_VehicleSpeed(const bus::VehicleSpeed& m, const bus::VehicleSpeed::Validity& v, S age_s) {
    store(Signal::kVehicleSpeed, m.VehicleSpeed_kph / 3.6f, ok(v.VehicleSpeed_kph), age_s);
  }
  // The charge limit clips the model's regen; the discharge limit is not used.
  void on_BMS_Limits(const bus::BMS_Limits& m, const bus::BMS_Limits::Validity& v, S age_s) {
    store(app.inputs_.charge_limit_A, m.BattChargeLimit_A, ok(v.BattChargeLimit_A), age_s);
  }
  // The mean cell temperature; coldest and hottest are not used.
  void on_BMS_Temperature(const bus::BMS_Temperature& m, const bus::BMS_Temperature::Validity& v, S age_s) {
    store(Signal::kBatteryTemperature, m.BattTemp_degC, ok(v.BattTemp_degC), age_s);
  }
  // The key state drives the key-off save (tick); the ambient temperature is not used.
  void on_Body_Status(const bus::Body_Status& m, const bus::Body_Status::Validity& v, S /*age_s*/) {
    if (ok(v.KeyState)) app.key_state_ = m.KeyState;
  }
  void on_Route_Command(const bus::Route_Command& m, const bus::Route_Command::Validity& v, S age_s) {
    // RouteId 0 is "no route": a valid message meaning nothing to go (not a fault).
    const bool no_route = m.RouteId == 0 && ok(v.RouteId);
    if (ok(v.RouteId)) app.select_route(static_cast<std::uint16_t>(m.RouteId));
    store(Signal::kRouteDistanceToGo, no_route ? 0.0f : m.RouteDistanceToGo_km * 1000.0f,
          no_route || (ok(v.RouteDistanceToGo_km) && ok(v.RouteId)), age_s);
  }
};

namespace {
// A received signal's raw value into the fixed estimator's unit of it; kUnitNum / kUnitDen: one
// unit of the estimator's in the signal's unit (100 A is a hA; 3.6 km/h is a m/s).
template <typename Meta, long kUnitNum, long kUnitDen = 1>
FixedScalar fixed_value(typename Meta::RawType raw) {
  constexpr dbc::FixedSignal<Meta, FixedScalar::kFractionBits> kIn(static_cast<double>(kUnitNum) /
                                                                   static_cast<double>(kUnitDen));
  static_assert(kIn.valid(), "the signal's scaling in this unit");
  return kIn.value(raw);
}
template <typename Meta>
bool raw_ok(typename Meta::RawType raw) {
  return dbc::FixedSignal<Meta, FixedScalar::kFractionBits>::validity(raw) == dbc::Validity::kValid;
}
using UF = estimator::EstimatorUnits<FixedScalar>;
static_assert(UF::kCurrent_A == 100.0 && UF::kVoltage_V == 10.0 && UF::kDistance_m == 1024.0,
              "the raw handler's units (hA, daV, 1,024 m) are the estimator's");
static_assert(estimator::signal_unit<FixedScalar>(Signal::kVehicleSpeed) == 1.0 &&
                  estimator::signal_unit<FixedScalar>(Signal::kBatteryTemperature) == 1.0,
              "speed in m/s, temperature in degC");
}  // namespace

// The same handlers from the raw values (dispatch_raw_to_Estimator), for the fixed estimator:
// each value scaled into its unit by one integer rescale and checked as decode() checks it.
template <typename App>
struct RawRxHandler {
  static_assert(std::is_same_v<typename App::ScalarType, FixedScalar>, "the raw handler is fixed point's");
  App& app;

  void store(estimator::SignalSample<FixedScalar>& x, FixedScalar value, bool valid, FixedScalar age_s) {
    x.value = value;
    x.fresh = true;
    x.valid = valid;
    x.age_s = age_s;
  }
  void store(Signal s, FixedScalar value, bool valid, FixedScalar age_s) { store(app.inputs_[s], value, valid, age_s); }

  void on_BMS_BattCurrent(const bus::BMS_BattCurrent::Raw& r, FixedScalar age_s) {
    using Meta = bus::BMS_BattCurrent::Meta::BattCurrent_A;
    store(Signal::kBatteryCurrent, fixed_value<Meta, 100>(r.BattCurrent_A), raw_ok<Meta>(r.BattCurrent_A), age_s);
  }
  void on_TractionInverter_Current(const bus::TractionInverter_Current::Raw& r, FixedScalar age_s) {
    using Meta = bus::TractionInverter_Current::Meta::MotorInverterCurrent_A;
    store(Signal::kMotorInverterCurrent, fixed_value<Meta, 100>(r.MotorInverterCurrent_A),
          raw_ok<Meta>(r.MotorInverterCurrent_A), age_s);
  }
  void on_AuxInverter_Current(const bus::AuxInverter_Current::Raw& r, FixedScalar age_s) {
    using Meta = bus::AuxInverter_Current::Meta::AuxInverterCurrent_A;
    store(Signal::kAuxInverterCurrent, fixed_value<Meta, 100>(r.AuxInverterCurrent_A),
          raw_ok<Meta>(r.AuxInverterCurrent_A), age_s);
  }
  void on_DcDc_Voltage(const bus::DcDc_Voltage::Raw& r, FixedScalar age_s) {
    using Meta = bus::DcDc_Voltage::Meta::DcDcVoltage_V;
    store(Signal::kBatteryVoltage, fixed_value<Meta, 10>(r.DcDcVoltage_V), raw_ok<Meta>(r.DcDcVoltage_V), age_s);
  }
  void on_PackMeter_Measure(const bus::PackMeter_Measure::Raw& r, FixedScalar age_s) {
    using MetaV = bus::PackMeter_Measure::Meta::PackVoltage_V;
    using MetaI = bus::PackMeter_Measure::Meta::PackAbsCurrent_A;
    store(Signal::kPackVoltage, fixed_value<MetaV, 10>(r.PackVoltage_V), raw_ok<MetaV>(r.PackVoltage_V), age_s);
    app.inputs_.pack_abs_current_A =
        raw_ok<MetaI>(r.PackAbsCurrent_A) ? fixed_value<MetaI, 100>(r.PackAbsCurrent_A) : FixedScalar(-1);
  }
  void on_VehicleSpeed(const bus::VehicleSpeed::Raw& r, FixedScalar age_s) {
    using Meta = bus::VehicleSpeed::Meta::VehicleSpeed_kph;
    store(Signal::kVehicleSpeed, fixed_value<Meta, 36, 10>(r.VehicleSpeed_kph), raw_ok<Meta>(r.VehicleSpeed_kph), age_s);
  }
  void on_BMS_Limits(const bus::BMS_Limits::Raw& r, FixedScalar age_s) {
    using Meta = bus::BMS_Limits::Meta::BattChargeLimit_A;
    store(app.inputs_.charge_limit_A, fixed_value<Meta, 100>(r.BattChargeLimit_A), raw_ok<Meta>(r.BattChargeLimit_A),
          age_s);
  }
  void on_BMS_Temperature(const bus::BMS_Temperature::Raw& r, FixedScalar age_s) {
    using Meta = bus::BMS_Temperature::Meta::BattTemp_degC;
    store(Signal::kBatteryTemperature, fixed_value<Meta, 1>(r.BattTemp_degC), raw_ok<Meta>(r.BattTemp_degC), age_s);
  }
  void on_Body_Status(const bus::Body_Status::Raw& r, FixedScalar /*age_s*/) {
    if (raw_ok<bus::Body_Status::Meta::KeyState>(r.KeyState)) app.key_state_ = static_cast<std::uint8_t>(r.KeyState);
  }
  void on_Route_Command(const bus::Route_Command::Raw& r, FixedScalar age_s) {
    using MetaId = bus::Route_Command::Meta::RouteId;
    using MetaD = bus::Route_Command::Meta::RouteDistanceToGo_km;
    static_assert(MetaId::kFactorExact == 1.0 && MetaId::kOffsetExact == 0.0, "RouteId is its raw value");
    const bool id_ok = raw_ok<MetaId>(r.RouteId);
    const bool no_route = r.RouteId == 0 && id_ok;
    if (id_ok) app.select_route(static_cast<std::uint16_t>(r.RouteId));
    // 1,024 m: the trip's distance unit (1.024 km).
    store(Signal::kRouteDistanceToGo, no_route ? FixedScalar(0) : fixed_value<MetaD, 1024, 1000>(r.RouteDistanceToGo_km),
          no_route || (raw_ok<MetaD>(r.RouteDistanceToGo_km) && id_ok), age_s);
  }
};

namespace {
template <typename S>
constexpr AppEstimatorT<S> kTableEstimator = table_estimator<S>();  // PBM
}  // namespace

template <typename S>
EcuAppT<S>::EcuAppT(hal::CanBus& can, hal::NvStorage& nv)
    : EcuAppT(kTableEstimator<S>, kTableParamHash, ConfigSource::kGeneratedTable, can, nv) {}

template <typename S>
EcuAppT<S>::EcuAppT(const AppEstimator& estimator, std::uint32_t param_hash, ConfigSource source, hal::CanBus& can,
                    hal::NvStorage& nv)
    : bus_(can), nv_(nv), estimator_(estimator), param_hash_(param_hash), config_source_(source) {}

template <typename S>
EcuAppT<S>::EcuAppT(const VehicleParams& params, hal::CanBus& can, hal::NvStorage& nv)
    : EcuAppT(params, estimator::EstimatorConfig{}, can, nv, ConfigSource::kBuiltIn) {}

namespace {
// The regen block in S's units. A float takes `p` itself: no copy of the vehicle on the stack of
// an ECU that builds its app at run time (ecu_realtime_m4f).
template <typename S>
model::RegenBlock<S> regen_block_of(const VehicleParams& p, model::RegenNetworkRef<S> network) {
  if constexpr (std::is_floating_point_v<S>) {
    return model::RegenBlock<S>(p, network);
  } else {
    return model::RegenBlock<S>(model::in_fixed_units(p), network);
  }
}
// The estimator built at run time, and Est_Version's hash of what was loaded: each in a frame
// of its own (one after the other, not nested in the constructor's), so that their copies of
// the configuration are not on the stack at once: an ECU that builds its app at run time
// (ecu_realtime_m4f) has the app itself, 10 KB, on the same 16 KB stack.
template <typename S>
__attribute__((noinline)) AppEstimatorT<S> estimator_of(const VehicleParams& params,
                                                        const estimator::EstimatorConfig& config,
                                                        model::RegenNetworkRef<S> network) {
  return AppEstimatorT<S>(params, dbc_estimator_config(config), regen_block_of<S>(params, network));
}
__attribute__((noinline)) std::uint32_t config_hash(const VehicleParams& params,
                                                    const estimator::EstimatorConfig& config) {
  return estimator::loaded_hash(params, dbc_estimator_config(config));
}
}  // namespace

template <typename S>
EcuAppT<S>::EcuAppT(const VehicleParams& params, const estimator::EstimatorConfig& config, hal::CanBus& can,
                    hal::NvStorage& nv, ConfigSource source, model::RegenNetworkRef<S> network)
    : bus_(can),
      nv_(nv),
      estimator_(estimator_of<S>(params, config, network)),
      param_hash_(config_hash(params, config)),
      config_source_(source) {}

template <typename S>
Status EcuAppT<S>::power_up(std::int64_t now_us) {
  std::array<std::uint8_t, estimator::kNvRecordSize> buf{};
  std::size_t n = 0;
  const Status s = nv_.read(Span<std::uint8_t>(buf.data(), buf.size()), n);
  if (s != Status::kOk && s != Status::kBufferTooSmall) return s;
  // Too large a record is none: the SoC comes from the first voltage.
  const Span<const std::uint8_t> record(buf.data(), s == Status::kOk ? n : 0);
  const Result<estimator::NvFields> r = estimator::decode_nv_fields(record);
  const std::int64_t off_us = r.ok() && now_us > r.value().saved_at_us ? now_us - r.value().saved_at_us : 0;
  // In float without double: an off time beyond 16.7 s is whole seconds and the rest; in Fixed
  // held at 8,000 s (the estimator counts a longer one in off_us).
  const S off_s = seconds_of<S>(off_us);
  if (tap_ != nullptr) tap_->restore(record, off_s, off_us);
  return estimator_.restore(record, off_s, off_us);
}

template <typename S>
void EcuAppT<S>::select_route(std::uint16_t id) {
  if (routes_ == nullptr || id == route_id_ || id == 0) return;
  route_id_ = id;
  const RouteTableRef<S>& t = *routes_;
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

template <typename S>
Status EcuAppT<S>::shut_down(std::int64_t now_us) {
  if (key_on(key_state_)) end_of_drive();
  return save(now_us);
}

template <typename S>
Status EcuAppT<S>::save(std::int64_t now_us) {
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

template <typename S>
void EcuAppT<S>::drain(std::int64_t now_us, bool& end_of_stream) {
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
    const S age_s = seconds_of<S>(age_us);
    Status d;
    if constexpr (std::is_floating_point_v<S>) {
      DecodedRxHandler<EcuAppT<S>> handler{*this};
      d = bus::dispatch_to_Estimator(f.id, f.extended, f.data.data(), f.length, handler, age_s);
    } else {
      RawRxHandler<EcuAppT<S>> handler{*this};
      d = bus::dispatch_raw_to_Estimator(f.id, f.extended, f.data.data(), f.length, handler, age_s);
    }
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

template <typename S>
Status EcuAppT<S>::tick(std::int64_t now_us) {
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
  const S dt_s = seconds_of<S>(dt_us);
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

template <typename S>
void EcuAppT<S>::transmit(hal::CanFrame frame, std::int64_t now_us) {
  frame.timestamp_us = now_us;
  if (bus_.send(frame) == Status::kOk) {
    ++counters_.frames_sent;
  } else {
    ++counters_.send_errors;
  }
}

// Each Est_* message when due (its DBC cycle time), in the DBC's order.
template <typename S>
void EcuAppT<S>::send_outputs(std::int64_t now_us) {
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
    // Fixed point's saturations in NonFiniteCount: its arithmetic's values that did not fit.
    std::uint32_t saturations = 0;
    if constexpr (!std::is_floating_point_v<S>) saturations = numerics::fixed_saturations();
    transmit(make_est_diag(estimator_.counters(), config_source_, slots_[kDiag].take_alive_counter(), saturations),
             now_us);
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

template class EcuAppT<Scalar>;
template class EcuAppT<double>;
template class EcuAppT<FixedScalar>;

}  // namespace busrange::app
