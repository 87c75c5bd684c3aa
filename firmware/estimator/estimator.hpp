// Estimator: the pure core of the range estimator. Inputs and dt in, outputs out; no
// heap, no I/O, no clock. Templated on the scalar (double: host reference, float: ECU)
// and on the regen block of its bus model (model/regen.hpp). One class per concern, in
// the manner of PX4 EKF2, each with its own tests (tests/unit/firmware/estimator/):
//
//   faults.hpp            FaultHandler: signal checks, time, overrun, fallback; sanitize()
//   speed_tracker.hpp     SpeedTracker: acceleration; distance speed bridged over short gaps
//   soc_tracker.hpp       SocTracker: Coulomb count, rest blend, power-up, stated uncertainty
//   capacity_learner.hpp  CapacityLearner: capacity from charge between OCV points, weighted
//   layover_ocv.hpp       LayoverOcv: OCV points from layovers under the aux load (partial windows)
//   resistance_learner.hpp ResistanceLearner: R0 from current steps at the pack meter
//   service_memory.hpp    ServiceMemory: consumption per SoC band, learnt over service days
//   thermal_observer.hpp  ThermalObserver: the battery heater from the pack temperature
//   heater_learner.hpp    HeaterLearner: the heater's power from the aux power's steps at its switching
//   energy_window.hpp     EnergyWindow: the last window.length_m of energy (Segment += / -=)
//   range_predictor.hpp   RangePredictor: range and band, a pure function of its inputs
//   route_predictor.hpp   RoutePredictor: the model over the route ahead, time-sliced
//
// The settings are EstimatorConfig (config.hpp); each part converts its group into T once,
// at construction, so the tick runs on T alone (no double on the float ECU path).
// step() is the sequence of the parts' calls, in this order:
//  1. faults: dt checks and every signal's (stale, range, jump);
//  2. speed: acceleration at the speed signal's rate, the distance speed;
//  3. the bus model with the measured speed, that acceleration, grade 0 and the measured
//     aux power: the model's current, voltage and (own counter) SoC;
//  4. the current source: battery sensor, else motor + aux inverter currents (eq. 17), else
//     the model; voltage: measured, else the model's;
//  5. SoC and capacity: count, then the rest correction, whose OCV points anchor the
//     capacity learner (a power-up OCV that contradicts the count drops its window); a
//     layover's OCV point is a partial-window point;
//  6. the BMS charge limit and the heater (its state, its power);
//  7. the tick's energy into the trip integrals, the window and today's SoC bands;
//  8. the route look-ahead's time slice (7 and 8 not on the depot charger);
//  9. the outputs, the range prediction (every window.range_period_s, held between), sanitize().
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/common/span.hpp"
#include "firmware/common/status.hpp"
#include "firmware/estimator/capacity_learner.hpp"
#include "firmware/estimator/charge_limit_learner.hpp"
#include "firmware/estimator/config.hpp"
#include "firmware/estimator/energy_window.hpp"
#include "firmware/estimator/estimator_io.hpp"
#include "firmware/estimator/faults.hpp"
#include "firmware/estimator/heater_learner.hpp"
#include "firmware/estimator/integral.hpp"
#include "firmware/estimator/layover_ocv.hpp"
#include "firmware/estimator/nv_record.hpp"
#include "firmware/estimator/range_predictor.hpp"
#include "firmware/estimator/resistance_learner.hpp"
#include "firmware/estimator/route_predictor.hpp"
#include "firmware/estimator/service_memory.hpp"
#include "firmware/estimator/signals.hpp"
#include "firmware/estimator/soc_tracker.hpp"
#include "firmware/estimator/speed_tracker.hpp"
#include "firmware/estimator/thermal_observer.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/count_scale.hpp"
#include "firmware/model/bus_model.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {

template <typename T, typename Regen = model::RegenBlock<T>>
class Estimator {
  using U = EstimatorUnits<T>;

 public:
  static constexpr double kMaxDt_s = FaultHandler<T>::kMaxDt_s;

