// The estimator's inputs and outputs (the app fills the one and sends the other).
#pragma once

#include <array>
#include <cstdint>

#include "firmware/estimator/signals.hpp"

namespace busrange::estimator {

enum class CurrentSource : std::uint8_t { kBattery = 0, kInverters, kModel };

constexpr const char* to_string(CurrentSource s) {
  switch (s) {
    case CurrentSource::kBattery: return "battery";
    case CurrentSource::kInverters: return "inverters";
    case CurrentSource::kModel: return "model";
  }
  return "unknown";
}

template <typename T>
struct EstimatorInputs {
  std::array<SignalSample<T>, kSignalCount> signals{};
  // BMS charge current limit (BMS_Limits.BattChargeLimit_A, A, >= 0). Not a monitored
  // signal (no fault bits): used while fresher than regen_clip.charge_limit_timeout_s.
  SignalSample<T> charge_limit_A{};
  // PackMeter_Measure.PackAbsCurrent_A (A, >= 0, the magnitude, sampled with the pack voltage):
  // the resistance learner's steps. Set with the pack voltage's sample (same frame; its
  // freshness); < 0: not valid.
  T pack_abs_current_A = T(-1);
  // On the depot charger (Body_Status.KeyState Charging): the charge is counted (SoC,
  // capacity) but it is no trip: no energy, regen, window or consumption is added.
  bool charging = false;
  SignalSample<T>& operator[](Signal s) { return signals[index(s)]; }
  const SignalSample<T>& operator[](Signal s) const { return signals[index(s)]; }
};

template <typename T>
struct EstimatorOutputs {
  // State of charge and health (SocTracker, CapacityLearner)
  T soc = T(0);              // measured (Coulomb + OCV), 0..1
  bool soc_valid = true;     // false until a voltage or the record gave it, and after a rested key-off
                             // until the OCV point (sent as NotAvailable)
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
  // Energy (EnergyWindow and the trip integrals)
  T consumed_kWh = T(0);
  T regenerated_kWh = T(0);
  T distance_km = T(0);       // speed gaps up to speed.bridge_max_s bridged at the last speed
  T trip_kWh_per_km = T(0);
  T window_kWh_per_km = T(0);
  T model_kWh_per_km = T(0);   // the model's rate for the route ahead (or the window)
  T expected_kWh_per_km = T(0);
  T regen_clipped_kWh_per_km = T(0);  // regen the charge limit cuts now (window), expected back
  T regen_clip_ratio = T(1);          // k: measured / model regen at the measured limit
  bool heater_on = false;             // the battery heater taken as on (ThermalObserver)
  T heater_remaining_kWh = T(0);      // its energy until the pack reaches heater_off_C (0: off)
  T heater_cycle_kW = T(0);           // its mean power once it cycles (learnt slopes; 0: not known)
  // Range (RangePredictor)
  T usable_kWh = T(0);        // down to the reserve SoC
  T range_km = T(0);
  T range_low_km = T(0);      // band: consumption + spread, SoC - uncertainty
  T range_high_km = T(0);     // consumption - spread, SoC + uncertainty
  bool range_valid = true;    // false: a non-finite range was caught (sent as NotAvailable)
  std::uint8_t range_basis = 0;  // RangeBasis (range_predictor.hpp): default, window, route, learnt, block, block_lookback
  // Route and block (RoutePredictor; corrected by RangePredictor): to the end of the block
  bool route_valid = false;
  bool route_can_complete = false;
  T route_end_soc = T(0);
  T route_energy_kWh = T(0);  // battery energy to the block's end
  bool route_lookback = false;  // the look-ahead found wrong: the rate measured behind the bus
  T route_ratio = T(1);         // measured / modelled traction over the road behind
  // Faults (faults.hpp)
  std::uint32_t faults = 0;
};

}  // namespace busrange::estimator
