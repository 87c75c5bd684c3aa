// ResistanceLearner: the pack's ohmic resistance R0 from current steps at the pack meter
// (issue 11), with its uncertainty. The datasheet's R0 is a 25 degC value of a new pack; an
// aged pack has up to twice it and a cold one 2-4x (the cells' resistance-vs-temperature
// curve), and R0 x I is in every OCV point (V + R0 I) and in the model's power limit.
//
// PackMeter_Measure samples the pack voltage and the magnitude of the current at the same
// instant (1 s); the BMS current gives the sign (a sample whose BMS current or pack-meter
// current is below resistance.sign_current_A has none and is skipped). Two consecutive
// samples (not across a gap: the estimator breaks the pair while the meter is stale) whose currents differ by at least
// resistance.step_A are a step:
//   dV' = (V_b - V_a) - (OCV(SoC_b) - OCV(SoC_a)),   r = -dV' / dI
// (the OCV moves with the charge counted between them: 0.01 V a second at 300 A). The RC
// branch moves little in a second (1-3 % of R1 x dI). Steps whose r lies outside
// [resistance.min_factor, resistance.max_factor] x the datasheet's R0 are refused (a sign or a sample misread). The
// estimate is their least-squares fit weighted by dI^2, forgetting with
// resistance.memory_steps (the pack's temperature changes over hours):
//   R0 = S_vi / S_ii,  S_vi = sum w (-dV' dI), S_ii = sum w dI^2, w = (1 - 1/memory)^age
// and its standard error from the steps' weighted scatter, sqrt((S_vv / S_ii - R0^2) / n).
// Until resistance.min_steps steps nothing is learnt (the estimator keeps the datasheet's R0).
// One call per pack-meter sample; nothing a tick.
#pragma once

#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

template <typename T>
class ResistanceLearner {
  using U = EstimatorUnits<T>;

 public:
  // datasheet_ohm and c in SI; the samples and r0_ohm() in T's tick units (0.1 Ohm for Fixed).
  constexpr ResistanceLearner(double datasheet_ohm, const ResistanceConfig& c)
      : step_A_(in_units<T>(c.step_A, U::kCurrent_A)),
        sign_A_(in_units<T>(c.sign_current_A, U::kCurrent_A)),
        min_ohm_(in_units<T>(c.min_factor * datasheet_ohm, U::kResistance_ohm)),
        max_ohm_(in_units<T>(c.max_factor * datasheet_ohm, U::kResistance_ohm)),
        keep_(numerics::from_double<T>(1.0 - 1.0 / c.memory_steps)),
        min_steps_(static_cast<std::uint16_t>(c.min_steps < 65535.0 ? c.min_steps : 65535.0)) {}

  void break_pair() { have_prev_ = false; }

  // A pack-meter sample: its voltage and current magnitude, the BMS current now (its sign) and
  // the OCV at the counted SoC now. Returns true if it completed a step that was taken.
  bool sample(T pack_V, T pack_abs_A, T battery_A, T ocv_V) {
    const bool signed_ok = numerics::abs(battery_A) >= sign_A_ && pack_abs_A >= sign_A_;
    const T i = battery_A < T(0) ? -pack_abs_A : pack_abs_A;
    bool taken = false;
    if (signed_ok && have_prev_) {
      const T di = i - prev_i_;
      if (!(numerics::abs(di) < step_A_)) {
        const T dv = (pack_V - ocv_V) - prev_v_ocv_;
        const T r = -dv / di;
        if (r >= min_ohm_ && r <= max_ohm_) {
          s_vi_ = keep_ * s_vi_ - dv * di;
          s_ii_ = keep_ * s_ii_ + di * di;
          s_vv_ = keep_ * s_vv_ + dv * dv;
          n_ = keep_ * n_ + T(1);
          if (steps_ < 65535) ++steps_;
          taken = true;
        } else if (refused_ < 255) {
          ++refused_;
        }
      }
    }
    have_prev_ = signed_ok;
    prev_v_ocv_ = pack_V - ocv_V;
    prev_i_ = i;
    return taken;
  }

  bool learnt() const { return steps_ >= min_steps_ && s_ii_ > T(0); }
  // The fit (ohm) and its standard error; 0 until learnt().
  T r0_ohm() const { return learnt() ? s_vi_ / s_ii_ : T(0); }
  T sigma_ohm() const {
    if (!learnt()) return T(0);
    const T r = s_vi_ / s_ii_;
    return numerics::sqrt(numerics::max(s_vv_ / s_ii_ - r * r, T(0)) / n_);
  }
  std::uint16_t steps() const { return steps_; }   // saturating
  std::uint8_t refused() const { return refused_; }

 private:
  T step_A_;
  T sign_A_;
  T min_ohm_;
  T max_ohm_;
  T keep_;
  T prev_v_ocv_ = T(0);  // the last sample's V - OCV
  T prev_i_ = T(0);
  T s_vi_ = T(0);
  T s_ii_ = T(0);
  T s_vv_ = T(0);
  T n_ = T(0);  // the steps' weight (forgetting)
  std::uint16_t min_steps_;
  std::uint16_t steps_ = 0;
  std::uint8_t refused_ = 0;
  bool have_prev_ = false;
};

}  // namespace busrange::estimator