  // p and c in SI; the inputs and outputs in T's units (units.hpp: SI for a float; for Fixed
  // the tick's in the model's units, hA and daV, the rest as the outputs' names say). The
  // regen block is built for the model's parameters (model_params<T>(p)).
  constexpr Estimator(const VehicleParams& p, const EstimatorConfig& c) : Estimator(p, c, Regen(model_params<T>(p))) {}
  constexpr Estimator(const VehicleParams& p, const EstimatorConfig& c, const Regen& regen)
      : bus_(model_params<T>(p), regen),
        faults_(c.faults),
        speed_(c.speed),
        range_(p, c),
        soc_(p, c.soc, c.rest, range_.pack().ocv()),
        capacity_(p.capacity_As(), c.capacity, c.soc),
        layover_(c.layover, c.faults.signals[index(Signal::kPackVoltage)].cycle_s),
        resistance_(p.r_discharge_ohm, c.resistance),
        memory_(c.service),
        limit_learner_(c.regen_clip.free_soc, p.max_charge_current_A),
        thermal_(c.thermal),
        heater_(c.thermal),
        window_(c.window),
        route_(c.route),
        default_aux_power_W_(in_units<T>(p.aux_power_W, U::kPower_W)),
        free_charge_limit_A_(in_units<T>(p.max_charge_current_A, U::kCurrent_A)),
        charge_limit_timeout_s_(numerics::from_double<T>(c.regen_clip.charge_limit_timeout_s)),
        rest_min_temp_C_(numerics::from_double<T>(c.rest.min_temp_C)),
        rest_max_temp_C_(numerics::from_double<T>(c.rest.max_temp_C)),
        range_schedule_(c.window.range_period_s) {
    for (std::size_t i = 0; i < p.regen_efficiency_vs_soc.size; ++i) {
      regen_eff_ref_ = numerics::max(regen_eff_ref_, numerics::from_double<T>(p.regen_efficiency_vs_soc.y[i]));
    }
  }

  // At power-up, before the first step: the stored record and how long the bus was off
  // (0 if unknown). Rested long enough: the first step with |I| < soc.power_up_current_A
  // sets the SoC from OCV at once (nothing has been shown yet, so nothing jumps).
  // Returns: kOk; kParseError (record unusable: the SoC will come from the first voltage).
  // The record's integers go into T directly: no double on the float ECU. off_time_us: the
  // same off time in whole microseconds if the caller has it (< 0: not); Fixed takes it.
  Status restore(Span<const std::uint8_t> record, T off_time_s, std::int64_t off_time_us = -1) {
    const Result<NvFields> r = decode_nv_fields(record);
    if (!r.ok()) {
      faults_.note_nv_invalid();
      return Status::kParseError;
    }
    const NvFields& s = r.value();
    constexpr std::uint64_t kE9 = 1'000'000'000u;
    const OcvAnchor<T> anchor{s.anchor_soc_e9 < 0 ? T(-1) : nv_value<T>(s.anchor_soc_e9, kE9),
                              nv_value<T>(s.anchor_sigma_e9, kE9)};
    capacity_.restore(nv_value<T>(s.capacity_uAs, kCapacityPerUnit), nv_value<T>(s.capacity_variance_e12, kVariancePerUnit),
                      s.charge_since_anchor_uAs, s.capacity_drift_uAs, anchor);
    soc_.restore(nv_value<T>(s.soc_e9, kE9), nv_value<T>(s.soc_sigma_e9, kE9), s.soc_drift_uAs,
                 capacity_.capacity_As(), off_time_s, off_time_us);
    memory_.restore(s.learnt);
    limit_learner_.restore_knee(s.charge_knee_250);
    heater_.restore_power(s.heater_250W);
    return Status::kOk;
  }
  // What to store, in the record's units; `now_us` is stamped into the record.
  NvFields nv_fields(std::int64_t now_us) const {
    constexpr std::uint64_t kE9 = 1'000'000'000u;
    NvFields s;
    s.soc_e9 = nv_fixed<T>(soc_.soc(), kE9);
    s.capacity_uAs = nv_fixed<T>(capacity_.capacity_As(), kCapacityPerUnit);
    s.charge_since_anchor_uAs = capacity_.charge_since_anchor_counts();
    s.anchor_soc_e9 = capacity_.anchor().valid() ? nv_fixed<T>(capacity_.anchor().soc, kE9) : -1;
    s.anchor_sigma_e9 = nv_fixed<T>(capacity_.anchor().sigma, kE9);
    s.saved_at_us = now_us;
    s.capacity_variance_e12 = nv_fixed<T>(capacity_.variance(), kVariancePerUnit);
    s.soc_drift_uAs = soc_.drift_counts();
    s.soc_sigma_e9 = nv_fixed<T>(soc_.point_sigma(), kE9);
    s.capacity_drift_uAs = capacity_.drift_counts();
    s.learnt = memory_.learnt();
    s.charge_knee_250 = limit_learner_.stored_knee();
    s.heater_250W = heater_.stored_power();
    return s;
  }
  // The same in SI doubles (host tools and tests).
  PersistentState persistent_state(std::int64_t now_us) const { return to_persistent_state(nv_fields(now_us)); }

