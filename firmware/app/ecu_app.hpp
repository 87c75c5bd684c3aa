// EcuApp: the 10 ms task, thin. Per tick:
//  1. drain the CanBus's received frames: the first kMaxFramesPerTick are decoded, the rest
//     of this tick's period are received and dropped (counted in frames_dropped; the tick
//     counts as an overrun: kFaultOverrun, Est_Status TickOverrunCount), never left for the
//     next tick; over the budget, a frame stamped before this tick's period (the bus's time
//     went back) is held for the next tick and ends the drain;
//  2. decode them with the generated DBC code (dbc/busrange.dbc): dispatch_to_Estimator calls
//     the message's handler on_<Message> (named in its DBC comment), which puts the values
//     into the signal store: value in the estimator's unit of it (SI for a float), fresh since
//     the last tick, the decoder's validity, the frame's age; in fixed point
//     dispatch_raw_to_Estimator hands the handler the raw values, which it scales in integers
//     (dbc/fixed_decode.hpp): no float on an ECU without an FPU;
//  3. step the estimator (its scalar: float on the M4F, Fixed on the M3);
//  4. send the Est_* messages at their DBC cycle times, each made by its make_est_*
//     (outputs.hpp: AliveCounter +1 mod 16 per message, Checksum CRC-8 SAE J1850).
// Key-off (Body_Status.KeyState falls from Run/Start to Off, Accessory or Charging) ends the
// day's driving (the estimator folds its consumption per SoC band) and writes the record to
// NvStorage; so does the end of a depot charge (Charging to Off) and save() (periodic or at
// shutdown, by the caller).
// Core code: no heap, no exceptions; the caller owns the bus, the storage and the clock.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "dbc/busrange_dbc_bus.hpp"
#include "firmware/app/outputs.hpp"
#include "firmware/app/route_table.hpp"
#include "firmware/common/status.hpp"
#include "firmware/estimator/estimator.hpp"
#include "firmware/model/fixed_units.hpp"
#include "firmware/numerics/rescale.hpp"
#include "hal/can_bus.hpp"
#include "hal/nv_storage.hpp"

