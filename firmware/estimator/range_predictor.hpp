// RangePredictor: the remaining range to the reserve SoC and its band, a pure function of
// its inputs (the trip, the energy window, the model's or route's rate, the SoC, the
// heater's state) and the configuration (converted once, at construction).
//
//  - Rates (J/m): trip and window totals; the base rates without the battery heater; the
//    window split into distance energy per metre and time energy (aux without the heater)
//    per second at the trip's mean speed (a layover entering or leaving the window moves
//    the aux power by its share of the window's time, not of its distance).
//  - Measured = trip_weight x trip + (1 - trip_weight) x window; it takes over from the model
//    (the route look-ahead's rate, else the model over the window, else the default) over
//    measured_ramp_m of trip: blended = w x measured + (1 - w) x model.
//  - Regen clipped by the BMS charge limit now, expected back linearly to nothing at the SoC
//    the limit stops cutting it (in.free_soc: learnt, charge_limit_learner.hpp; the prior
//    regen_clip.free_soc): the energy above goes at blended - clip/2, below at blended - clip.
//  - Battery heater (heater_W: HeaterLearner's, the prior until learnt): while on, its
//    remaining energy heater_W x (heater_off_C - T) / slope is spent first; its cycles after that at their mean power (duty from the learnt slopes, or
//    before any cooling, the pack's heat loss while heating heater_W - C x s_on).
//  - Band: consumption expected x (1 +- u), u = the larger of band.min_rate, |window - trip| /
//    expected, (1 - w) |model - measured| / expected, clip x band.clip_share / expected (and
//    band.no_trip_rate before 100 m), plus band.heater_share x the heater's energy / usable;
//    and the SoC +- its stated uncertainty.
//  - Learnt in service (ServiceMemory): once a day has been learnt, the range is the learnt
//    SoC bands' distance from the SoC to the reserve, divided by today's ratio to the learnt
//    days (weighted d / (d + service.ramp_m) after d metres of today's driving): the look-back over days, which
//    knows the BMS clip, the heater and the route as they were. Band: u at least
//    band.min_rate, half today's deviation from the learnt days, and (1 - w) x 10 % while
//    today's ratio is young. basis says which prediction is used.
// All rates are clamped to [window.min_consumption_J_m, window.max_consumption_J_m].
#pragma once

#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/energy_window.hpp"
#include "firmware/estimator/pack_energy.hpp"
#include "firmware/estimator/route_predictor.hpp"
#include "firmware/estimator/thermal_observer.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/count_scale.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

// Which prediction the range comes from (Est_Diag RangeBasis).
// kBlock: the route look-ahead to the block's end, the look-back (learnt or window) beyond it;
// kBlockLookBack: the same, with the look-ahead not (yet) trusted: before the road behind has
// given the route's ratio, the block at the look-back's rate; found wrong (the road behind
// disagrees with the profile), the block's road at the rate measured behind the bus.
enum class RangeBasis : std::uint8_t { kDefault = 0, kWindow, kRoute, kLearnt, kBlock, kBlockLookBack };

constexpr const char* to_string(RangeBasis b) {
  switch (b) {
    case RangeBasis::kDefault: return "default";
    case RangeBasis::kWindow: return "window";
    case RangeBasis::kRoute: return "route";
    case RangeBasis::kLearnt: return "learnt";
    case RangeBasis::kBlock: return "block";
    case RangeBasis::kBlockLookBack: return "block_lookback";
  }
  return "unknown";
}

