// Estimator: the pure core of the range estimator. Inputs and dt in, outputs out; no
// heap, no I/O, no clock. Templated on the scalar (double: host reference, float: ECU)
// and on the regen block of its bus model (model/regen.hpp).
//
// Per tick (step):
//  1. Signal checks (signals.hpp): stale, out of range, implausible jump; dt < 0 or NaN
//     is "time going backwards" and integrates nothing; dt is capped at kMaxDt_s.
//  2. Acceleration from the speed signal at its own rate: on each accepted speed sample,
//     a = (v - v_prev) / (its interval), low-passed to first order with accel_tau_s; held
//     between samples, so the 10 ms model never sees a differentiated step.
//  3. Bus model (measured speed, that acceleration, grade 0, aux power = measured aux
//     current x voltage) -> modelled current, voltage and (own counter) modelled SoC.
//  4. Current source, in this order: measured battery current; else motor + aux inverter
//     currents (eq. 17); else the modelled current. Voltage: measured, else modelled.
//  5. Measured SoC: the current in an integer Coulomb counter. At rest (|I| < rest_current_A
//     for rest_time_s) it is pulled towards the OCV-table SoC of V + R0 I with a first-order
//     blend (time constant ocv_blend_tau_s): no jump. The table has no temperature axis
//     (it is the 25 degC curve), so the correction is inhibited when the measured pack
//     temperature lies outside [rest_min_temp_C, rest_max_temp_C].
//  6. Capacity: at the start of each rest, delta charge / delta SoC_ocv since the previous
//     rest, if |delta SoC| >= capacity_min_delta_soc, updates the capacity with gain
//     capacity_gain, bounded to [capacity_min, capacity_max] x nominal.
//  7. Energy (V x I), distance (integral of speed), kWh/km for the trip and over the last
//     window_m of distance (a ring of fixed segments).
//  8. Range = usable energy down to the reserve SoC / expected consumption (see range()).
//  9. Route completion, time-sliced (route.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/common/status.hpp"
#include "firmware/estimator/config.hpp"
#include "firmware/estimator/integral.hpp"
#include "firmware/estimator/nv_record.hpp"
#include "firmware/estimator/route.hpp"
#include "firmware/estimator/signals.hpp"
#include "firmware/model/bus_model.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/lookup_table.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {

inline constexpr std::size_t kWindowSegments = 50;
inline constexpr std::size_t kTempRing = 16;  // temperature samples for the heater's slope

enum class CurrentSource : std::uint8_t { kBattery = 0, kInverters, kModel };

constexpr const char* to_string(CurrentSource s) {
  switch (s) {
    case CurrentSource::kBattery: return "battery";
    case CurrentSource::kInverters: return "inverters";
    case CurrentSource::kModel: return "model";
  }
  return "unknown";
}

// Faults beyond the per-signal bits (fault_bit(signal, fault), bits 0..20).
enum EstimatorFault : std::uint32_t {
  kFaultTimeBackwards = 1u << 24,
  kFaultOverrun = 1u << 25,          // set by the task (note_overrun)
  kFaultCurrentFallback = 1u << 26,  // battery current lost: inverters or model in use
  kFaultNvInvalid = 1u << 27,        // the stored record was unusable (set by restore)
};

struct FaultCounters {
  std::array<std::array<std::uint32_t, kSignalFaultCount>, kSignalCount> signal{};
  std::uint32_t time_backwards = 0;
  std::uint32_t overrun = 0;
  std::uint32_t current_fallback = 0;  // times the source left the battery current
};

template <typename T>
struct EstimatorInputs {
  std::array<SignalSample<T>, kSignalCount> signals{};
  // BMS charge current limit (BMS_Limits.BattChargeLimit_A, A, >= 0). Not a monitored
  // signal (no fault bits): used while fresher than charge_limit_timeout_s, else ignored.
  SignalSample<T> charge_limit_A{};
  SignalSample<T>& operator[](Signal s) { return signals[index(s)]; }
  const SignalSample<T>& operator[](Signal s) const { return signals[index(s)]; }
};