namespace busrange::app {

// The app's scalars: float (the M4F's FPU), Fixed (the M3, no FPU; issue 13) and, on the host,
// double (the reference the fixed build is held to).
using FixedScalar = model::ModelFixed;
template <typename S>
using AppEstimatorT = estimator::Estimator<S>;
using AppEstimator = AppEstimatorT<Scalar>;
using FixedAppEstimator = AppEstimatorT<FixedScalar>;

inline constexpr std::size_t kMaxFramesPerTick = 256;
inline constexpr std::int64_t kTickPeriod_us = 10000;
// A frame's age is taken as it is up to this (stale long before: 3 cycle times); beyond, the
// receive clock is off the tick clock's. Within seconds_from_us's exact range.
inline constexpr std::int64_t kMaxFrameAge_us = 1'000'000;
// A tick more than this after the last is a gap, counted and flagged by the estimator
// (FaultCounters::time_gaps, kFaultTimeBackwards); a replay jumps over it
// (hal::ReplayOptions::max_gap_us) instead of ticking through it.
inline constexpr std::int64_t kMaxTickGap_us = 60'000'000;
static_assert(kMaxTickGap_us == static_cast<std::int64_t>(estimator::FaultHandler<Scalar>::kMaxTimeGap_s * 1e6),
              "one gap limit for the app and the estimator");

// Microseconds to seconds in float, without double: the ECU's FPU is single precision, and a
// double here linked soft-float helpers into every tick (the frame age, the tick's dt). For
// |us| <= 2^24 (16.7 s: every frame age, every ordinary tick) the integer converts exactly and
// us / 1e6f is one correctly rounded division: the same float as the expression it replaced,
// (float)((double)us * 1e-6) (test_app checks every one of those values). Beyond, whole
// seconds and the rest are converted apart; the estimator only compares such a dt with 0 and
// its 60 s gap limit and caps it at 1 s, and those comparisons come out as before (checked
// over +-2^27 us around them).
constexpr float seconds_from_us(std::int64_t us) {
  constexpr std::int64_t kExact = std::int64_t{1} << 24;
  if (us >= -kExact && us <= kExact) return static_cast<float>(static_cast<std::int32_t>(us)) / 1e6f;
  return static_cast<float>(us / 1'000'000) + static_cast<float>(static_cast<std::int32_t>(us % 1'000'000)) / 1e6f;
}

namespace detail {
constexpr double cycle_s(std::uint32_t ms) { return static_cast<double>(ms) * 1e-3; }
// Microseconds into Fixed seconds: us x 2^F / 1e6 by one integer multiply and shift, its
// multiplier held to 2^-27: exact to 62 ms (every tick and frame age), 5 raw steps (19 us) short
// at 8,000 s.
inline constexpr numerics::AffineRescale kFixedSecondsPerUs(static_cast<double>(FixedScalar::kOne) * 1e-6, 0.0, 34);
}  // namespace detail

// Microseconds in the scalar's seconds. Float: seconds_from_us (a tick is 0.01f). Double (the
// host's reference): exactly, so its once-a-second range runs every 100 ticks as Fixed's does
// (a float's 0.01f sums to a second in 101). Fixed, in integers: held within +-kMaxAge_s
// (8,000 s, where the estimator holds every age, less its 5 raw steps; a night's off time it
// counts in us).
template <typename S>
constexpr S seconds_of(std::int64_t us) {
  if constexpr (std::is_same_v<S, double>) {
    return static_cast<double>(us) * 1e-6;
  } else if constexpr (std::is_floating_point_v<S>) {
    return seconds_from_us(us);
  } else {
    constexpr std::int64_t kMax_us = static_cast<std::int64_t>(estimator::EstimatorUnits<S>::kMaxAge_s) * 1'000'000;
    static_assert(kMax_us < (std::int64_t{1} << 34), "within the rescale's input");
    const std::int64_t held = us > kMax_us ? kMax_us : (us < -kMax_us ? -kMax_us : us);
    return S::from_raw(static_cast<std::int32_t>(detail::kFixedSecondsPerUs(held)));
  }
}

// `base` (the defaults, a loaded file or the generated table) with each signal's cycle time
// set from the DBC (the DBC is the one source of cycle times; a file cannot set them).
// constexpr: the ECU's estimator is built from it at compile time (table_estimator).
constexpr estimator::EstimatorConfig dbc_estimator_config(estimator::EstimatorConfig base = {}) {
  estimator::EstimatorConfig c = base;
  const auto set = [&c](estimator::Signal s, double cycle) { c.faults.signals[estimator::index(s)].cycle_s = cycle; };
  set(estimator::Signal::kVehicleSpeed, detail::cycle_s(dbc::bus::VehicleSpeed::kCycleTime_ms));
  set(estimator::Signal::kBatteryCurrent, detail::cycle_s(dbc::bus::BMS_BattCurrent::kCycleTime_ms));
  set(estimator::Signal::kBatteryVoltage, detail::cycle_s(dbc::bus::DcDc_Voltage::kCycleTime_ms));
  set(estimator::Signal::kBatteryTemperature, detail::cycle_s(dbc::bus::BMS_Temperature::kCycleTime_ms));
  set(estimator::Signal::kMotorInverterCurrent, detail::cycle_s(dbc::bus::TractionInverter_Current::kCycleTime_ms));
  set(estimator::Signal::kAuxInverterCurrent, detail::cycle_s(dbc::bus::AuxInverter_Current::kCycleTime_ms));
  set(estimator::Signal::kRouteDistanceToGo, detail::cycle_s(dbc::bus::Route_Command::kCycleTime_ms));
  set(estimator::Signal::kPackVoltage, detail::cycle_s(dbc::bus::PackMeter_Measure::kCycleTime_ms));
  // The range and the consumption rates are seen only in their messages.
  static_assert(dbc::bus::Est_Consumption::kCycleTime_ms == dbc::bus::Est_Range::kCycleTime_ms, "one range period");
  c.window.range_period_s = detail::cycle_s(dbc::bus::Est_Range::kCycleTime_ms);
  return c;
}

struct AppCounters {
  std::uint64_t ticks = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t frames_unknown = 0;   // ids this ECU does not receive (other nodes' traffic)
  std::uint64_t frames_dropped = 0;   // of frames_received, those over a tick's kMaxFramesPerTick
  std::uint64_t frames_remote = 0;    // of frames_received, remote (RTR) frames: never decoded
  std::uint64_t frames_error = 0;     // error frames (kBusError): never decoded, also in decode_errors
  std::uint32_t decode_errors = 0;    // wrong length, error frames
  std::uint64_t frames_sent = 0;
  std::uint32_t send_errors = 0;
  std::uint32_t nv_writes = 0;
  std::uint32_t nv_errors = 0;              // failed saves (key-off or save())
  std::uint32_t key_off_save_errors = 0;    // of those, at key-off: nobody else sees their Status
  std::int64_t max_frame_age_us = 0;  // the oldest a decoded frame was when its tick took it (its wait)
};

// What the app hands its estimator, for a host tool that runs a second estimator (another
// scalar) on the very same inputs: each step's inputs and dt, and the calls between steps.
// The route (set_route) is the tool's to give both. None is set on the ECU.
template <typename S>
class EstimatorTapT {
 public:
  virtual void restore(Span<const std::uint8_t> record, S off_time_s, std::int64_t off_time_us) = 0;
  virtual void step(const estimator::EstimatorInputs<S>& in, S dt_s, std::int32_t dt_us) = 0;
  virtual void end_of_drive() = 0;
  virtual void note_overrun() = 0;
  virtual void note_frames_lost(std::uint32_t n) = 0;

