#include "firmware/app/outputs.hpp"

#include <type_traits>

#include "dbc/busrange_dbc_bus.hpp"
#include "dbc/fixed_decode.hpp"
#include "dbc/runtime.hpp"
#include "firmware/model/fixed_units.hpp"

namespace busrange::app {

namespace bus = dbc::bus;
using estimator::Signal;
using estimator::SignalFault;

namespace {

constexpr std::uint8_t saturate_u8(std::uint64_t v) { return v > 255u ? 255u : static_cast<std::uint8_t>(v); }

// The raw values of an Est_* message.
template <typename M>
typename M::Raw raw_of(const M& msg) {
  typename M::Raw raw{};
  // kOutOfRange is not an error here: the frame holds the nearest value it can (docs/can.md).
  static_cast<void>(bus::to_raw(msg, raw));
  return raw;
}

// The frame of an Est_* message: its raw values, AliveCounter and Checksum (docs/can.md
// "Alive counter and checksum").
template <typename M>
hal::CanFrame frame_of(typename M::Raw raw, std::uint8_t alive_counter) {
  raw.AliveCounter = static_cast<std::uint8_t>(alive_counter & 0x0Fu);
  hal::CanFrame f;
  f.id = M::kId;
  f.extended = M::kExtended;
  f.length = static_cast<std::uint8_t>(M::kLength);
  // Cannot fail: the frame's buffer is longer than kLength.
  static_cast<void>(bus::pack(raw, Span<std::uint8_t>(f.data.data(), M::kLength)));
  f.data[M::kLength - 1] = dbc::frame_checksum(M::kId, f.data.data(), M::kLength);
  return f;
}

template <typename M>
hal::CanFrame frame_of(const M& msg, std::uint8_t alive_counter) {
  return frame_of<M>(raw_of(msg), alive_counter);
}

// A count, flag or code into its signal's raw value (the DBC's factor 1, offset 0: raw = value),
// held in the raw range as to_raw() holds it. Filled raw, these messages need no to_raw() (1.1
// KB of the ECU's flash for the four).
template <typename Meta>
typename Meta::RawType raw_count(std::uint64_t v) {
  static_assert(Meta::kFactorExact == 1.0 && Meta::kOffsetExact == 0.0 && Meta::kRawMin == 0, "a count's raw value");
  const auto hi = static_cast<std::uint64_t>(Meta::kRawMax);
  return static_cast<typename Meta::RawType>(v > hi ? hi : v);
}

// A Fixed output into its signal's raw value; kUnit: one unit of the output in the signal's
// unit (100: a SoC fraction in %, a current in hA in A). Scaled at compile time, no float.
template <typename Meta, int kUnit, typename T>
typename Meta::RawType fixed_raw(T v) {
  constexpr dbc::FixedOutput<Meta, T::kFractionBits> kOut(static_cast<double>(kUnit));
  static_assert(kOut.valid(), "the signal's scaling in this unit");
  return kOut.raw(v);
}

}  // namespace

std::uint8_t mask_bit(Signal s) {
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

// The outputs' units in fixed point: SoC a fraction, the model's current in hA, energy kWh,
// distance km, consumption kWh/km (the estimator's outputs, estimator.hpp).
static_assert(model::FixedUnits::kCurrent_A == 100.0, "Est_Soc's current from hA");

template <typename T>
hal::CanFrame make_est_soc(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter) {
  using Meta = bus::Est_Soc::Meta;
  bus::Est_Soc::Raw raw{};
  if constexpr (std::is_floating_point_v<T>) {
    bus::Est_Soc m{};
    m.SocMeasured_pct = static_cast<float>(o.soc * T(100));
    m.SocModel_pct = static_cast<float>(o.soc_model * T(100));
    m.PredictedBattCurrent_A = static_cast<float>(o.model_current_A);
    raw = raw_of(m);
  } else {
    raw.SocMeasured_pct = fixed_raw<Meta::SocMeasured_pct, 100>(o.soc);
    raw.SocModel_pct = fixed_raw<Meta::SocModel_pct, 100>(o.soc_model);
    raw.PredictedBattCurrent_A = fixed_raw<Meta::PredictedBattCurrent_A, 100>(o.model_current_A);
  }
  if (!o.soc_valid) {
    // No voltage yet and no record: soc.initial_soc is a placeholder, NotAvailable on the bus.
    raw.SocMeasured_pct = Meta::SocMeasured_pct::kNotAvailable;
    raw.SocModel_pct = Meta::SocModel_pct::kNotAvailable;
  }
  return frame_of<bus::Est_Soc>(raw, alive_counter);
}

template <typename T>
hal::CanFrame make_est_energy(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter) {
  if constexpr (std::is_floating_point_v<T>) {
    bus::Est_Energy m{};
    m.EnergyConsumed_kWh = static_cast<float>(o.consumed_kWh);
    m.EnergyRegenerated_kWh = static_cast<float>(o.regenerated_kWh);
    m.TripDistance_km = static_cast<float>(o.distance_km);
    return frame_of(m, alive_counter);
  } else {
    using Meta = bus::Est_Energy::Meta;
    bus::Est_Energy::Raw raw{};
    raw.EnergyConsumed_kWh = fixed_raw<Meta::EnergyConsumed_kWh, 1>(o.consumed_kWh);
    raw.EnergyRegenerated_kWh = fixed_raw<Meta::EnergyRegenerated_kWh, 1>(o.regenerated_kWh);
    raw.TripDistance_km = fixed_raw<Meta::TripDistance_km, 1>(o.distance_km);
    return frame_of<bus::Est_Energy>(raw, alive_counter);
  }
}

template <typename T>
hal::CanFrame make_est_consumption(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter) {
  if constexpr (std::is_floating_point_v<T>) {
    bus::Est_Consumption m{};
    m.ConsumptionTrip_kWhPerKm = static_cast<float>(o.trip_kWh_per_km);
    m.ConsumptionRolling_kWhPerKm = static_cast<float>(o.window_kWh_per_km);
    return frame_of(m, alive_counter);
  } else {
    using Meta = bus::Est_Consumption::Meta;
    bus::Est_Consumption::Raw raw{};
    raw.ConsumptionTrip_kWhPerKm = fixed_raw<Meta::ConsumptionTrip_kWhPerKm, 1>(o.trip_kWh_per_km);
    raw.ConsumptionRolling_kWhPerKm = fixed_raw<Meta::ConsumptionRolling_kWhPerKm, 1>(o.window_kWh_per_km);
    return frame_of<bus::Est_Consumption>(raw, alive_counter);
  }
}

template <typename T>
hal::CanFrame make_est_range(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter) {
  using Meta = bus::Est_Range::Meta;
  bus::Est_Range::Raw raw{};
  bool valid = o.range_valid;
  if constexpr (std::is_floating_point_v<T>) {
    bus::Est_Range m{};
    m.RangeRemaining_km = static_cast<float>(o.range_km);
    m.RangeLow_km = static_cast<float>(o.range_low_km);
    m.RangeHigh_km = static_cast<float>(o.range_high_km);
    const auto finite = [](float v) { return v - v == 0.0f; };  // false for NaN and inf
    valid = valid && finite(m.RangeRemaining_km) && finite(m.RangeLow_km) && finite(m.RangeHigh_km);
    raw = raw_of(m);
  } else {  // always finite
    raw.RangeRemaining_km = fixed_raw<Meta::RangeRemaining_km, 1>(o.range_km);
    raw.RangeLow_km = fixed_raw<Meta::RangeLow_km, 1>(o.range_low_km);
    raw.RangeHigh_km = fixed_raw<Meta::RangeHigh_km, 1>(o.range_high_km);
  }
  if (!valid) {
    // Set at the raw level: no range is NotAvailable, not a valid 0 km.
    raw.RangeRemaining_km = Meta::RangeRemaining_km::kNotAvailable;
    raw.RangeLow_km = Meta::RangeLow_km::kNotAvailable;
    raw.RangeHigh_km = Meta::RangeHigh_km::kNotAvailable;
  }
  return frame_of<bus::Est_Range>(raw, alive_counter);
}

template <typename T>
hal::CanFrame make_est_route(const estimator::EstimatorOutputs<T>& o, std::uint8_t alive_counter) {
  using Meta = bus::Est_Route::Meta;
  bus::Est_Route::Raw raw{};
  if constexpr (std::is_floating_point_v<T>) {
    bus::Est_Route m{};
    m.RouteSocAtEnd_pct = static_cast<float>(o.route_end_soc * T(100));
    m.RouteCanComplete = o.route_can_complete ? 1u : 0u;
    m.RouteEnergyToGo_kWh = static_cast<float>(o.route_energy_kWh);
    raw = raw_of(m);
  } else {
    raw.RouteSocAtEnd_pct = fixed_raw<Meta::RouteSocAtEnd_pct, 100>(o.route_end_soc);
    raw.RouteCanComplete = o.route_can_complete ? 1u : 0u;
    raw.RouteEnergyToGo_kWh = fixed_raw<Meta::RouteEnergyToGo_kWh, 1>(o.route_energy_kWh);
  }
  // Set at the raw level: the DBC range [0|1] would saturate a physical 3 to Yes.
  if (!o.route_valid) raw.RouteCanComplete = Meta::RouteCanComplete::kNotAvailable;
  return frame_of<bus::Est_Route>(raw, alive_counter);
}

template <typename T>
hal::CanFrame make_est_status(const estimator::EstimatorOutputs<T>& o, std::uint32_t faults,
                              const estimator::FaultCounters& counters, std::uint8_t alive_counter) {
  std::uint8_t stale = 0, range = 0, jump = 0;
  for (std::size_t i = 0; i < estimator::kSignalCount; ++i) {
    const auto s = static_cast<Signal>(i);
    if ((faults & estimator::fault_bit(s, SignalFault::kStale)) != 0) stale |= mask_bit(s);
    if ((faults & estimator::fault_bit(s, SignalFault::kRange)) != 0) range |= mask_bit(s);
    if ((faults & estimator::fault_bit(s, SignalFault::kJump)) != 0) jump |= mask_bit(s);
  }
  using Meta = bus::Est_Status::Meta;
  bus::Est_Status::Raw raw{};
  raw.FaultStale = raw_count<Meta::FaultStale>(stale != 0 ? 1u : 0u);
  raw.FaultOutOfRange = raw_count<Meta::FaultOutOfRange>(range != 0 ? 1u : 0u);
  raw.FaultImplausibleJump = raw_count<Meta::FaultImplausibleJump>(jump != 0 ? 1u : 0u);
  raw.FaultTimeBackwards = raw_count<Meta::FaultTimeBackwards>((faults & estimator::kFaultTimeBackwards) != 0 ? 1u : 0u);
  raw.FaultFramesLost = raw_count<Meta::FaultFramesLost>((faults & estimator::kFaultFramesLost) != 0 ? 1u : 0u);
  // 0 measured, 1 eq. 17, 2 model
  raw.CurrentSource = raw_count<Meta::CurrentSource>(static_cast<std::uint8_t>(o.current_source));
  raw.StaleSignalMask = raw_count<Meta::StaleSignalMask>(stale);
  raw.OutOfRangeSignalMask = raw_count<Meta::OutOfRangeSignalMask>(range);
  raw.JumpSignalMask = raw_count<Meta::JumpSignalMask>(jump);
  raw.TickOverrunCount = raw_count<Meta::TickOverrunCount>(counters.overrun > 0xFFFFu ? 0xFFFFu : counters.overrun);
  return frame_of<bus::Est_Status>(raw, alive_counter);
}

hal::CanFrame make_est_fault_counters(const estimator::FaultCounters& counters, std::uint32_t decode_errors,
                                      std::uint8_t alive_counter) {
  std::uint64_t sums[estimator::kSignalFaultCount] = {};
  for (const auto& per_signal : counters.signal) {
    for (std::size_t f = 0; f < estimator::kSignalFaultCount; ++f) sums[f] += per_signal[f];
  }
  using Meta = bus::Est_FaultCounters::Meta;
  bus::Est_FaultCounters::Raw raw{};
  raw.StaleCount = raw_count<Meta::StaleCount>(saturate_u8(sums[static_cast<std::size_t>(SignalFault::kStale)]));
  raw.OutOfRangeCount = raw_count<Meta::OutOfRangeCount>(saturate_u8(sums[static_cast<std::size_t>(SignalFault::kRange)]));
  raw.ImplausibleJumpCount =
      raw_count<Meta::ImplausibleJumpCount>(saturate_u8(sums[static_cast<std::size_t>(SignalFault::kJump)]));
  raw.TimeBackwardsCount = raw_count<Meta::TimeBackwardsCount>(saturate_u8(counters.time_backwards));
  raw.FallbackCount = raw_count<Meta::FallbackCount>(saturate_u8(counters.current_fallback));
  raw.DecodeErrorCount = raw_count<Meta::DecodeErrorCount>(saturate_u8(decode_errors));
  return frame_of<bus::Est_FaultCounters>(raw, alive_counter);
}

hal::CanFrame make_est_version(const FirmwareVersion& version, std::uint32_t param_hash, std::uint8_t alive_counter) {
  using Meta = bus::Est_Version::Meta;
  bus::Est_Version::Raw raw{};
  raw.FwVersionMajor = raw_count<Meta::FwVersionMajor>(version.major);
  raw.FwVersionMinor = raw_count<Meta::FwVersionMinor>(version.minor);
  raw.FwVersionPatch = raw_count<Meta::FwVersionPatch>(version.patch);
  raw.ParamHash = raw_count<Meta::ParamHash>(param_hash);
  return frame_of<bus::Est_Version>(raw, alive_counter);
}

hal::CanFrame make_est_diag(const estimator::FaultCounters& counters, ConfigSource source, std::uint8_t alive_counter,
                            std::uint32_t saturations) {
  using Meta = bus::Est_Diag::Meta;
  bus::Est_Diag::Raw raw{};
  raw.NonFiniteCount = raw_count<Meta::NonFiniteCount>(saturate_u8(std::uint64_t{counters.non_finite} + saturations));
  raw.SpeedGapsBridged = raw_count<Meta::SpeedGapsBridged>(saturate_u8(counters.speed_gaps_bridged));
  raw.SpeedGapsFlagged = raw_count<Meta::SpeedGapsFlagged>(saturate_u8(counters.speed_gaps_flagged));
  raw.ConfigSource = raw_count<Meta::ConfigSource>(static_cast<std::uint8_t>(source));
  // Saturates below 0xFB00, where J1939 starts its NotAvailable/Error raw values.
  raw.FramesLostCount = raw_count<Meta::FramesLostCount>(counters.frames_lost > 64255u ? 64255u : counters.frames_lost);
  return frame_of<bus::Est_Diag>(raw, alive_counter);
}

#define BUSRANGE_OUTPUTS_OF(T)                                                                                  \
  template hal::CanFrame make_est_soc(const estimator::EstimatorOutputs<T>&, std::uint8_t);                    \
  template hal::CanFrame make_est_energy(const estimator::EstimatorOutputs<T>&, std::uint8_t);                 \
  template hal::CanFrame make_est_consumption(const estimator::EstimatorOutputs<T>&, std::uint8_t);            \
  template hal::CanFrame make_est_range(const estimator::EstimatorOutputs<T>&, std::uint8_t);                  \
  template hal::CanFrame make_est_route(const estimator::EstimatorOutputs<T>&, std::uint8_t);                  \
  template hal::CanFrame make_est_status(const estimator::EstimatorOutputs<T>&, std::uint32_t,                 \
                                         const estimator::FaultCounters&, std::uint8_t);
BUSRANGE_OUTPUTS_OF(float)
BUSRANGE_OUTPUTS_OF(double)
BUSRANGE_OUTPUTS_OF(model::ModelFixed)
#undef BUSRANGE_OUTPUTS_OF

bool OutputSlot::due(std::int64_t now_us, std::uint32_t cycle_ms) {
  const std::int64_t cycle_us = static_cast<std::int64_t>(cycle_ms) * 1000;
  if (now_us < next_us_ && next_us_ - now_us <= cycle_us) return false;
  const bool on_time = now_us >= next_us_ && now_us - next_us_ < cycle_us;
  next_us_ = on_time ? next_us_ + cycle_us : now_us + cycle_us;
  return true;
}

std::uint8_t OutputSlot::take_alive_counter() {
  const std::uint8_t now = alive_counter_;
  alive_counter_ = static_cast<std::uint8_t>((alive_counter_ + 1u) & 0x0Fu);
  return now;
}

}  // namespace busrange::app