template <typename T>
struct EstimatorOutputs {
  // State of charge and health
  T soc = T(0);              // measured (Coulomb + OCV), 0..1
  T soc_model = T(0);        // the model's own Coulomb count from the same start
  T capacity_Ah = T(0);      // estimated usable capacity
  T soh = T(0);              // capacity / nominal
  T soc_uncertainty = T(0);  // stated: OCV accuracy + current-sensor drift since (fraction)
  bool resting = false;      // the pack has rested long enough for OCV
  bool ocv_correcting = false;
  // Current
  T battery_current_A = T(0);  // the one counted (see source)
  CurrentSource current_source = CurrentSource::kBattery;
  T model_current_A = T(0);
  T battery_voltage_V = T(0);
  T accel_m_s2 = T(0);
  // Energy
  T consumed_kWh = T(0);
  T regenerated_kWh = T(0);
  T distance_km = T(0);
  T trip_kWh_per_km = T(0);
  T window_kWh_per_km = T(0);
  T model_kWh_per_km = T(0);   // the model's rate for the route ahead (or the window)
  T expected_kWh_per_km = T(0);
  T regen_clipped_kWh_per_km = T(0);  // regen the charge limit cuts now (window), expected back
  T regen_clip_ratio = T(1);          // k: measured / model regen at the measured limit
  bool heater_on = false;             // the battery heater taken as on (see EstimatorConfig)
  T heater_remaining_kWh = T(0);      // its energy until the pack reaches heater_off_C (0: off)
  T heater_cycle_kW = T(0);           // its mean power once it cycles (learnt slopes; 0: not known)
  // Range
  T usable_kWh = T(0);        // down to the reserve SoC
  T range_km = T(0);
  T range_low_km = T(0);      // band: consumption + spread, SoC - uncertainty (see update_range)
  T range_high_km = T(0);     // consumption - spread, SoC + uncertainty
  // Route
  bool route_valid = false;
  bool route_can_complete = false;
  T route_end_soc = T(0);
  T route_energy_kWh = T(0);  // battery energy over the rest of the route
  // Faults
  std::uint32_t faults = 0;
};

template <typename T, typename Regen = model::RegenEfficiencyTable<T>>
class Estimator {
 public:
  static constexpr double kMaxDt_s = 1.0;  // a longer gap is not integrated beyond this

  Estimator(const VehicleParams& p, const EstimatorConfig& c) : Estimator(p, c, Regen(p)) {}
  Estimator(const VehicleParams& p, const EstimatorConfig& c, const Regen& regen);

  // At power-up, before the first step: the stored record and how long the bus was off
  // (0 if unknown). Rested long enough: the first step with |I| < power_up_current_A sets
  // the SoC from OCV at once (nothing has been shown yet, so nothing jumps).
  // Returns: kOk; kParseError (record unusable: the SoC will come from the first voltage).
  Status restore(Span<const std::uint8_t> record, double off_time_s);
  // What to store; `now_us` is stamped into the record.
  PersistentState persistent_state(std::int64_t now_us) const;

  // Replaces the route profile. Returns: kOk; kInvalidArgument (fewer than two points).
  Status set_route(const RouteProfile& profile) { return route_.set_profile(profile); }

  const EstimatorOutputs<T>& step(const EstimatorInputs<T>& in, T dt_s);

  // The 10 ms task reports a tick that overran its period.
  void note_overrun() {
    ++counters_.overrun;
    overrun_pending_ = true;
  }

  const EstimatorOutputs<T>& outputs() const { return out_; }
  const FaultCounters& counters() const { return counters_; }
  const SignalMonitor<T>& monitor(Signal s) const { return monitors_[index(s)]; }
  const model::BusModel<T, Regen>& bus() const { return bus_; }
  double capacity_As() const { return capacity_As_; }

  // Battery energy from `soc_low` to `soc_high` at OCV (J): capacity x the integral of
  // the pack OCV over SoC (exact for the piecewise-linear table).
  T energy_between_J(T soc_low, T soc_high) const;

 private:
  struct Segment {
    std::int64_t distance_um = 0;
    std::int64_t energy_mJ = 0;
    std::int64_t model_energy_mJ = 0;
    std::int64_t regen_mJ = 0;              // measured regen (battery side)
    std::int64_t model_regen_limit_mJ = 0;  // model regen at full efficiency, clipped at the BMS limit
    std::int64_t model_regen_free_mJ = 0;   // same, clipped at the vehicle's max charge current
    std::int64_t heater_mJ = 0;             // battery heater (taken as on) x dt
    std::int64_t aux_mJ = 0;                // aux inverter current x voltage x dt (time energy)
    std::int64_t time_ms = 0;
  };