  // The end of a service day's driving (key-off): today's consumption per SoC band is
  // folded into what was learnt (ServiceMemory), a layover in progress gives its OCV point
  // and the pending partial window goes into the capacity, before the record is saved.
  void end_of_drive() {
    memory_.fold();
    at_layover_point(layover_.finish());
    if (capacity_.commit_pending()) soc_.set_capacity(capacity_.capacity_As());
  }

  // Replaces the route profile (no later routes). Returns: kOk; kInvalidArgument (fewer than two points).
  Status set_route(const RouteProfile& profile) { return route_.set_profile(profile); }
  // The active route (copied) and the block's later routes (views the caller keeps alive):
  // the look-ahead runs to the block's end. A new pass starts at once; nothing is published for
  // it until that pass ends. Returns: kOk; kInvalidArgument (RoutePredictor::set_block).
  Status set_route(const RouteView<T>& active, const RouteView<T>* later, std::size_t n_later) {
    return route_.set_block(active, later, n_later);
  }
  // The route profile sample by sample (RoutePredictor::add_sample): the ECU's start-up loader.
  void begin_route() { route_.begin_profile(); }
  Status add_route_sample(const RouteSample<T>& s) { return route_.add_sample(s); }
  // No route known (a RouteId the table does not have): nothing is predicted.
  void clear_route() { route_.clear(); }
  const RoutePredictor<T, Regen>& route() const { return route_; }

  // dt_us: the same tick in whole microseconds, if the caller has them (< 0: from dt_s). Fixed
  // counts charge, energy, distance and time with them (10 ms as a Fixed is 0.017 % short); a
  // float with dt_s alone.
  const EstimatorOutputs<T>& step(const EstimatorInputs<T>& in, T dt_s, std::int32_t dt_us = -1) {
    const T dt = faults_.begin_tick(in, dt_s);
    if constexpr (!std::is_floating_point_v<T>) {
      dt_us_ = dt == dt_s && dt_us >= 0 ? dt_us : tick_us_.counts(dt);
    } else {
      static_cast<void>(dt_us);
    }
    charging_ = in.charging;
    const SpeedTracker<T>& speed = update_speed(dt);
    const model::ModelOutputs<T> mo = run_model(speed);
    const Measured m = measure(mo);
    faults_.note_source(m.source);
    track_soc(m, mo, dt);
    learn_resistance(in.pack_abs_current_A);
    update_charge_limit(in.charge_limit_A, dt);
    thermal_.update(monitor(Signal::kBatteryTemperature), dt);
    heater_.update(monitor(Signal::kAuxInverterCurrent).usable(), aux_power_W_, monitor(Signal::kBatteryTemperature),
                   speed.distance_speed() > T(0.5f), dt);
    if (!in.charging) {
      add_energy(m, mo, speed.distance_speed(), dt);
      step_route(m.aux_power_W);
    }
    publish(m, mo, speed, dt);
    const std::uint32_t caught = guard_.pass(raw_, out_, range_fresh_);
    faults_.note_non_finite(caught, guard_.holding_caught());
    out_.faults = faults_.faults();
    return out_;
  }

  // The task reports a tick that overran its period.
  void note_overrun() { faults_.note_overrun(); }
  void note_frames_lost(std::uint32_t n) { faults_.note_frames_lost(n); }

  const EstimatorOutputs<T>& outputs() const { return out_; }
  // This tick's outputs before sanitize(): what the parts computed (tests check these).
  const EstimatorOutputs<T>& raw_outputs() const { return raw_; }
  const FaultCounters& counters() const { return faults_.counters(); }
  const SignalMonitor<T>& monitor(Signal s) const { return faults_.monitor(s); }
  const model::BusModel<T, Regen>& bus() const { return bus_; }
  T capacity_As() const { return capacity_.capacity_As(); }
  const ChargeLimitLearner<T>& charge_limit_learner() const { return limit_learner_; }
  const CapacityLearner<T>& capacity() const { return capacity_; }
  const ResistanceLearner<T>& resistance() const { return resistance_; }
  const ServiceMemory<T>& memory() const { return memory_; }
  const HeaterLearner<T>& heater() const { return heater_; }
  const EnergyWindow& window() const { return window_; }