template <typename T>
struct RangeInputs {
  T trip_m = T(0);
  T trip_J = T(0);         // net battery energy over the trip
  T trip_heater_J = T(0);  // of which the heater (taken as on)
  T trip_s = T(0);
  Segment window{};        // the energy window's sum
  bool route_valid = false;      // a route pass has a rate for the road ahead
  T route_distance_m = T(0);
  T route_consumption_J_m = T(0);
  T soc = T(0);
  T soc_uncertainty = T(0);
  T capacity_As = T(0);
  HeaterState<T> heater{};
  T free_soc = T(0.8f);          // below it the BMS charge limit no longer cuts regen (ChargeLimitLearner)
  T heater_W = T(0);             // the heater's electric power (HeaterLearner: learnt, else the prior)
  bool learnt_valid = false;     // ServiceMemory has a learnt day
  T learnt_range_m = T(0);       // its bands' distance to the reserve at ratio 1
  T learnt_ratio = T(1);         // today / learnt, over today's bands
  T learnt_ratio_m = T(0);       // the distance that ratio rests on
  RoutePrediction<T> block{};    // the route look-ahead's last pass (to the block's end)
  T block_to_go_m = T(0);        // the route message's distance to go now
};

template <typename T>
struct RangePrediction {
  T trip_kWh_per_km = T(0);
  T window_kWh_per_km = T(0);
  T model_kWh_per_km = T(0);
  T expected_kWh_per_km = T(0);
  T regen_clipped_kWh_per_km = T(0);
  T regen_clip_ratio = T(1);
  T heater_remaining_kWh = T(0);
  T heater_cycle_kW = T(0);
  T usable_kWh = T(0);
  T range_km = T(0);
  T range_low_km = T(0);
  T range_high_km = T(0);
  RangeBasis basis = RangeBasis::kDefault;
  // The block's end (when the look-ahead has a pass): the SoC there and the energy to it,
  // corrected by what the trip measured (RangePredictor::block_energy).
  bool block_valid = false;
  bool block_lookback = false;  // the look-ahead found wrong: the rate measured behind
  T block_end_soc = T(0);
  T block_energy_J = T(0);
};

// In the trip's units (units.hpp: SI for a float; 1.024 MJ, 1,024 m, 1,024 s, kW, kJ/m for Fixed).
template <typename T>
class RangePredictor {
  using U = EstimatorUnits<T>;

 public:
  constexpr RangePredictor(const VehicleParams& p, const EstimatorConfig& c)
      : pack_(p),
        lo_(rate(c.window.min_consumption_J_m)),
        hi_(rate(c.window.max_consumption_J_m)),
        default_rate_(rate(c.window.default_consumption_J_m)),
        inv_ramp_m_(c.window.measured_ramp_m > 0.0 ? from(U::kDistance_m / c.window.measured_ramp_m) : T(U::kHuge)),
        weight_max_(from(c.window.measured_weight_max)),
        trip_weight_(from(c.window.trip_weight)),
        clip_min_regen_J_m_(rate(c.regen_clip.min_regen_J_m)),
        clip_ratio_min_(from(c.regen_clip.ratio_min)),
        clip_ratio_max_(from(c.regen_clip.ratio_max)),
        heater_off_C_(from(c.thermal.heater_off_C)),
        heater_min_rise_C_s_(from(c.thermal.heater_min_rise_C_h / 3600.0 * U::kTime_s)),
        heat_capacity_J_K_(in_units<T>(c.thermal.pack_heat_capacity_J_K, U::kEnergy_J)),
        service_ramp_m_(in_units<T>(c.service.ramp_m > 1.0 ? c.service.ramp_m : 1.0, U::kDistance_m)),
        band_min_rate_(from(c.band.min_rate)),
        band_no_trip_rate_(from(c.band.no_trip_rate)),
        band_clip_share_(from(c.band.clip_share)),
        band_heater_share_(from(c.band.heater_share)) {}