 protected:
  ~EstimatorTapT() = default;
};
using EstimatorTap = EstimatorTapT<Scalar>;

// S: the estimator's scalar (EcuApp: float; FixedEcuApp: Fixed, the M3's; DoubleEcuApp, the
// host's reference). Defined in ecu_app.cpp for those three.
template <typename S>
class EcuAppT {
 public:
  using ScalarType = S;
  using AppEstimator = AppEstimatorT<S>;
  using Outputs = estimator::EstimatorOutputs<S>;
  using Tap = EstimatorTapT<S>;

  // The ECU's own settings: the constant table the build generates from the vehicle and
  // configuration files (generated/config/ecu_config.hpp; ConfigSource::kGeneratedTable),
  // its estimator built at compile time (ecu_table.hpp).
  EcuAppT(hal::CanBus& bus, hal::NvStorage& nv);
  // An estimator built beforehand (the ECU's: table_estimator(), made at compile time,
  // ecu_table.hpp) and loaded_hash() of its vehicle and configuration.
  EcuAppT(const AppEstimator& estimator, std::uint32_t param_hash, ConfigSource source, hal::CanBus& bus,
          hal::NvStorage& nv);
  // `params` and the built-in estimator defaults (EstimatorConfig{}).
  EcuAppT(const VehicleParams& params, hal::CanBus& bus, hal::NvStorage& nv);
  // `config` as loaded (its cycle times are set from the DBC here). Est_Version carries
  // loaded_hash(params, that configuration). `network`: the regen block's network (PIML),
  // which must outlive the app; none (the default) runs the vehicle's table (PBM).
  EcuAppT(const VehicleParams& params, const estimator::EstimatorConfig& config, hal::CanBus& bus,
          hal::NvStorage& nv, ConfigSource source = ConfigSource::kFile, model::RegenNetworkRef<S> network = {});

  // Power-up: restores the stored record (off time from its stamp to `now_us`, the
  // clock must then be the one that stamped it). Returns: kOk; kNotFound (nothing
  // stored); kParseError (record unusable); kIoError. Every result leaves a working app.
  Status power_up(std::int64_t now_us);

  // One tick at `now_us`. Returns: kOk; kEndOfStream (the bus's stream has ended: a replayed
  // log at its end, or the bus's receive failed with kIoError, e.g. a truncated gzip log; the
  // replay bus's reader().error() then says why).
  Status tick(std::int64_t now_us);

  // Writes the record; a failure is counted in counters().nv_errors. Returns: kOk;
  // kBufferTooSmall; kIoError (the storage's).
  Status save(std::int64_t now_us);

  // The wake line dropped and the power latch holds the ECU for this call: a drive whose
  // key-off frame never came (Body_Status in a gap) is ended, then the record is saved.
  // Returns what save() returns.
  Status shut_down(std::int64_t now_us);