  // Battery energy from `soc_low` to `soc_high` at OCV (J; 1.024 MJ for Fixed): capacity x the integral of
  // the pack OCV over SoC (exact for the piecewise-linear table).
  T energy_between_J(T soc_low, T soc_high) const {
    return range_.pack().between_J(soc_low, soc_high, capacity_.capacity_As());
  }

 private:
  // What the tick measured, and from where.
  struct Measured {
    T current_A;
    CurrentSource source;
    T volts;             // the link voltage, else the model's
    T aux_power_W;       // aux inverter current x voltage, else the vehicle's default
    SocMeasurement<T> soc;
  };

  const SpeedTracker<T>& update_speed(T dt) {
    const typename SpeedTracker<T>::Gap g = speed_.update(monitor(Signal::kVehicleSpeed), dt, T(kMaxDt_s));
    faults_.note_speed_gap(g.flagged_now, g.bridged_ended, g.long_gap);
    return speed_;
  }

  model::ModelOutputs<T> run_model(const SpeedTracker<T>& speed) {
    const SignalMonitor<T>& voltage = monitor(Signal::kBatteryVoltage);
    const SignalMonitor<T>& aux = monitor(Signal::kAuxInverterCurrent);
    const SignalMonitor<T>& temp = monitor(Signal::kBatteryTemperature);
    const T soc = soc_.soc();
    const T v_link = voltage.usable() ? voltage.value() : bus_.battery().ocv_V(soc);
    model::ModelInputs<T> mi;
    mi.speed_m_s = speed.model_speed();
    mi.accel_m_s2 = speed.accel();
    // The road's grade from the route profile where the bus is on one (0: level, no route).
    const SignalMonitor<T>& to_go = monitor(Signal::kRouteDistanceToGo);
    mi.grade = to_go.usable() && to_go.value() > T(0) ? route_.grade_at_to_go(to_go.value()) : T(0);
    mi.aux_power_W = aux.usable() ? numerics::max(aux.value() * v_link, T(0)) : default_aux_power_W_;
    // For a network with the extended inputs; 25 degC (the cells' rating point) when unknown.
    mi.battery_temperature_C = temp.usable() ? temp.value() : T(25);
    // The BMS's charge limit while it is fresh: the model's regen stops where the bus's does.
    mi.charge_limit_A = charge_limit_known() ? charge_limit_A_ : T(-1);
    aux_power_W_ = mi.aux_power_W;
    return bus_.step(mi, soc, &regen_hold_);
  }

  Measured measure(const model::ModelOutputs<T>& mo) const {
    const SignalMonitor<T>& battery = monitor(Signal::kBatteryCurrent);
    const SignalMonitor<T>& motor = monitor(Signal::kMotorInverterCurrent);
    const SignalMonitor<T>& aux = monitor(Signal::kAuxInverterCurrent);
    const SignalMonitor<T>& voltage = monitor(Signal::kBatteryVoltage);
    const SignalMonitor<T>& pack = monitor(Signal::kPackVoltage);
    const SignalMonitor<T>& temp = monitor(Signal::kBatteryTemperature);
    T current_A = mo.battery_current_A;
    CurrentSource source = CurrentSource::kModel;
    if (battery.usable()) {
      current_A = battery.value();
      source = CurrentSource::kBattery;
    } else if (motor.usable() && aux.usable()) {
      current_A = motor.value() + aux.value();
      source = CurrentSource::kInverters;
    } else if (charging_ && battery.age_s() <= T(kChargeHold_s) && battery.value() < T(0)) {
      // On the charger the inverters are off and the model knows no charger; the charge
      // current changes over minutes (CC-CV): the last one is held across a sensor gap.
      current_A = battery.value();
      source = CurrentSource::kBattery;
    }
    const T volts = voltage.usable() ? voltage.value() : mo.battery_voltage_V;
    // For the OCV: the pack meter where there is one (0.05 % class), else the link voltage.
    const bool pack_usable = pack.usable();
    const bool temp_ok = !temp.usable() || (temp.value() >= rest_min_temp_C_ && temp.value() <= rest_max_temp_C_);
    const T temp_offset_K = temp.usable() ? numerics::abs(temp.value() - T(25)) : T(10);
    // Built whole, field by field (a value-initialised Measured was a memset call a tick).
    return Measured{current_A, source, volts, aux_power_W_,
                    SocMeasurement<T>{current_A, source != CurrentSource::kModel, pack_usable ? pack.value() : volts,
                                      pack_usable || voltage.usable(), pack_usable, pack.accepted(), pack.value(),
                                      temp_ok, temp_offset_K}};
  }