  RangePrediction<T> operator()(const RangeInputs<T>& in) const {
    const T kMinDistance_m = literal<T>(100.0f, U::kDistance_m);  // below this a measured rate is noise
    static constexpr numerics::Divisor<T> kInKWh(literal<T>(3.6e6f, U::kEnergy_J));
    static constexpr numerics::Divisor<T> kInKWhPerKm(literal<T>(3600.0f, U::kConsumption_J_m));
    const Segment& ws = in.window;
    const T trip_m = in.trip_m;
    const T window_m = um_.value_cast(ws.distance_um);
    const T window_J = mJ_.value_cast(ws.energy_mJ);
    const T window_model_J = mJ_.value_cast(ws.model_energy_mJ);
    const T window_heater_J = mJ_.value_cast(ws.heater_mJ);
    const T window_aux_J = mJ_.value_cast(ws.aux_mJ);
    const T window_s = ms_.value_cast(ws.time_ms);
    const bool have_trip = trip_m >= kMinDistance_m;
    const bool have_window = window_m >= kMinDistance_m;
    const bool have_time = have_window && window_s > kOneSecond;
    const T trip_rate_total = have_trip ? clamp(in.trip_J / trip_m) : T(0);
    const T window_rate_total = have_window ? clamp(window_J / window_m) : T(0);
    // Base rates: without the battery heater's energy (it is predicted on its own below).
    const T trip_rate = have_trip ? clamp((in.trip_J - in.trip_heater_J) / trip_m) : T(0);
    const T v_mean = in.trip_s > kOneSecond ? numerics::max(trip_m / in.trip_s, T(0.5f)) : T(0.5f);  // m/s in both
    T window_rate = T(0);
    if (have_time && have_trip) {
      const T aux_W = numerics::max(window_aux_J - window_heater_J, T(0)) / window_s;
      window_rate = clamp((window_J - window_aux_J) / window_m + aux_W / v_mean);
    } else if (have_window) {
      window_rate = clamp((window_J - window_heater_J) / window_m);
    }

    // The model's rate for the road ahead: the route look-ahead, else the model over the
    // window's road, else the configured default.
    T model_rate = default_rate_;
    if (in.route_valid && in.route_distance_m > kMinDistance_m) {
      model_rate = in.route_consumption_J_m;
    } else if (have_window) {
      model_rate = window_model_J / window_m;
    }
    model_rate = clamp(model_rate);

    // Measured: trip and window; it takes over from the model as the trip grows.
    T measured = T(0);
    if (have_trip && have_window) {
      measured = trip_weight_ * trip_rate + (T(1) - trip_weight_) * window_rate;
    } else if (have_trip) {
      measured = trip_rate;
    }
    T ramp = T(1);  // no ramp (measured_ramp_m 0): the measured rate at once
    if constexpr (std::is_floating_point_v<T>) {
      ramp = numerics::clamp(trip_m * inv_ramp_m_, T(0), T(1));
    } else if (inv_ramp_m_ != T(U::kHuge)) {  // kHuge x a trip would saturate
      ramp = numerics::clamp(trip_m * inv_ramp_m_, T(0), T(1));
    }
    const T w = have_trip ? weight_max_ * ramp : T(0);
    const T blended = clamp(w * measured + (T(1) - w) * model_rate);

    // Regen the BMS charge limit clips now (J/m), expected back as the SoC falls.
    T clip = T(0);
    T k = T(1);
    if (have_window) {
      const T regen_J = mJ_.value_cast(ws.regen_mJ);
      const T m_limit_J = mJ_.value_cast(ws.model_regen_limit_mJ);
      const T m_free_J = mJ_.value_cast(ws.model_regen_free_mJ);
      if (m_limit_J > clip_min_regen_J_m_ * window_m) {
        k = numerics::clamp(regen_J / m_limit_J, clip_ratio_min_, clip_ratio_max_);
      }
      clip = w * numerics::clamp(k * (m_free_J - m_limit_J) / window_m, T(0), T(0.5f) * blended);
    }
    const T soc_now = in.soc;
    const T usable_J = pack_.usable_J(soc_now, in.capacity_As);
    const T soc_free = numerics::min(numerics::max(in.free_soc, pack_.reserve_soc()), soc_now);
    const T above_J = pack_.between_J(soc_free, soc_now, in.capacity_As);
    const T below_J = usable_J - above_J;
    const auto range_of = [&](T above, T below, T extra) {
      return above / numerics::max(blended + extra - T(0.5f) * clip, lo_) +
             below / numerics::max(blended + extra - clip, lo_);
    };

    // Battery heater: its cycles' mean power (0 until both slopes are known, or before any
    // cooling the pack's heat loss while heating), as time energy at the trip's mean speed.
    const HeaterState<T>& h = in.heater;
    const T heater_W = in.heater_W;
    T heater_J = T(0);
    T cycle_W = T(0);
    const T rise = h.on && h.rise_prev_C_s > T(0) ? h.rise_prev_C_s : h.rise_C_s;
    if (rise > T(0) && h.fall_C_s > T(0)) {
      cycle_W = heater_W * h.fall_C_s / (rise + h.fall_C_s);
    } else if (h.on && rise > T(0) && heat_capacity_J_K_ > T(0)) {
      cycle_W = numerics::clamp(heater_W - heat_capacity_J_K_ * rise, T(0), heater_W);
    }
    const T cycle_rate = have_time ? cycle_W / v_mean : T(0);
    T range_m = range_of(above_J, below_J, cycle_rate);
    if (h.on && have_time) {
      // While on: its remaining energy is spent first (above free_soc, then below); if the
      // range at the base rate lasts less than the heater's time, it runs over all of it.
      // The slope: the ring's, at least the previous phase's (a phase just begun starts cooling).
      bool finite = false;
      const T slope = numerics::max(h.slope_C_s, h.rise_prev_C_s);
      if (slope >= heater_min_rise_C_s_ && slope > T(0)) {
        const T t_h = numerics::max(heater_off_C_ - h.temp_C, T(0)) / slope;
        heater_J = heater_W * t_h;
        const T above2 = numerics::max(above_J - heater_J, T(0));
        const T below2 = numerics::max(below_J - numerics::max(heater_J - above_J, T(0)), T(0));
        const T r = range_of(above2, below2, cycle_rate);
        finite = r >= t_h * v_mean;
        if (finite) range_m = r;
      }
      if (!finite) {
        heater_J = T(0);
        range_m = range_of(above_J, below_J, heater_W / v_mean);
      }
    }
    const T heater_now_J = heater_J;  // for the block ahead (the learnt days below drop them)
    const T cycle_now_W = cycle_W;
    RangeBasis basis = in.route_valid && in.route_distance_m > kMinDistance_m ? RangeBasis::kRoute
                       : have_trip                                            ? RangeBasis::kWindow
                                                                              : RangeBasis::kDefault;
    // Learnt in service: the learnt bands, scaled by today's ratio to them.
    T learnt_u = T(0);
    if (in.learnt_valid && in.learnt_range_m > T(0)) {
      // Today's ratio rests on d metres: weighted d / (d + service.ramp_m), as a mean of
      // laps whose layovers and morning warm-up scatter it (the noise falls as 1 / d).
      const T d = numerics::max(in.learnt_ratio_m, T(0));
      const T wl = d / (d + service_ramp_m_);
      const T ratio = numerics::clamp(in.learnt_ratio, T(0.5f), T(2));
      range_m = in.learnt_range_m / (T(1) + wl * (ratio - T(1)));
      heater_J = T(0);  // the learnt days hold the heater as it ran
      cycle_W = T(0);
      learnt_u = numerics::max(T(0.5f) * numerics::abs(ratio - T(1)), (T(1) - wl) * T(0.1f));
      basis = RangeBasis::kLearnt;
    }
    // The block ahead: the look-ahead to its end, then the look-back's rate (as above) beyond.
    const RangeBasis look_back = basis;
    const T lb_rate = range_m > kOneMetre ? usable_J / range_m : numerics::max(blended - clip, lo_);
    // The heater's energy ahead where it is known; else what it drew is left in the aux power.
    const bool heater_known = heater_now_J > T(0) || cycle_now_W > T(0);
    const Block block = block_energy(in, w, have_trip && have_time, v_mean, window_s,
                                     heater_known ? window_aux_J - window_heater_J : window_aux_J, heater_now_J,
                                     cycle_now_W, lb_rate);
    if (block.valid) {
      if (block.energy_J < usable_J) {
        range_m = block.distance_m + (usable_J - block.energy_J) / lb_rate;
      } else if constexpr (std::is_floating_point_v<T>) {
        range_m = block.distance_m * usable_J / numerics::max(block.energy_J, kOneJoule);
      } else {  // the share first: distance x energy (150 x 880 units) is beyond the format
        range_m = block.distance_m * (usable_J / numerics::max(block.energy_J, kOneJoule));
      }
      basis = block.lookback ? RangeBasis::kBlockLookBack : RangeBasis::kBlock;
    }
    // The expected rate over the remaining range (= usable / range).
    const T expected = range_m > kOneMetre ? clamp(usable_J / range_m) : numerics::max(blended - clip, lo_);

    // Band: consumption spread u and the SoC's stated uncertainty.
    T u = band_min_rate_;
    if (look_back == RangeBasis::kLearnt) {
      u = numerics::max(u, learnt_u);
    } else {
      if (have_trip && have_window) u = numerics::max(u, numerics::abs(window_rate - trip_rate) / expected);
      if (have_trip) u = numerics::max(u, (T(1) - w) * numerics::abs(model_rate - measured) / expected);
      if (!have_trip) u = numerics::max(u, band_no_trip_rate_);
      u = numerics::max(u, band_clip_share_ * clip / expected);
    }
    const T cycle_J = look_back == RangeBasis::kLearnt ? T(0) : cycle_rate * range_m;
    if (usable_J > kOneJoule) u += band_heater_share_ * (heater_J + cycle_J) / usable_J;
    const T rate_max = numerics::min(expected * (T(1) + u), hi_);
    const T rate_min = numerics::max(expected * (T(1) - u), lo_);
    const T du = in.soc_uncertainty;

    RangePrediction<T> o;
    o.trip_kWh_per_km = have_trip ? kInKWhPerKm(trip_rate_total) : T(0);
    o.window_kWh_per_km = have_window ? kInKWhPerKm(window_rate_total) : T(0);
    o.model_kWh_per_km = kInKWhPerKm(model_rate);
    o.expected_kWh_per_km = kInKWhPerKm(expected);
    o.regen_clipped_kWh_per_km = kInKWhPerKm(clip);
    o.regen_clip_ratio = k;
    o.heater_remaining_kWh = kInKWh(heater_J);
    const T kW_per_power = literal<T>(1e-3f, 1.0 / U::kPower_W);  // 1e-3 kW/W; 1 in Fixed's kW
    const T km_per_distance = literal<T>(1e-3f, 1.0 / U::kDistance_m);
    o.heater_cycle_kW = cycle_W * kW_per_power;
    o.usable_kWh = kInKWh(usable_J);
    o.range_km = usable_J / expected * km_per_distance;
    o.range_low_km = pack_.usable_J(soc_now - du, in.capacity_As) / rate_max * km_per_distance;
    o.range_high_km = pack_.usable_J(soc_now + du, in.capacity_As) / rate_min * km_per_distance;
    o.basis = basis;
    o.block_valid = block.valid;
    o.block_lookback = block.lookback;
    if (block.valid) {
      o.block_energy_J = block.energy_J;
      o.block_end_soc = soc_now - block_delta_soc(in, block.energy_J);
    }
    return o;
  }