  // The route table and block (owned by the caller, alive while the app runs; nullptr: none).
  // With a table, Route_Command.RouteId picks the route: a RouteId found in the block at or
  // after the block's last route sets that route and the block's later ones (the look-ahead
  // runs to the block's end); a RouteId of the table not in the rest of the block sets that
  // route alone (a change off the block: it is driven, in laps, to the distance to go); an
  // unknown RouteId clears the route (nothing is predicted); RouteId 0 (no route) changes
  // nothing. Each change starts a new pass at once, and nothing is published for the new route
  // before it ends. Without a table the estimator's one route (set_route) is used whatever the
  // RouteId, as before the table.
  void set_route_table(const RouteTableRef<S>* table) {
    routes_ = table;
    route_id_ = 0;
    block_cursor_ = 0;
  }
  std::uint16_t route_id() const { return route_id_; }

  // The tick that just ran took longer than its period (measured by the caller).
  void note_overrun() {
    estimator_.note_overrun();
    if (tap_ != nullptr) tap_->note_overrun();
  }
  // Every call into the estimator is also made on `tap` (nullptr: none; it outlives the app).
  void set_tap(Tap* tap) { tap_ = tap; }

  AppEstimator& estimator() { return estimator_; }
  const AppEstimator& estimator() const { return estimator_; }
  const AppCounters& counters() const { return counters_; }
  // loaded_hash() of the vehicle and the configuration in use (Est_Version ParamHash).
  std::uint32_t param_hash() const { return param_hash_; }
  ConfigSource config_source() const { return config_source_; }

 private:
  // on_<Message> of every message the Estimator receives (ecu_app.cpp): from the decoded values
  // (floating point) or from the raw ones, in integers (fixed point). Not members: the
  // explicit instantiation of the app would keep out-of-line copies of their one-line handlers.
  template <typename App>
  friend struct DecodedRxHandler;
  template <typename App>
  friend struct RawRxHandler;
  enum Output : std::size_t { kSoc, kEnergy, kConsumption, kRange, kRoute, kStatus, kFaults, kVersion, kDiag, kOutputs };

  void drain(std::int64_t now_us, bool& end_of_stream);
  void select_route(std::uint16_t id);
  void end_of_drive() {
    estimator_.end_of_drive();
    if (tap_ != nullptr) tap_->end_of_drive();
  }
  void send_outputs(std::int64_t now_us);
  void transmit(hal::CanFrame frame, std::int64_t now_us);

  hal::CanBus& bus_;
  hal::NvStorage& nv_;
  AppEstimator estimator_;
  estimator::EstimatorInputs<S> inputs_{};
  std::array<OutputSlot, kOutputs> slots_{};
  AppCounters counters_{};
  std::uint32_t param_hash_;
  ConfigSource config_source_;
  std::int64_t last_tick_us_ = 0;
  bool have_tick_ = false;
  std::uint8_t key_state_ = 0xFF;  // not yet received
  std::uint32_t status_faults_ = 0;  // faults of every tick since the last Est_Status
  hal::CanFrame pending_{};          // received over the budget, stamped before the tick: held
  bool have_pending_ = false;
  std::uint32_t bus_lost_seen_ = 0;  // bus_.frames_lost() at the last tick
  const RouteTableRef<S>* routes_ = nullptr;  // the route table and block (none: the one route)
  Tap* tap_ = nullptr;
  std::size_t block_cursor_ = 0;                    // the block's route driven now (or last)
  std::uint16_t route_id_ = 0;                      // the RouteId in use (0: none yet)
  // No message is due while quiet_from_us_ <= now < quiet_until_us_ (send_outputs).
  std::int64_t quiet_from_us_ = 1;
  std::int64_t quiet_until_us_ = 0;
};

using EcuApp = EcuAppT<Scalar>;
using FixedEcuApp = EcuAppT<FixedScalar>;
// The double build: the host's reference for the fixed one (busrange-ecu --arithmetic double).
using DoubleEcuApp = EcuAppT<double>;
extern template class EcuAppT<Scalar>;
extern template class EcuAppT<double>;
extern template class EcuAppT<FixedScalar>;

}  // namespace busrange::app