  void track_soc(const Measured& m, const model::ModelOutputs<T>& mo, T dt) {
    const OcvAnchor<T> first = soc_.count(m.soc, mo.battery_current_A, dt, dt_us_);
    if (soc_.known()) capacity_.add_charge(m.current_A, dt, dt_us_);
    // The count's SoC error: its last OCV point's, the sensor's drift since, and the
    // capacity's error over what was counted since.
    T count_sigma;
    if constexpr (std::is_floating_point_v<T>) {
      const T counted = numerics::abs(capacity_.charge_since_anchor()) / capacity_.soh();
      count_sigma = soc_.point_sigma() + soc_.drift() + capacity_.sigma() / capacity_.soh() * counted;
    } else {  // one division a tick, not two (a hundred instructions each on the M3)
      const T per_soh = T(1) / capacity_.soh();
      const T counted = numerics::abs(capacity_.charge_since_anchor()) * per_soh;
      count_sigma = soc_.point_sigma() + soc_.drift() + capacity_.sigma() * per_soh * counted;
    }
    const typename SocTracker<T>::RestResult r = soc_.rest(m.soc, dt, count_sigma);
    if (r.count_broken) capacity_.drop_window();  // charged while off: the window is not whole
    const OcvAnchor<T> anchor = first.valid() ? first : r.anchor;
    if (anchor.valid() && capacity_.at_anchor(anchor)) soc_.set_capacity(capacity_.capacity_As());
    // A layover: quiet while the measured current stays low (a gap in it breaks nothing).
    const bool broken = charging_ || !soc_.known() || soc_.snap_pending() || !m.soc.temp_ok ||
                        (m.soc.current_measured && !layover_.quiet_current(m.current_A));
    if (broken) {
      if (layover_.active()) at_layover_point(layover_.finish());
    } else {
      layover_.add_time(dt);
      if (m.soc.pack_meter_accepted && m.soc.current_measured) {
        layover_.add_sample(soc_.ocv_soc(m.soc.pack_meter_V, m.current_A) - soc_.soc());
      }
    }
  }

  // A layover's point: its SoC (the count now + the OCV's offset from it) and its error, the
  // OCV's (pack meter, R0 I, temperature) and the relaxation's, into the capacity learner.
  void at_layover_point(const LayoverPoint<T>& p) {
    if (!p.valid) return;
    const SignalMonitor<T>& temp = monitor(Signal::kBatteryTemperature);
    const T dT = temp.usable() ? numerics::abs(temp.value() - T(25)) : T(10);
    const T soc = numerics::clamp(soc_.soc() + p.offset, T(0), T(1));
    const T s_ocv = soc_.ocv_sigma(soc, true, p.current_A, dT);
    capacity_.at_point({soc, numerics::sqrt(s_ocv * s_ocv + p.relax_sigma * p.relax_sigma)});
  }

  // R0 from the pack meter's current steps (its sign from the BMS current), at the meter's
  // rate; once learnt it is the OCV's V + R0 I (with its error) and the model's battery's.
  void learn_resistance(T abs_current_A) {
    const SignalMonitor<T>& pack = monitor(Signal::kPackVoltage);
    const SignalMonitor<T>& battery = monitor(Signal::kBatteryCurrent);
    if (!pack.usable()) resistance_.break_pair();  // the meter stale: no step across the gap
    if (!pack.accepted() || !battery.usable() || !soc_.known()) return;
    if (!(abs_current_A >= T(0) && abs_current_A <= kMaxCurrent)) return;
    const T ocv = range_.pack().ocv()(soc_.soc());
    if (resistance_.sample(pack.value(), abs_current_A, battery.value(), ocv) && resistance_.learnt()) {
      soc_.set_resistance(resistance_.r0_ohm());
      bus_.set_battery_resistance(resistance_.r0_ohm());
    }
  }

  bool charge_limit_known() const { return have_charge_limit_ && charge_limit_age_s_ <= charge_limit_timeout_s_; }

