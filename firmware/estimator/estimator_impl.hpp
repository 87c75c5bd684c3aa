// Estimator member definitions (included by estimator.hpp; templates over T and Regen).
#pragma once

namespace busrange::estimator {

template <typename T, typename Regen>
Estimator<T, Regen>::Estimator(const VehicleParams& p, const EstimatorConfig& c, const Regen& regen)
    : config_(c),
      bus_(p, regen),
      pack_ocv_(p.cell_ocv_vs_soc.as<T>()),
      reserve_soc_(numerics::from_double<T>(p.reserve_soc)),
      nominal_capacity_As_(numerics::from_double<T>(p.capacity_As())),
      r0_ohm_(numerics::from_double<T>(p.r_discharge_ohm)),
      default_aux_power_W_(numerics::from_double<T>(p.aux_power_W)),
      regen_eff_ref_(T(0)),
      free_charge_limit_A_(numerics::from_double<T>(p.max_charge_current_A)),
      nominal_capacity_As_d_(p.capacity_As()),
      capacity_As_(p.capacity_As()),
      soc_counter_(p.capacity_As(), c.soc.initial_soc),
      model_counter_(p.capacity_As(), c.soc.initial_soc),
      segment_um_(static_cast<std::int64_t>(c.window.length_m / static_cast<double>(kWindowSegments - 1) * 1e6)),
      route_(c.route.step_m, c.route.quota) {
  const T n = numerics::from_double<T>(static_cast<double>(p.cells_series));
  for (std::size_t i = 0; i < pack_ocv_.size; ++i) pack_ocv_.y[i] = pack_ocv_.y[i] * n;
  for (std::size_t i = 0; i < kSignalCount; ++i) monitors_[i] = SignalMonitor<T>(c.faults.signals[i]);
  for (std::size_t i = 0; i < p.regen_efficiency_vs_soc.size; ++i) {
    regen_eff_ref_ = numerics::max(regen_eff_ref_, numerics::from_double<T>(p.regen_efficiency_vs_soc.y[i]));
  }
}

template <typename T, typename Regen>
Status Estimator<T, Regen>::restore(Span<const std::uint8_t> record, double off_time_s) {
  const Result<PersistentState> r = decode_nv_record(record);
  if (!r.ok()) {
    sticky_faults_ |= kFaultNvInvalid;
    return Status::kParseError;
  }
  const PersistentState& s = r.value();
  const double lo = config_.capacity.min * nominal_capacity_As_d_;
  const double hi = config_.capacity.max * nominal_capacity_As_d_;
  capacity_As_ = numerics::clamp(s.capacity_As, lo, hi);
  soc_counter_ = numerics::CoulombCounter<T>(capacity_As_, s.soc);
  model_counter_ = soc_counter_;
  soc_known_ = true;
  anchor_soc_ = static_cast<T>(s.anchor_soc);
  charge_since_anchor_.reset();
  charge_since_anchor_.add_counts(s.charge_since_anchor_uAs);
  power_up_snap_ = off_time_s >= config_.rest.time_s;
  return Status::kOk;
}

template <typename T, typename Regen>
PersistentState Estimator<T, Regen>::persistent_state(std::int64_t now_us) const {
  PersistentState s;
  s.soc = static_cast<double>(soc_counter_.soc());
  s.capacity_As = capacity_As_;
  s.charge_since_anchor_uAs = charge_since_anchor_.counts();
  s.anchor_soc = static_cast<double>(anchor_soc_);
  s.saved_at_us = now_us;
  return s;
}

template <typename T, typename Regen>
T Estimator<T, Regen>::energy_between_J(T soc_low, T soc_high) const {
  const T a = numerics::clamp(soc_low, T(0), T(1));
  const T b = numerics::clamp(soc_high, T(0), T(1));
  if (!(b > a)) return T(0);
  // Trapezoids between a, the breakpoints inside (a, b), and b: exact for a linear table.
  T area = T(0);
  T x_prev = a;
  T y_prev = pack_ocv_(a);
  for (std::size_t i = 0; i <= pack_ocv_.size; ++i) {
    const T x = i < pack_ocv_.size ? pack_ocv_.x[i] : b;
    if (!(x > x_prev)) continue;
    const T xe = numerics::min(x, b);
    const T ye = pack_ocv_(xe);
    area += (xe - x_prev) * (y_prev + ye) * T(0.5);
    x_prev = xe;
    y_prev = ye;
    if (!(xe < b)) break;
  }
  return area * static_cast<T>(capacity_As_);
}

template <typename T, typename Regen>
const EstimatorOutputs<T>& Estimator<T, Regen>::step(const EstimatorInputs<T>& in, T dt_s) {
  std::uint32_t faults = sticky_faults_;
  T dt = dt_s;
  if (!(dt >= T(0))) {  // also NaN
    ++counters_.time_backwards;
    faults |= kFaultTimeBackwards;
    dt = T(0);
  }
  dt = numerics::min(dt, T(kMaxDt_s));
  if (overrun_pending_) {
    faults |= kFaultOverrun;
    overrun_pending_ = false;
  }

  for (std::size_t i = 0; i < kSignalCount; ++i) {
    SignalMonitor<T>& m = monitors_[i];
    m.update(in.signals[i], dt);
    const auto s = static_cast<Signal>(i);
    if (m.stale()) faults |= fault_bit(s, SignalFault::kStale);
    if (m.range_fault()) faults |= fault_bit(s, SignalFault::kRange);
    if (m.jump_fault()) faults |= fault_bit(s, SignalFault::kJump);
    for (std::size_t f = 0; f < kSignalFaultCount; ++f) {
      counters_.signal[i][f] = m.count(static_cast<SignalFault>(f));
    }
  }
  const SignalMonitor<T>& speed = monitor(Signal::kVehicleSpeed);
  const SignalMonitor<T>& battery_current = monitor(Signal::kBatteryCurrent);
  const SignalMonitor<T>& voltage = monitor(Signal::kBatteryVoltage);
  const SignalMonitor<T>& motor_current = monitor(Signal::kMotorInverterCurrent);
  const SignalMonitor<T>& aux_current = monitor(Signal::kAuxInverterCurrent);
  const SignalMonitor<T>& to_go = monitor(Signal::kRouteDistanceToGo);
  const SignalMonitor<T>& pack_voltage = monitor(Signal::kPackVoltage);

  // Acceleration at the speed signal's rate, held between its samples.
  since_speed_s_ = numerics::min(since_speed_s_ + dt, T(kMaxDt_s));
  if (speed.accepted()) {
    if (have_speed_prev_ && since_speed_s_ > T(0)) {
      const T raw = (speed.value() - speed_prev_) / since_speed_s_;
      const T alpha = since_speed_s_ / (static_cast<T>(config_.speed.accel_tau_s) + since_speed_s_);
      accel_ += alpha * (raw - accel_);
    }
    speed_prev_ = speed.value();
    since_speed_s_ = T(0);
    have_speed_prev_ = true;
  }
  if (!speed.usable()) {
    accel_ = T(0);
    have_speed_prev_ = false;
  }
  const T v = speed.usable() ? speed.value() : T(0);

  // The model, driven by the measured speed and aux load.
  const T soc = soc_counter_.soc();
  const T v_link = voltage.usable() ? voltage.value() : bus_.battery().ocv_V(soc);
  model::ModelInputs<T> mi;
  mi.speed_m_s = v;
  mi.accel_m_s2 = accel_;
  mi.aux_power_W = aux_current.usable() ? numerics::max(aux_current.value() * v_link, T(0)) : default_aux_power_W_;
  const model::ModelOutputs<T> mo = bus_.step(mi, soc);

  // Current source: battery sensor, else the inverters (eq. 17), else the model.
  T current = mo.battery_current_A;
  CurrentSource source = CurrentSource::kModel;
  if (battery_current.usable()) {
    current = battery_current.value();
    source = CurrentSource::kBattery;
  } else if (motor_current.usable() && aux_current.usable()) {
    current = motor_current.value() + aux_current.value();
    source = CurrentSource::kInverters;
  }
  if (source != CurrentSource::kBattery) {
    faults |= kFaultCurrentFallback;
    if (!on_fallback_) ++counters_.current_fallback;
  }
  on_fallback_ = source != CurrentSource::kBattery;
  const bool current_measured = source != CurrentSource::kModel;
  const T volts = voltage.usable() ? voltage.value() : mo.battery_voltage_V;
  // For the OCV: the pack meter where there is one (0.05 % class), else the link voltage.
  const bool ocv_voltage_measured = pack_voltage.usable() || voltage.usable();
  const T ocv_volts = pack_voltage.usable() ? pack_voltage.value() : volts;

  // No stored SoC: the first measured voltage gives it (OCV of V + R0 I). From the link
  // voltage, the first pack-meter sample soon after (pack still near rest) sets it again.
  if (!soc_known_ && ocv_voltage_measured && current_measured) {
    set_soc_from_ocv(pack_ocv_.inverse(ocv_volts + r0_ohm_ * current), pack_voltage.usable());
    soc_known_ = true;
  } else if (refine_pending_) {
    since_init_s_ += dt;
    if (!(since_init_s_ <= static_cast<T>(config_.soc.init_refine_s)) ||
        !(numerics::abs(current) < static_cast<T>(config_.soc.init_refine_current_A))) {
      refine_pending_ = false;
    } else if (pack_voltage.accepted() && current_measured) {
      set_soc_from_ocv(pack_ocv_.inverse(pack_voltage.value() + r0_ohm_ * current), true);
    }
  }
  if (soc_known_) {
    soc_counter_.add(current, dt);
    charge_since_anchor_.add(current, dt);
    const T drift_rate = static_cast<T>(config_.soc.current_sensor_offset_A) +
                         static_cast<T>(config_.soc.current_sensor_gain) * numerics::abs(current);
    drift_As_.add(drift_rate, dt);
  }
  model_counter_.add(mo.battery_current_A, dt);
  update_rest(current, ocv_volts, current_measured, ocv_voltage_measured, dt);

  // The BMS charge limit, while fresh (age from the frame's timestamp).
  charge_limit_age_s_ = numerics::min(charge_limit_age_s_ + dt, T(1.0e6f));
  const SignalSample<T>& cl = in.charge_limit_A;
  if (cl.fresh && cl.valid && cl.value >= T(0) && cl.value <= T(5000)) {
    charge_limit_A_ = cl.value;
    charge_limit_age_s_ = cl.age_s > T(0) ? numerics::min(cl.age_s, T(1.0e6f)) : T(0);
    have_charge_limit_ = true;
  }
  const bool limit_known = have_charge_limit_ && charge_limit_age_s_ <= static_cast<T>(config_.regen_clip.charge_limit_timeout_s);

  update_heater(dt);

  // Energy, distance, and the rolling window.
  Segment d;
  d.time_ms = trip_time_.add(T(1), dt);
  if (aux_current.usable() && current_measured) {
    d.aux_mJ = Integral<T>::to_counts(volts * aux_current.value() * dt * T(1000));
  }
  if (heater_on_ && aux_current.usable()) {
    d.heater_mJ = Integral<T>::to_counts(static_cast<T>(config_.thermal.heater_W) * dt * T(1000));
    heater_energy_.add_counts(d.heater_mJ);
  }
  const std::int32_t e_mJ = Integral<T>::to_counts(volts * current * dt * T(1000));
  (e_mJ >= 0 ? consumed_ : regenerated_).add_counts(e_mJ >= 0 ? e_mJ : -e_mJ);
  d.energy_mJ = e_mJ;
  d.model_energy_mJ = model_energy_.add(mo.battery_power_W, dt);
  d.distance_um = distance_.add(v, dt);
  if (limit_known && current_measured) {
    d.regen_mJ = e_mJ < 0 ? -e_mJ : 0;
    if (mo.regen_efficiency > T(0.01f) && volts > T(1)) {
      // The model's net charge current at full regen efficiency, clipped both ways.
      const T p_full = mo.inverter_power_W * (regen_eff_ref_ / mo.regen_efficiency) + mo.aux_power_W;
      const T charge_A = numerics::max(-p_full / volts, T(0));
      const T k_J = volts * dt * T(1000);
      d.model_regen_limit_mJ = Integral<T>::to_counts(numerics::min(charge_A, charge_limit_A_) * k_J);
      d.model_regen_free_mJ = Integral<T>::to_counts(numerics::min(charge_A, free_charge_limit_A_) * k_J);
    }
  }
  update_window(d);

  const bool on_route = to_go.usable() && to_go.value() > T(0);  // 0 m: no route
  if (route_.has_profile() && on_route) {
    route_.step(bus_, static_cast<double>(to_go.value()), static_cast<double>(soc_counter_.soc()), capacity_As_,
                mi.aux_power_W);
  }

  out_.soc = soc_counter_.soc();
  out_.soc_model = model_counter_.soc();
  out_.capacity_Ah = static_cast<T>(capacity_As_ / 3600.0);
  out_.soh = static_cast<T>(capacity_As_ / nominal_capacity_As_d_);
  out_.soc_uncertainty = static_cast<T>(config_.soc.uncertainty_ocv) + drift_As_.value() / static_cast<T>(capacity_As_);
  out_.battery_current_A = current;
  out_.current_source = source;
  out_.model_current_A = mo.battery_current_A;
  out_.battery_voltage_V = volts;
  out_.accel_m_s2 = accel_;
  out_.faults = faults;
  update_range();
  sanitize();
  return out_;
}

template <typename T, typename Regen>
void Estimator<T, Regen>::update_rest(T current_A, T voltage_V, bool current_measured, bool voltage_measured,
                                      T dt) {
  out_.ocv_correcting = false;
  if (!current_measured || !voltage_measured) {
    rest_s_ = T(0);
    resting_ = false;
    out_.resting = false;
    return;
  }
  const SignalMonitor<T>& temp = monitor(Signal::kBatteryTemperature);
  const bool temp_ok = !temp.usable() || (temp.value() >= static_cast<T>(config_.rest.min_temp_C) &&
                                          temp.value() <= static_cast<T>(config_.rest.max_temp_C));
  const T abs_i = numerics::abs(current_A);
  const T soc_ocv = pack_ocv_.inverse(voltage_V + r0_ohm_ * current_A);
  if (power_up_snap_) {
    // The first measurement after a rested key-off: set, do not blend.
    power_up_snap_ = false;
    if (abs_i < static_cast<T>(config_.soc.power_up_current_A) && temp_ok) {
      set_soc_from_ocv(soc_ocv, monitor(Signal::kPackVoltage).usable());
      update_capacity(soc_ocv);
      out_.ocv_correcting = true;
    }
  }
  if (!(abs_i < static_cast<T>(config_.rest.current_A))) {
    rest_s_ = T(0);
    resting_ = false;
    out_.resting = false;
    return;
  }
  rest_s_ = numerics::min(rest_s_ + dt, T(1.0e6f));
  out_.resting = rest_s_ >= static_cast<T>(config_.rest.time_s);
  if (!out_.resting || !temp_ok) return;
  if (!resting_) {
    resting_ = true;
    update_capacity(soc_ocv);
  }
  const T soc = soc_counter_.soc();
  const T alpha = dt / (static_cast<T>(config_.rest.ocv_blend_tau_s) + dt);
  soc_counter_.set_soc(static_cast<double>(soc + alpha * (soc_ocv - soc)));
  // The blend forgets the drift at its own rate.
  drift_As_.add_counts(-static_cast<std::int64_t>(static_cast<double>(alpha) * static_cast<double>(drift_As_.counts())));
  out_.ocv_correcting = true;
}

template <typename T, typename Regen>
void Estimator<T, Regen>::set_soc_from_ocv(T soc_ocv, bool precise) {
  soc_counter_.set_soc(static_cast<double>(soc_ocv));
  model_counter_.set_soc(static_cast<double>(soc_ocv));
  drift_As_.reset();
  refine_pending_ = !precise;
  since_init_s_ = T(0);
}

template <typename T, typename Regen>
void Estimator<T, Regen>::update_capacity(T soc_ocv) {
  if (anchor_soc_ >= T(0)) {
    const double dsoc = static_cast<double>(anchor_soc_ - soc_ocv);  // > 0 after a discharge
    const double dq_As = static_cast<double>(charge_since_anchor_.counts()) * numerics::CoulombCounter<T>::kUnit_As;
    if (numerics::abs(dsoc) >= config_.capacity.min_delta_soc) {
      const double lo = config_.capacity.min * nominal_capacity_As_d_;
      const double hi = config_.capacity.max * nominal_capacity_As_d_;
      const double measured = numerics::clamp(dq_As / dsoc, lo, hi);
      capacity_As_ = numerics::clamp(capacity_As_ + config_.capacity.gain * (measured - capacity_As_), lo, hi);
      soc_counter_ = numerics::CoulombCounter<T>(capacity_As_, static_cast<double>(soc_counter_.soc()));
      model_counter_ = numerics::CoulombCounter<T>(capacity_As_, static_cast<double>(model_counter_.soc()));
    }
  }
  anchor_soc_ = soc_ocv;
  charge_since_anchor_.reset();
}

template <typename T, typename Regen>
void Estimator<T, Regen>::update_heater(T dt) {
  const SignalMonitor<T>& temp = monitor(Signal::kBatteryTemperature);
  if (!(config_.thermal.heater_W > 0.0)) {
    heater_on_ = false;
    return;
  }
  if (!temp.usable()) return;  // a gap holds the state (drive-mode gaps are seconds)
  const T t = temp.value();
  heater_temp_C_ = t;
  const T sample_s = static_cast<T>(config_.thermal.temp_sample_s);
  temp_since_s_ = numerics::min(temp_since_s_ + dt, T(1.0e6f));
  if (temp_count_ == 0 || temp_since_s_ >= sample_s) {
    temp_ring_[temp_head_] = t;
    temp_head_ = (temp_head_ + 1) % kTempRing;
    if (temp_count_ < kTempRing) ++temp_count_;
    temp_since_s_ = temp_count_ == 1 || temp_since_s_ >= T(2) * sample_s ? T(0) : temp_since_s_ - sample_s;
  }
  heater_slope_C_s_ = T(0);
  if (temp_count_ == kTempRing) {
    const T newest = temp_ring_[(temp_head_ + kTempRing - 1) % kTempRing];
    const T oldest = temp_ring_[temp_head_];
    heater_slope_C_s_ = (newest - oldest) / (static_cast<T>(kTempRing - 1) * sample_s);
  }
  if (t < static_cast<T>(config_.thermal.heater_on_C + config_.thermal.heater_temp_tol_C)) heater_latched_ = true;
  if (t > static_cast<T>(config_.thermal.heater_off_C)) heater_latched_ = false;
  const bool rising =
      temp_count_ < kTempRing || heater_slope_C_s_ * T(3600) >= static_cast<T>(config_.thermal.heater_min_rise_C_h);
  heater_on_ = heater_latched_ && rising;
  // The cycle's slopes: heating while on, cooling once a heater phase has been seen and
  // the pack falls below heater_off_C again (the ring holds no heater-on sample then).
  // A phase's heating slope is its steepest ring slope: the ring starts it half cooling.
  if (heater_on_ && !heater_was_on_) {
    if (heater_rise_C_s_ > T(0)) heater_rise_prev_C_s_ = heater_rise_C_s_;
    heater_rise_C_s_ = T(0);
  }
  heater_was_on_ = heater_on_;
  if (temp_count_ == kTempRing) {
    if (heater_on_) heater_rise_C_s_ = numerics::max(heater_rise_C_s_, heater_slope_C_s_);
    if (!heater_on_ && heater_rise_C_s_ > T(0) && t < static_cast<T>(config_.thermal.heater_off_C) &&
        -heater_slope_C_s_ * T(3600) >= static_cast<T>(config_.thermal.heater_min_fall_C_h)) {
      heater_fall_C_s_ = -heater_slope_C_s_;
    }
  }
}

template <typename T, typename Regen>
void Estimator<T, Regen>::update_window(const Segment& d) {
  Segment& s = window_[window_head_];
  const auto add = [&d](Segment& x, std::int64_t sign) {
    x.distance_um += sign * d.distance_um;
    x.energy_mJ += sign * d.energy_mJ;
    x.model_energy_mJ += sign * d.model_energy_mJ;
    x.regen_mJ += sign * d.regen_mJ;
    x.model_regen_limit_mJ += sign * d.model_regen_limit_mJ;
    x.model_regen_free_mJ += sign * d.model_regen_free_mJ;
    x.heater_mJ += sign * d.heater_mJ;
    x.aux_mJ += sign * d.aux_mJ;
    x.time_ms += sign * d.time_ms;
  };
  add(s, 1);
  add(window_sum_, 1);
  if (s.distance_um < segment_um_) return;
  // Close the segment; the oldest one leaves the window.
  window_head_ = (window_head_ + 1) % kWindowSegments;
  Segment& oldest = window_[window_head_];
  window_sum_.distance_um -= oldest.distance_um;
  window_sum_.energy_mJ -= oldest.energy_mJ;
  window_sum_.model_energy_mJ -= oldest.model_energy_mJ;
  window_sum_.regen_mJ -= oldest.regen_mJ;
  window_sum_.model_regen_limit_mJ -= oldest.model_regen_limit_mJ;
  window_sum_.model_regen_free_mJ -= oldest.model_regen_free_mJ;
  window_sum_.heater_mJ -= oldest.heater_mJ;
  window_sum_.aux_mJ -= oldest.aux_mJ;
  window_sum_.time_ms -= oldest.time_ms;
  oldest = Segment{};
}

template <typename T, typename Regen>
void Estimator<T, Regen>::update_range() {
  constexpr T kMinDistance_m = T(100);  // below this a measured rate is noise
  const T lo = static_cast<T>(config_.window.min_consumption_J_m);
  const T hi = static_cast<T>(config_.window.max_consumption_J_m);
  const T trip_m = distance_.value();
  const T trip_J = consumed_.value() - regenerated_.value();
  const T window_m = static_cast<T>(window_sum_.distance_um) * T(1e-6f);
  const T window_J = static_cast<T>(window_sum_.energy_mJ) * T(1e-3f);
  const T window_model_J = static_cast<T>(window_sum_.model_energy_mJ) * T(1e-3f);
  const bool have_trip = trip_m >= kMinDistance_m;
  const bool have_window = window_m >= kMinDistance_m;
  const T trip_rate_total = have_trip ? numerics::clamp(trip_J / trip_m, lo, hi) : T(0);
  const T window_rate_total = have_window ? numerics::clamp(window_J / window_m, lo, hi) : T(0);
  // Base rates: without the battery heater's energy (it is predicted on its own below).
  const T window_heater_J = static_cast<T>(window_sum_.heater_mJ) * T(1e-3f);
  const T window_s = static_cast<T>(window_sum_.time_ms) * T(1e-3f);
  const T trip_rate = have_trip ? numerics::clamp((trip_J - heater_energy_.value()) / trip_m, lo, hi) : T(0);
  // The window split: distance energy (all but aux) per metre, and time energy (aux
  // without the heater) per second, over the metres ahead at the trip's mean speed
  // (stops and layovers in it). A layover entering or leaving the window then moves
  // the aux power by its share of the window's time, not of its distance.
  const T window_aux_J = static_cast<T>(window_sum_.aux_mJ) * T(1e-3f);
  const T trip_s = trip_time_.value();
  const T v_mean = trip_s > T(1) ? numerics::max(trip_m / trip_s, T(0.5f)) : T(0.5f);
  T window_rate = T(0);
  if (have_window && window_s > T(1) && have_trip) {
    const T aux_W = numerics::max(window_aux_J - window_heater_J, T(0)) / window_s;
    window_rate = numerics::clamp((window_J - window_aux_J) / window_m + aux_W / v_mean, lo, hi);
  } else if (have_window) {
    window_rate = numerics::clamp((window_J - window_heater_J) / window_m, lo, hi);
  }

  // The model's rate for the road ahead: the route look-ahead, else the model over the
  // window's road, else the configured default.
  const RoutePrediction<T>& route = route_.prediction();
  T model_rate = static_cast<T>(config_.window.default_consumption_J_m);
  if (route.valid && route.distance_m > kMinDistance_m) {
    model_rate = route.consumption_J_m;
  } else if (have_window) {
    model_rate = window_model_J / window_m;
  }
  model_rate = numerics::clamp(model_rate, lo, hi);

  // Measured rate: the trip average (long term, standstill and layovers included) with
  // the window (recent: follows a change of route, load or weather). It takes over from
  // the model as the trip grows (up to measured_weight_max after measured_ramp_m).
  const T tw = static_cast<T>(config_.window.trip_weight);
  T measured = T(0);
  if (have_trip && have_window) {
    measured = tw * trip_rate + (T(1) - tw) * window_rate;
  } else if (have_trip) {
    measured = trip_rate;
  }
  const T ramp = numerics::clamp(trip_m / static_cast<T>(config_.window.measured_ramp_m), T(0), T(1));
  const T w = have_trip ? static_cast<T>(config_.window.measured_weight_max) * ramp : T(0);
  const T blended = numerics::clamp(w * measured + (T(1) - w) * model_rate, lo, hi);

  // Regen the BMS charge limit clips now (J/m), expected back as the SoC falls: the loss
  // falls linearly from its value now to 0 at clip_free_soc, so the energy between the
  // SoC now and there goes at blended - clip/2 and the energy below at blended - clip.
  T clip = T(0);
  T k = T(1);
  if (have_window) {
    const T regen_J = static_cast<T>(window_sum_.regen_mJ) * T(1e-3f);
    const T m_limit_J = static_cast<T>(window_sum_.model_regen_limit_mJ) * T(1e-3f);
    const T m_free_J = static_cast<T>(window_sum_.model_regen_free_mJ) * T(1e-3f);
    if (m_limit_J > static_cast<T>(config_.regen_clip.min_regen_J_m) * window_m) {
      k = numerics::clamp(regen_J / m_limit_J, static_cast<T>(config_.regen_clip.ratio_min),
                          static_cast<T>(config_.regen_clip.ratio_max));
    }
    clip = w * numerics::clamp(k * (m_free_J - m_limit_J) / window_m, T(0), T(0.5f) * blended);
  }
  const T soc_now = soc_counter_.soc();
  const T usable_J = usable_energy_J(soc_now);
  const T soc_free = numerics::min(numerics::max(static_cast<T>(config_.regen_clip.free_soc), reserve_soc_), soc_now);
  const T above_J = energy_between_J(soc_free, soc_now);
  const T below_J = usable_J - above_J;
  const auto range_of = [&](T above, T below, T extra) {
    return above / numerics::max(blended + extra - T(0.5f) * clip, lo) +
           below / numerics::max(blended + extra - clip, lo);
  };
  // Battery heater, while on: heater_W per second at the trip's mean speed (layovers in
  // it), until the pack reaches heater_off_C at the measured slope. Its remaining energy is
  // spent first (from the energy above clip_free_soc, then below); if the range at the base
  // rate lasts less than the heater's time, the heater runs over all of it.
  T heater_J = T(0);
  // The cycling heater's mean power (0 until both slopes are known), as time energy.
  T cycle_W = T(0);
  const T rise = heater_on_ && heater_rise_prev_C_s_ > T(0) ? heater_rise_prev_C_s_ : heater_rise_C_s_;
  if (rise > T(0) && heater_fall_C_s_ > T(0)) {
    cycle_W = static_cast<T>(config_.thermal.heater_W) * heater_fall_C_s_ / (rise + heater_fall_C_s_);
  }
  else if (heater_on_ && rise > T(0) && config_.thermal.pack_heat_capacity_J_K > 0.0) {
    cycle_W = numerics::clamp(static_cast<T>(config_.thermal.heater_W) - static_cast<T>(config_.thermal.pack_heat_capacity_J_K) * rise,
                              T(0), static_cast<T>(config_.thermal.heater_W));
  }
  const T cycle_rate = have_window && window_s > T(1) ? cycle_W / v_mean : T(0);
  T range_m = range_of(above_J, below_J, cycle_rate);
  if (heater_on_ && have_window && window_s > T(1)) {
    const T heater_rate = static_cast<T>(config_.thermal.heater_W) / v_mean;
    const T min_slope = static_cast<T>(config_.thermal.heater_min_rise_C_h) / T(3600);
    bool finite = false;
    // The slope: the ring's, at least the previous heater phase's (the ring starts a new
    // phase with cooling samples in it).
    const T slope = numerics::max(heater_slope_C_s_, heater_rise_prev_C_s_);
    if (slope >= min_slope && slope > T(0)) {
      const T t_h = numerics::max(static_cast<T>(config_.thermal.heater_off_C) - heater_temp_C_, T(0)) / slope;
      heater_J = static_cast<T>(config_.thermal.heater_W) * t_h;
      const T above2 = numerics::max(above_J - heater_J, T(0));
      const T below2 = numerics::max(below_J - numerics::max(heater_J - above_J, T(0)), T(0));
      const T r = range_of(above2, below2, cycle_rate);
      finite = r >= t_h * v_mean;
      if (finite) range_m = r;
    }
    if (!finite) {
      heater_J = T(0);
      range_m = range_of(above_J, below_J, heater_rate);
    }
  }
  // The expected rate over the remaining range (= usable / range).
  const T expected = range_m > T(1) ? numerics::clamp(usable_J / range_m, lo, hi) : numerics::max(blended - clip, lo);

  // Band. Consumption ahead: expected x (1 +- u), u = the larger of band_min_rate, the
  // disagreement of the recent and the long-term rate, and the model's share of its
  // disagreement with the measurement. SoC: +- soc_uncertainty (in OCV energy).
  T u = static_cast<T>(config_.band.min_rate);
  if (have_trip && have_window) u = numerics::max(u, numerics::abs(window_rate - trip_rate) / expected);
  if (have_trip) u = numerics::max(u, (T(1) - w) * numerics::abs(model_rate - measured) / expected);
  if (!have_trip) u = numerics::max(u, static_cast<T>(config_.band.no_trip_rate));
  u = numerics::max(u, static_cast<T>(config_.band.clip_share) * clip / expected);
  const T cycle_J = cycle_rate * range_m;
  if (usable_J > T(1)) u += static_cast<T>(config_.band.heater_share) * (heater_J + cycle_J) / usable_J;
  const T rate_max = numerics::min(expected * (T(1) + u), hi);
  const T rate_min = numerics::max(expected * (T(1) - u), lo);
  const T du = out_.soc_uncertainty;
  const T usable_low_J = usable_energy_J(soc_now - du);
  const T usable_high_J = usable_energy_J(soc_now + du);
  constexpr T kJ_per_kWh = T(3.6e6f);
  constexpr T kJm_per_kWh_km = T(3600);
  out_.consumed_kWh = consumed_.value() / kJ_per_kWh;
  out_.regenerated_kWh = regenerated_.value() / kJ_per_kWh;
  out_.distance_km = trip_m * T(1e-3f);
  out_.trip_kWh_per_km = have_trip ? trip_rate_total / kJm_per_kWh_km : T(0);
  out_.window_kWh_per_km = have_window ? window_rate_total / kJm_per_kWh_km : T(0);
  out_.model_kWh_per_km = model_rate / kJm_per_kWh_km;
  out_.expected_kWh_per_km = expected / kJm_per_kWh_km;
  out_.regen_clipped_kWh_per_km = clip / kJm_per_kWh_km;
  out_.regen_clip_ratio = k;
  out_.heater_on = heater_on_;
  out_.heater_remaining_kWh = heater_J / kJ_per_kWh;
  out_.heater_cycle_kW = cycle_W * T(1e-3f);
  out_.usable_kWh = usable_J / kJ_per_kWh;
  out_.range_km = usable_J / expected * T(1e-3f);
  out_.range_low_km = usable_low_J / rate_max * T(1e-3f);
  out_.range_high_km = usable_high_J / rate_min * T(1e-3f);
  const SignalMonitor<T>& to_go = monitor(Signal::kRouteDistanceToGo);
  out_.route_valid = route.valid && to_go.usable() && to_go.value() > T(0);  // 0 m: no route
  out_.route_end_soc = route.end_soc;
  out_.route_energy_kWh = route.energy_J / kJ_per_kWh;
  out_.route_can_complete = out_.route_valid && route.end_soc >= reserve_soc_;
}

template <typename T, typename Regen>
void Estimator<T, Regen>::sanitize() {
  // Whatever happened upstream, nothing non-finite or absurd leaves the estimator
  // (clamp also maps NaN to the low end).
  using numerics::clamp;
  EstimatorOutputs<T>& o = out_;
  o.soc = clamp(o.soc, T(0), T(1));
  o.soc_model = clamp(o.soc_model, T(0), T(1));
  o.capacity_Ah = clamp(o.capacity_Ah, T(0), T(10000));
  o.soh = clamp(o.soh, T(0), T(2));
  o.soc_uncertainty = clamp(o.soc_uncertainty, T(0), T(1));
  o.battery_current_A = clamp(o.battery_current_A, T(-3000), T(3000));
  o.model_current_A = clamp(o.model_current_A, T(-3000), T(3000));
  o.battery_voltage_V = clamp(o.battery_voltage_V, T(0), T(2000));
  o.accel_m_s2 = clamp(o.accel_m_s2, T(-20), T(20));
  o.consumed_kWh = clamp(o.consumed_kWh, T(0), T(1e7f));
  o.regenerated_kWh = clamp(o.regenerated_kWh, T(0), T(1e7f));
  o.distance_km = clamp(o.distance_km, T(0), T(1e7f));
  o.trip_kWh_per_km = clamp(o.trip_kWh_per_km, T(0), T(10));
  o.window_kWh_per_km = clamp(o.window_kWh_per_km, T(0), T(10));
  o.model_kWh_per_km = clamp(o.model_kWh_per_km, T(0), T(10));
  o.expected_kWh_per_km = clamp(o.expected_kWh_per_km, T(0), T(10));
  o.regen_clipped_kWh_per_km = clamp(o.regen_clipped_kWh_per_km, T(0), T(10));
  o.regen_clip_ratio = clamp(o.regen_clip_ratio, T(0), T(10));
  o.heater_remaining_kWh = clamp(o.heater_remaining_kWh, T(0), T(10000));
  o.heater_cycle_kW = clamp(o.heater_cycle_kW, T(0), T(1000));
  o.usable_kWh = clamp(o.usable_kWh, T(0), T(10000));
  o.range_km = clamp(o.range_km, T(0), T(5000));
  o.range_low_km = clamp(o.range_low_km, T(0), o.range_km);
  o.range_high_km = clamp(o.range_high_km, o.range_km, T(5000));
  o.route_end_soc = clamp(o.route_end_soc, T(0), T(1));
  o.route_energy_kWh = clamp(o.route_energy_kWh, T(-10000), T(10000));
}

}  // namespace busrange::estimator