  T usable_energy_J(T soc) const { return energy_between_J(reserve_soc_, soc); }
  void update_rest(T current_A, T voltage_V, bool current_measured, bool voltage_measured, T dt);
  void set_soc_from_ocv(T soc_ocv, bool precise);
  void update_capacity(T soc_ocv);
  void update_window(const Segment& d);
  void update_heater(T dt);
  void update_range();
  void sanitize();

  EstimatorConfig config_;
  model::BusModel<T, Regen> bus_;
  std::array<SignalMonitor<T>, kSignalCount> monitors_{};
  numerics::Table1D<T, kOcvTableCapacity> pack_ocv_;
  T reserve_soc_;
  T nominal_capacity_As_;
  T r0_ohm_;
  T default_aux_power_W_;
  T regen_eff_ref_;       // the regen table's maximum (where the pack takes charge freely)
  T free_charge_limit_A_; // the vehicle's max charge current
  T charge_limit_A_ = T(0);
  T charge_limit_age_s_ = T(1.0e6f);
  bool have_charge_limit_ = false;
  double nominal_capacity_As_d_;
  double capacity_As_;
  numerics::CoulombCounter<T> soc_counter_;
  numerics::CoulombCounter<T> model_counter_;
  bool soc_known_ = false;  // false: the first voltage sets it
  bool model_soc_started_ = false;
  // Rest and capacity
  T rest_s_ = T(0);
  bool resting_ = false;
  bool power_up_snap_ = false;
  bool refine_pending_ = false;  // SoC set from the link voltage; the pack meter may refine it
  T since_init_s_ = T(0);
  Integral<T> drift_As_{numerics::CoulombCounter<T>::kUnit_As};  // current-sensor drift since the OCV
  Integral<T> charge_since_anchor_{numerics::CoulombCounter<T>::kUnit_As};
  T anchor_soc_ = T(-1);
  // Acceleration
  T accel_ = T(0);
  T speed_prev_ = T(0);
  T since_speed_s_ = T(0);
  bool have_speed_prev_ = false;
  // Energy
  Integral<T> consumed_{1e-3};     // mJ
  Integral<T> regenerated_{1e-3};
  Integral<T> model_energy_{1e-3};
  Integral<T> distance_{1e-6};     // um
  std::array<Segment, kWindowSegments> window_{};
  std::size_t window_head_ = 0;    // the segment being filled
  std::size_t window_full_ = 0;    // closed segments in the ring
  Segment window_sum_{};          // over the whole ring
  std::int64_t segment_um_;
  Integral<T> heater_energy_{1e-3};  // mJ, trip
  Integral<T> trip_time_{1e-3};      // ms, trip (mean speed with stops and layovers)
  // Battery heater: temperature ring and state
  std::array<T, kTempRing> temp_ring_{};
  std::size_t temp_head_ = 0;   // next slot
  std::size_t temp_count_ = 0;
  T temp_since_s_ = T(0);
  bool heater_latched_ = false; // the BMS rule (below heater_on_C, until above heater_off_C)
  bool heater_on_ = false;
  T heater_slope_C_s_ = T(0);   // over the ring, 0 until it is full
  T heater_temp_C_ = T(0);      // the last usable pack temperature
  T heater_rise_C_s_ = T(0);    // the steepest heating slope of the present (or last) heater phase
  T heater_rise_prev_C_s_ = T(0);  // that of the heater phase before (0: none)
  bool heater_was_on_ = false;
  T heater_fall_C_s_ = T(0);    // last cooling slope after a heater phase (0: none seen)
  // Route
  RoutePredictor<T, Regen> route_;
  // Faults
  FaultCounters counters_{};
  bool overrun_pending_ = false;
  std::uint32_t sticky_faults_ = 0;
  bool on_fallback_ = false;
  EstimatorOutputs<T> out_{};
};

extern template class Estimator<double>;
extern template class Estimator<float>;

}  // namespace busrange::estimator

#include "firmware/estimator/estimator_impl.hpp"