  constexpr const PackEnergy<T>& pack() const { return pack_; }

 private:
  struct Block {
    bool valid = false;
    bool lookback = false;
    T distance_m = T(0);
    T energy_J = T(0);
  };

  // The energy to the block's end: the pass's road less what the bus has driven since it
  // started (the share to_go / covered of it); before the road behind has given this route's
  // ratio, at the look-back's rate; then its traction x the measured / modelled ratio
  // of the road behind (or, the look-ahead found wrong, at the rate measured behind), the aux
  // power measured (without the heater) over the time it takes (the trip's mean speed with its
  // stops and layovers, blended in with the measured weight w from the profile's own time), and
  // the heater: what is left of its phase and its cycles' mean power.
  Block block_energy(const RangeInputs<T>& in, T w, bool measured, T v_mean, T window_s, T window_aux_J,
                     T heater_J, T cycle_W, T look_back_J_m) const {
    Block b;
    const RoutePrediction<T>& rp = in.block;
    if (!rp.valid || !(rp.distance_m > kOneMetre)) return b;
    const T f = numerics::clamp(in.block_to_go_m / rp.distance_m, T(0), T(1));
    b.valid = true;
    b.distance_m = rp.distance_m * f;
    if (!rp.ratio_measured) {
      // The road behind has not confirmed this route's profile yet: the look-back's rate.
      b.lookback = true;
      b.energy_J = look_back_J_m * b.distance_m;
      return b;
    }
    b.lookback = rp.lookahead_wrong;
    const T t_model = rp.time_s * f;
    const T t = measured ? w * b.distance_m / v_mean + (T(1) - w) * t_model : t_model;
    const T aux_W = measured ? numerics::max(window_aux_J, T(0)) / window_s
                             : (rp.time_s > kOneSecond ? (rp.energy_J - rp.traction_J) / rp.time_s : T(0));
    const T traction = b.lookback ? rp.back_rate_J_m * b.distance_m : rp.ratio * rp.traction_J * f;
    b.energy_J = traction + aux_W * t + numerics::min(heater_J, in.heater_W * t) + cycle_W * t;
    return b;
  }
  // The SoC the block's energy takes: the model's own SoC change over the pass scaled by the
  // energy (its voltage under load), else at the OCV slope below the SoC.
  T block_delta_soc(const RangeInputs<T>& in, T energy_J) const {
    const RoutePrediction<T>& rp = in.block;
    const T model_dsoc = rp.start_soc - rp.end_soc;
    if (rp.energy_J > literal<T>(1.0e5f, U::kEnergy_J) && model_dsoc > T(0)) return model_dsoc * energy_J / rp.energy_J;
    const T per_soc = pack_.between_J(in.soc - T(0.01f), in.soc, in.capacity_As) * T(100);
    return per_soc > kOneJoule ? energy_J / per_soc : T(0);
  }