  // The BMS charge limit, while fresh (age from the frame's timestamp).
  void update_charge_limit(const SignalSample<T>& cl, T dt) {
    charge_limit_age_s_ = numerics::min(charge_limit_age_s_ + dt, T(U::kMaxAge_s));
    limit_sample_s_ = numerics::min(limit_sample_s_ + dt, T(U::kMaxAge_s));
    if (cl.fresh && cl.valid && cl.value >= T(0) && cl.value <= kMaxCurrent) {
      charge_limit_A_ = cl.value;
      charge_limit_age_s_ = cl.age_s > T(0) ? numerics::min(cl.age_s, T(U::kMaxAge_s)) : T(0);
      have_charge_limit_ = true;
      // Against the SoC and pack temperature, once a second (the SoC moves 1e-4 in one).
      const SignalMonitor<T>& temp = monitor(Signal::kBatteryTemperature);
      if (limit_sample_s_ >= T(1) && soc_.known() && temp.usable()) {
        limit_sample_s_ = T(0);
        limit_learner_.sample(soc_.soc(), temp.value(), cl.value);
      }
    }
  }

  // The tick's energy, distance and time into the trip integrals and the window.
  void add_energy(const Measured& m, const model::ModelOutputs<T>& mo, T distance_speed, T dt) {
    const SignalMonitor<T>& aux = monitor(Signal::kAuxInverterCurrent);
    const bool current_measured = m.source != CurrentSource::kModel;
    Segment d;
    d.time_ms = trip_time_.add(T(1), dt, dt_us_);
    if (aux.usable() && current_measured) d.aux_mJ = tick_mJ(m.volts * aux.value(), dt);
    if (thermal_.heater_on() && aux.usable()) {
      if constexpr (std::is_floating_point_v<T>) {
        d.heater_mJ = tick_mJ_.counts_prescaled(tick_mJ_.prescale(heater_.power_W()) * dt);  // (P x 1000) x dt
      } else {
        d.heater_mJ = tick_mJ(heater_.power_W(), dt);
      }
      heater_energy_.add_counts(d.heater_mJ);
    }
    const std::int32_t e_mJ = tick_mJ(m.volts * m.current_A, dt);
    (e_mJ >= 0 ? consumed_ : regenerated_).add_counts(e_mJ >= 0 ? e_mJ : -e_mJ);
    d.energy_mJ = e_mJ;
    d.model_energy_mJ = model_energy_.add(mo.battery_power_W, dt, dt_us_);
    d.distance_um = distance_.add(distance_speed, dt, dt_us_);
    memory_.add(soc_.soc(), e_mJ, d.distance_um);
    if (charge_limit_known() && current_measured) {
      d.regen_mJ = e_mJ < 0 ? -e_mJ : 0;
      if (mo.regen_efficiency > T(0.01f) && m.volts > literal<T>(1.0f, U::kVoltage_V)) {
        // The model's net charge current at full regen efficiency, before any charge limit
        // (the BMS's cuts the model's own current too), then clipped both ways.
        const T p_full = mo.inverter_power_unlimited_W * (regen_eff_ref_ / mo.regen_efficiency) + mo.aux_power_W;
        const T charge_A = numerics::max(-p_full / m.volts, T(0));
        if constexpr (std::is_floating_point_v<T>) {
          const T k_J = tick_mJ_.prescale(m.volts * dt);  // I x ((V x dt) x 1000)
          d.model_regen_limit_mJ = tick_mJ_.counts_prescaled(numerics::min(charge_A, charge_limit_A_) * k_J);
          d.model_regen_free_mJ = tick_mJ_.counts_prescaled(numerics::min(charge_A, free_charge_limit_A_) * k_J);
        } else {
          d.model_regen_limit_mJ = tick_mJ(numerics::min(charge_A, charge_limit_A_) * m.volts, dt);
          d.model_regen_free_mJ = tick_mJ(numerics::min(charge_A, free_charge_limit_A_) * m.volts, dt);
        }
      }
    }
    window_.add(d);
  }

  // A power over this tick in mJ: x dt for a float, x the tick's microseconds for Fixed.
  std::int32_t tick_mJ(T power, T dt) const {
    if constexpr (std::is_floating_point_v<T>) {
      return tick_mJ_.counts(power * dt);
    } else {
      static_cast<void>(dt);
      return tick_mJ_.counts_per_us(power, dt_us_);
    }
  }

  void step_route(T aux_power_W) {
    const SignalMonitor<T>& to_go = monitor(Signal::kRouteDistanceToGo);
    const bool on_route = to_go.usable() && to_go.value() > T(0);  // 0 m: no route
    if (route_.has_profile() && on_route) {
      route_.step(bus_, to_go.value(), soc_.soc(), capacity_.capacity_As(), aux_power_W, window_);
    }
  }

