#include "firmware/app/ecu_app.hpp"

#include "dbc/busrange_dbc_bus.hpp"
#include "dbc/runtime.hpp"
#include "firmware/common/version.hpp"
#include "firmware/vehicle/param_hash.hpp"

namespace busrange::app {

namespace bus = dbc::bus;
using estimator::Signal;
using estimator::SignalFault;

namespace {

constexpr double cycle_s(std::uint32_t ms) { return static_cast<double>(ms) * 1e-3; }

constexpr bool ok(dbc::Validity v) { return v == dbc::Validity::kValid; }

// Est_Status mask bit of each estimator input (docs/can.md order; 7: any other input).
constexpr std::uint8_t mask_bit(Signal s) {
  switch (s) {
    case Signal::kBatteryCurrent: return 1u << 0;
    case Signal::kMotorInverterCurrent: return 1u << 1;
    case Signal::kAuxInverterCurrent: return 1u << 2;
    case Signal::kBatteryVoltage: return 1u << 3;
    case Signal::kPackVoltage: return 1u << 4;
    case Signal::kVehicleSpeed: return 1u << 6;
    default: return 1u << 7;
  }
}

constexpr std::uint8_t saturate_u8(std::uint64_t v) { return v > 255u ? 255u : static_cast<std::uint8_t>(v); }

// Key states of Body_Status (docs/can.md): 2 Run, 3 Start.
constexpr bool key_on(std::uint8_t k) { return k == 2 || k == 3; }

}  // namespace

estimator::EstimatorConfig dbc_estimator_config() {
  estimator::EstimatorConfig c;
  const auto set = [&c](Signal s, double cycle) { c.signals[estimator::index(s)].cycle_s = cycle; };
  set(Signal::kVehicleSpeed, cycle_s(bus::VehicleSpeed::kCycleTime_ms));
  set(Signal::kBatteryCurrent, cycle_s(bus::BMS_BattCurrent::kCycleTime_ms));
  set(Signal::kBatteryVoltage, cycle_s(bus::DcDc_Voltage::kCycleTime_ms));
  set(Signal::kBatteryTemperature, cycle_s(bus::BMS_Temperature::kCycleTime_ms));
  set(Signal::kMotorInverterCurrent, cycle_s(bus::TractionInverter_Current::kCycleTime_ms));
  set(Signal::kAuxInverterCurrent, cycle_s(bus::AuxInverter_Current::kCycleTime_ms));
  set(Signal::kRouteDistanceToGo, cycle_s(bus::Route_Command::kCycleTime_ms));
  set(Signal::kPackVoltage, cycle_s(bus::PackMeter_Measure::kCycleTime_ms));
  return c;
}

// One message, one handler (the DBC comment names it): raw CAN units end here.
struct EcuApp::Handler {
  EcuApp& app;
  float age_s = 0.0f;  // of the frame being decoded: tick time - its timestamp (>= 0)