  static constexpr T from(double v) { return numerics::from_double<T>(v); }
  static constexpr T rate(double J_m) { return in_units<T>(J_m, U::kConsumption_J_m); }
  // The floors of the SI code's "> T(1)" tests, in the trip's units (one raw step at least).
  static constexpr T kOneSecond = in_units_positive<T>(1.0, U::kTime_s);
  static constexpr T kOneMetre = in_units_positive<T>(1.0, U::kDistance_m);
  static constexpr T kOneJoule = in_units_positive<T>(1.0, U::kEnergy_J);
  T clamp(T rate) const { return numerics::clamp(rate, lo_, hi_); }

  PackEnergy<T> pack_;
  T lo_;
  T hi_;
  T default_rate_;
  T inv_ramp_m_;
  T weight_max_;
  T trip_weight_;
  T clip_min_regen_J_m_;
  T clip_ratio_min_;
  T clip_ratio_max_;
  T heater_off_C_;
  T heater_min_rise_C_s_;
  T heat_capacity_J_K_;
  T service_ramp_m_;
  T band_min_rate_;
  T band_no_trip_rate_;
  T band_clip_share_;
  T band_heater_share_;
  // The window's sums (um, mJ, ms) in the trip's units.
  numerics::CountScale<T> um_ = numerics::CountScale<T>::of_literal(1e-6f, U::kDistance_m);
  numerics::CountScale<T> mJ_ = numerics::CountScale<T>::of_literal(1e-3f, U::kEnergy_J);
  numerics::CountScale<T> ms_ = numerics::CountScale<T>::of_literal(1e-3f, U::kTime_s);
};

}  // namespace busrange::estimator