  // The range and its rates, predicted again every window.range_period_s (the one message that
  // carries them goes out that often; a prediction is most of a tick's work), at once when the
  // SoC moved by more than a count does in a period (an OCV snap, a restore), and on the first tick.
  const RangePrediction<T>& predict_range(T soc, T soc_uncertainty, const RoutePrediction<T>& route, T dt) {
    range_schedule_.add(dt, dt_us_);
    const bool due = !have_range_ || range_schedule_.due() ||
                     !(numerics::abs(soc - range_soc_) < T(kRangeSocJump)) || route.generation != range_route_generation_ ||
                     route.valid != range_route_valid_;
    range_fresh_ = due;
    if (!due) return range_prediction_;
    RangeInputs<T> ri;
    ri.trip_m = distance_.value();
    ri.trip_J = consumed_.value() - regenerated_.value();
    ri.trip_heater_J = heater_energy_.value();
    ri.trip_s = trip_time_.value();
    ri.window = window_.sum();
    ri.route_valid = route.valid;
    ri.route_distance_m = route.distance_m;
    ri.route_consumption_J_m = route.consumption_J_m;
    ri.soc = soc;
    ri.soc_uncertainty = soc_uncertainty;
    ri.capacity_As = capacity_.capacity_As();
    ri.heater = thermal_.state();
    const SignalMonitor<T>& temp = monitor(Signal::kBatteryTemperature);
    ri.free_soc = limit_learner_.free_soc(temp.usable() ? temp.value() : T(25));
    ri.heater_W = heater_.power_W();
    if (memory_.have_learnt()) {
      const typename ServiceMemory<T>::Ratio today = memory_.today_ratio();
      ri.learnt_valid = true;
      ri.learnt_range_m = memory_.range_m_cached(soc, range_.pack(), capacity_.capacity_As());
      ri.learnt_ratio = today.ratio;
      ri.learnt_ratio_m = today.distance_m;
    }
    const SignalMonitor<T>& to_go = monitor(Signal::kRouteDistanceToGo);
    ri.block = route;
    ri.block_to_go_m = numerics::max(to_go.value(), T(0));  // the last accepted (a stale one is shown as not valid)
    range_prediction_ = range_(ri);
    range_route_generation_ = route.generation;
    range_route_valid_ = route.valid;
    range_soc_ = soc;
    range_schedule_.reset();
    have_range_ = true;
    return range_prediction_;
  }

  void publish(const Measured& m, const model::ModelOutputs<T>& mo, const SpeedTracker<T>& speed, T dt) {
    static constexpr numerics::Divisor<T> kInKWh(literal<T>(3.6e6f, U::kEnergy_J));
    EstimatorOutputs<T>& o = raw_;
    o.soc = soc_.soc();
    o.soc_model = soc_.soc_model();
    o.capacity_Ah = capacity_.capacity_As() * literal<T>(1.0f / 3600.0f, 1.0 / U::kCharge_As);
    o.soh = capacity_.soh();
    o.soc_uncertainty = soc_.uncertainty();
    o.resting = soc_.rested();
    o.ocv_correcting = soc_.correcting();
    o.battery_current_A = m.current_A;
    o.current_source = m.source;
    o.model_current_A = mo.battery_current_A;
    o.battery_voltage_V = m.volts;
    o.accel_m_s2 = speed.accel();
    o.consumed_kWh = kInKWh(consumed_.value());
    o.regenerated_kWh = kInKWh(regenerated_.value());
    o.distance_km = distance_.value() * literal<T>(1e-3f, 1.0 / U::kDistance_m);
    const RoutePrediction<T>& route = route_.prediction();
    const RangePrediction<T>& r = predict_range(o.soc, o.soc_uncertainty, route, dt);
    o.trip_kWh_per_km = r.trip_kWh_per_km;
    o.window_kWh_per_km = r.window_kWh_per_km;
    o.model_kWh_per_km = r.model_kWh_per_km;
    o.expected_kWh_per_km = r.expected_kWh_per_km;
    o.regen_clipped_kWh_per_km = r.regen_clipped_kWh_per_km;
    o.regen_clip_ratio = r.regen_clip_ratio;
    o.heater_on = thermal_.heater_on();
    o.heater_remaining_kWh = r.heater_remaining_kWh;
    o.heater_cycle_kW = r.heater_cycle_kW;
    o.usable_kWh = r.usable_kWh;
    o.range_km = r.range_km;
    o.range_low_km = r.range_low_km;
    o.range_high_km = r.range_high_km;
    // Not shown: a SoC from soc.initial_soc, or the record's before the power-up OCV point.
    o.soc_valid = soc_.known() && !soc_.snap_pending();
    o.range_valid = o.soc_valid;
    o.range_basis = static_cast<std::uint8_t>(r.basis);
    const SignalMonitor<T>& to_go = monitor(Signal::kRouteDistanceToGo);
    o.route_valid = route.valid && to_go.usable() && to_go.value() > T(0);  // 0 m: no route
    o.route_valid = o.route_valid && r.block_valid;
    o.route_end_soc = r.block_end_soc;
    o.route_energy_kWh = kInKWh(r.block_energy_J);
    o.route_can_complete = o.route_valid && r.block_end_soc >= range_.pack().reserve_soc();
    o.route_lookback = r.block_lookback;
    o.route_ratio = route.ratio;
    o.faults = faults_.faults();
  }