  void store(Signal s, float value, bool valid) {
    estimator::SignalSample<Scalar>& x = app.inputs_[s];
    x.value = value;
    x.fresh = true;
    x.valid = valid;
    x.age_s = age_s;
  }
  void operator()(const bus::BMS_BattCurrent& m, const bus::BMS_BattCurrent::Validity& v) {
    store(Signal::kBatteryCurrent, m.BattCurrent_A, ok(v.BattCurrent_A));
  }
  void operator()(const bus::TractionInverter_Current& m, const bus::TractionInverter_Current::Validity& v) {
    store(Signal::kMotorInverterCurrent, m.MotorInverterCurrent_A, ok(v.MotorInverterCurrent_A));
  }
  void operator()(const bus::AuxInverter_Current& m, const bus::AuxInverter_Current::Validity& v) {
    store(Signal::kAuxInverterCurrent, m.AuxInverterCurrent_A, ok(v.AuxInverterCurrent_A));
  }
  void operator()(const bus::DcDc_Voltage& m, const bus::DcDc_Voltage::Validity& v) {
    store(Signal::kBatteryVoltage, m.DcDcVoltage_V, ok(v.DcDcVoltage_V));
  }
  void operator()(const bus::PackMeter_Measure& m, const bus::PackMeter_Measure::Validity& v) {
    store(Signal::kPackVoltage, m.PackVoltage_V, ok(v.PackVoltage_V));
  }
  void operator()(const bus::VehicleSpeed& m, const bus::VehicleSpeed::Validity& v) {
    store(Signal::kVehicleSpeed, m.VehicleSpeed_kph / 3.6f, ok(v.VehicleSpeed_kph));
  }
  void operator()(const bus::BMS_Temperature& m, const bus::BMS_Temperature::Validity& v) {
    store(Signal::kBatteryTemperature, m.BattTemp_degC, ok(v.BattTemp_degC));
  }
  void operator()(const bus::Route_Command& m, const bus::Route_Command::Validity& v) {
    // RouteId 0 is "no route": a valid message meaning nothing to go (not a fault).
    const bool no_route = m.RouteId == 0 && ok(v.RouteId);
    store(Signal::kRouteDistanceToGo, no_route ? 0.0f : m.RouteDistanceToGo_km * 1000.0f,
          no_route || (ok(v.RouteDistanceToGo_km) && ok(v.RouteId)));
  }
  void operator()(const bus::Body_Status& m, const bus::Body_Status::Validity& v) {
    if (ok(v.KeyState)) app.key_state_ = m.KeyState;
  }
  void operator()(const bus::BMS_Limits& m, const bus::BMS_Limits::Validity& v) {
    estimator::SignalSample<Scalar>& x = app.inputs_.charge_limit_A;
    x.value = m.BattChargeLimit_A;
    x.fresh = true;
    x.valid = ok(v.BattChargeLimit_A);
    x.age_s = age_s;
  }
  template <typename M, typename V>
  void operator()(const M&, const V&) {}  // our own outputs: not used
};

EcuApp::EcuApp(const VehicleParams& params, hal::CanBus& can, hal::NvStorage& nv)
    : bus_(can), nv_(nv), estimator_(params, dbc_estimator_config()), param_hash_(busrange::param_hash(params)) {}

Status EcuApp::power_up(std::int64_t now_us) {
  std::array<std::uint8_t, estimator::kNvRecordSize> buf{};
  std::size_t n = 0;
  const Status s = nv_.Read(Span<std::uint8_t>(buf.data(), buf.size()), n);
  if (s == Status::kBufferTooSmall) return estimator_.restore(Span<const std::uint8_t>(), 0.0);
  if (s != Status::kOk) return s;
  const Span<const std::uint8_t> record(buf.data(), n);
  const Result<estimator::PersistentState> r = estimator::decode_nv_record(record);
  const std::int64_t off_us = r.ok() && now_us > r.value().saved_at_us ? now_us - r.value().saved_at_us : 0;
  return estimator_.restore(record, static_cast<double>(off_us) * 1e-6);
}

Status EcuApp::save(std::int64_t now_us) {
  std::array<std::uint8_t, estimator::kNvRecordSize> buf{};
  const Result<std::size_t> n = estimator::encode_nv_record(estimator_.persistent_state(now_us), buf);
  if (!n.ok()) return n.status();
  const Status s = nv_.Write(Span<const std::uint8_t>(buf.data(), n.value()));
  if (s == Status::kOk) {
    ++counters_.nv_writes;
  } else {
    ++counters_.nv_errors;
  }
  return s;
}

void EcuApp::drain(std::int64_t now_us, bool& end_of_stream) {
  Handler handler{*this};
  for (std::size_t i = 0; i < kMaxFramesPerTick; ++i) {
    hal::CanFrame f;
    const Status s = bus_.TryReceive(f);
    if (s == Status::kEndOfStream) end_of_stream = true;
    if (s == Status::kBusError) {
      ++counters_.decode_errors;
      continue;
    }
    if (s != Status::kOk) return;
    ++counters_.frames_received;
    // The signal's age starts at the frame's timestamp (stale: 3 cycles from there): the
    // frame waited for this tick, at most one period. Unstamped frames (timestamp <= 0),
    // frames from the future and a receive clock off the tick clock's: 0, resp. one period.
    std::int64_t age_us = f.timestamp_us > 0 ? now_us - f.timestamp_us : 0;
    age_us = age_us < 0 ? 0 : (age_us > kTickPeriod_us ? kTickPeriod_us : age_us);
    handler.age_s = static_cast<float>(static_cast<double>(age_us) * 1e-6);
    const Status d = bus::dispatch(f.id, f.extended, f.data.data(), f.length, handler);
    if (d == Status::kUnknownId) {
      ++counters_.frames_unknown;
    } else if (d != Status::kOk) {
      ++counters_.decode_errors;
    }
  }
}

Status EcuApp::tick(std::int64_t now_us) {
  for (auto& s : inputs_.signals) s.fresh = false;
  inputs_.charge_limit_A.fresh = false;
  const std::uint8_t key_before = key_state_;
  bool end_of_stream = false;
  drain(now_us, end_of_stream);

  // dt < 0 (the clock went back) is the estimator's to flag.
  const std::int64_t dt_us = have_tick_ ? now_us - last_tick_us_ : 0;
  if (!have_tick_ || dt_us >= 0) last_tick_us_ = now_us;
  have_tick_ = true;
  status_faults_ |= estimator_.step(inputs_, static_cast<Scalar>(static_cast<double>(dt_us) * 1e-6)).faults;
  ++counters_.ticks;
  send_outputs(now_us);
  if (key_on(key_before) && key_state_ != 0xFF && !key_on(key_state_)) save(now_us);
  return end_of_stream ? Status::kEndOfStream : Status::kOk;
}

template <typename M>
void EcuApp::send(M& msg, Schedule& s, std::int64_t now_us, void (*fix_raw)(typename M::Raw&)) {
  msg.AliveCounter = s.alive;
  s.alive = static_cast<std::uint8_t>((s.alive + 1u) & 0x0Fu);
  hal::CanFrame f;
  f.timestamp_us = now_us;
  f.id = M::kId;
  f.extended = M::kExtended;
  f.length = static_cast<std::uint8_t>(M::kLength);
  // Saturation (kOutOfRange) is fine: the frame holds the nearest representable value.
  typename M::Raw raw{};
  (void)bus::to_raw(msg, raw);
  if (fix_raw != nullptr) fix_raw(raw);
  (void)bus::pack(raw, Span<std::uint8_t>(f.data.data(), M::kLength));
  f.data[M::kLength - 1] = dbc::frame_checksum(M::kId, f.data.data(), M::kLength);
  if (bus_.Send(f) == Status::kOk) {
    ++counters_.frames_sent;
  } else {
    ++counters_.send_errors;
  }
}

void EcuApp::send_outputs(std::int64_t now_us) {
  const estimator::EstimatorOutputs<Scalar>& o = estimator_.outputs();
  const estimator::FaultCounters& fc = estimator_.counters();
  // Due: send, and schedule one cycle on; after a gap (or at start) resynchronise to now.
  // Due more than a cycle ahead: the clock went back; resynchronise too (else silence).
  const auto due = [now_us](Schedule& s, std::uint32_t cycle_ms) {
    const std::int64_t cycle_us = static_cast<std::int64_t>(cycle_ms) * 1000;
    if (now_us < s.next_us && s.next_us - now_us <= cycle_us) return false;
    s.next_us = now_us >= s.next_us && now_us - s.next_us < cycle_us ? s.next_us + cycle_us : now_us + cycle_us;
    return true;
  };
  if (due(schedule_[kSoc], bus::Est_Soc::kCycleTime_ms)) {
    bus::Est_Soc m{};
    m.SocMeasured_pct = o.soc * 100.0f;
    m.SocModel_pct = o.soc_model * 100.0f;
    m.PredictedBattCurrent_A = o.model_current_A;
    send(m, schedule_[kSoc], now_us);
  }
  if (due(schedule_[kEnergy], bus::Est_Energy::kCycleTime_ms)) {
    bus::Est_Energy m{};
    m.EnergyConsumed_kWh = o.consumed_kWh;
    m.EnergyRegenerated_kWh = o.regenerated_kWh;
    m.TripDistance_km = o.distance_km;
    send(m, schedule_[kEnergy], now_us);
  }
  if (due(schedule_[kConsumption], bus::Est_Consumption::kCycleTime_ms)) {
    bus::Est_Consumption m{};
    m.ConsumptionTrip_kWhPerKm = o.trip_kWh_per_km;
    m.ConsumptionRolling_kWhPerKm = o.window_kWh_per_km;
    send(m, schedule_[kConsumption], now_us);
  }
  if (due(schedule_[kRange], bus::Est_Range::kCycleTime_ms)) {
    bus::Est_Range m{};
    m.RangeRemaining_km = o.range_km;
    m.RangeLow_km = o.range_low_km;
    m.RangeHigh_km = o.range_high_km;
    send(m, schedule_[kRange], now_us);
  }
  if (due(schedule_[kRoute], bus::Est_Route::kCycleTime_ms)) {
    bus::Est_Route m{};
    m.RouteSocAtEnd_pct = o.route_end_soc * 100.0f;
    m.RouteCanComplete = o.route_can_complete ? 1u : 0u;
    m.RouteEnergyToGo_kWh = o.route_energy_kWh;
    // No route: NotAvailable (raw 3; the DBC range [0|1] would saturate a physical 3 to Yes).
    const auto not_available = +[](bus::Est_Route::Raw& r) {
      r.RouteCanComplete = bus::Est_Route::Meta::RouteCanComplete::kNotAvailable;
    };
    send(m, schedule_[kRoute], now_us, o.route_valid ? nullptr : not_available);
  }
  if (due(schedule_[kStatus], bus::Est_Status::kCycleTime_ms)) {
    bus::Est_Status m{};
    // The faults of every tick since the last Est_Status: a jump or a bad sample lasts a
    // tick or two, the status frame comes every 100 ms.
    const std::uint32_t faults = status_faults_ | o.faults;
    status_faults_ = 0;
    std::uint8_t stale = 0, range = 0, jump = 0;
    for (std::size_t i = 0; i < estimator::kSignalCount; ++i) {
      const auto s = static_cast<Signal>(i);
      if ((faults & estimator::fault_bit(s, SignalFault::kStale)) != 0) stale |= mask_bit(s);
      if ((faults & estimator::fault_bit(s, SignalFault::kRange)) != 0) range |= mask_bit(s);
      if ((faults & estimator::fault_bit(s, SignalFault::kJump)) != 0) jump |= mask_bit(s);
    }
    m.FaultStale = stale != 0 ? 1u : 0u;
    m.FaultOutOfRange = range != 0 ? 1u : 0u;
    m.FaultImplausibleJump = jump != 0 ? 1u : 0u;
    m.FaultTimeBackwards = (faults & estimator::kFaultTimeBackwards) != 0 ? 1u : 0u;
    m.CurrentSource = static_cast<std::uint8_t>(o.current_source);  // 0 measured, 1 eq. 17, 2 model
    m.StaleSignalMask = stale;
    m.OutOfRangeSignalMask = range;
    m.JumpSignalMask = jump;
    m.TickOverrunCount = fc.overrun > 0xFFFFu ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(fc.overrun);
    send(m, schedule_[kStatus], now_us);
  }
  if (due(schedule_[kFaults], bus::Est_FaultCounters::kCycleTime_ms)) {
    std::uint64_t sums[estimator::kSignalFaultCount] = {};
    for (const auto& per_signal : fc.signal) {
      for (std::size_t f = 0; f < estimator::kSignalFaultCount; ++f) sums[f] += per_signal[f];
    }
    bus::Est_FaultCounters m{};
    m.StaleCount = saturate_u8(sums[static_cast<std::size_t>(SignalFault::kStale)]);
    m.OutOfRangeCount = saturate_u8(sums[static_cast<std::size_t>(SignalFault::kRange)]);
    m.ImplausibleJumpCount = saturate_u8(sums[static_cast<std::size_t>(SignalFault::kJump)]);
    m.TimeBackwardsCount = saturate_u8(fc.time_backwards);
    m.FallbackCount = saturate_u8(fc.current_fallback);
    m.DecodeErrorCount = saturate_u8(counters_.decode_errors);
    send(m, schedule_[kFaults], now_us);
  }
  if (due(schedule_[kVersion], bus::Est_Version::kCycleTime_ms)) {
    bus::Est_Version m{};
    m.FwVersionMajor = kFirmwareVersion.major;
    m.FwVersionMinor = kFirmwareVersion.minor;
    m.FwVersionPatch = kFirmwareVersion.patch;
    m.ParamHash = param_hash_;
    send(m, schedule_[kVersion], now_us);
  }
}

}  // namespace busrange::app