  model::BusModel<T, Regen> bus_;
  FaultHandler<T> faults_;
  SpeedTracker<T> speed_;
  RangePredictor<T> range_;
  SocTracker<T> soc_;
  CapacityLearner<T> capacity_;
  LayoverOcv<T> layover_;
  ResistanceLearner<T> resistance_;
  ServiceMemory<T> memory_;
  ChargeLimitLearner<T> limit_learner_;
  ThermalObserver<T> thermal_;
  HeaterLearner<T> heater_;
  EnergyWindow window_;
  RoutePredictor<T, Regen> route_;
  model::RegenHold<T> regen_hold_;  // the network once per speed sample, not every tick
  OutputGuard<T> guard_;            // raw_ -> out_, each value checked
  T default_aux_power_W_;
  T free_charge_limit_A_;
  T charge_limit_timeout_s_;
  T rest_min_temp_C_;
  T rest_max_temp_C_;
  T regen_eff_ref_ = T(0);  // the regen table's maximum (where the pack takes charge freely)
  T aux_power_W_ = T(0);    // this tick's, as the model got it
  bool charging_ = false;   // this tick's EstimatorInputs::charging
  static constexpr double kChargeHold_s = 30.0;
  // BMS charge limit
  T charge_limit_A_ = T(0);
  T charge_limit_age_s_ = T(U::kMaxAge_s);
  bool have_charge_limit_ = false;
  T limit_sample_s_ = T(1);  // since the learner's last sample
  // Trip integrals: counts of mJ, um, ms; a step in the tick's units, read in the trip's.
  static constexpr numerics::CountScale<T> tick_mJ_{1e-3 / U::kTickEnergy_J};  // V x A x s -> mJ
  static constexpr std::uint64_t kCapacityPerUnit = static_cast<std::uint64_t>(1e6 * U::kCharge_As);  // uA s
  static constexpr std::uint64_t kVariancePerUnit =
      static_cast<std::uint64_t>(1e12 / (U::kSigmaScale * U::kSigmaScale));  // e12 of relative^2
  static constexpr T kMaxCurrent = literal<T>(5000.0f, U::kCurrent_A);
  static constexpr numerics::CountScale<T> tick_us_{1e-6};
  std::int32_t dt_us_ = 0;  // this tick's (Fixed)
  Integral<T> consumed_{1e-3, U::kTickEnergy_J, U::kEnergy_J};
  Integral<T> regenerated_{1e-3, U::kTickEnergy_J, U::kEnergy_J};
  Integral<T> model_energy_{1e-3, U::kTickEnergy_J, U::kEnergy_J};
  Integral<T> distance_{1e-6, 1.0, U::kDistance_m};  // m/s x s
  Integral<T> heater_energy_{1e-3, U::kTickEnergy_J, U::kEnergy_J};  // trip
  Integral<T> trip_time_{1e-3, 1.0, U::kTime_s};  // trip (mean speed with stops and layovers)
  // The range, held between its predictions
  static constexpr float kRangeSocJump = 0.002f;  // 0.2 pp: a count at 1C moves 0.03 pp in a second
  RangePrediction<T> range_prediction_{};
  Schedule<T> range_schedule_;  // window.range_period_s
  T range_soc_ = T(0);
  std::uint32_t range_route_generation_ = 0;
  bool range_route_valid_ = false;
  bool have_range_ = false;
  bool range_fresh_ = false;  // predicted this tick (else held: OutputGuard checks it once)
  EstimatorOutputs<T> raw_{};
  EstimatorOutputs<T> out_{};
};

extern template class Estimator<double>;
extern template class Estimator<float>;

}  // namespace busrange::estimator
