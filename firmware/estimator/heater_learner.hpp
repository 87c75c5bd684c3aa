// HeaterLearner: the battery heater's electric power, learnt from the aux inverter's power
// (aux current x link voltage: the heater draws from it) at the heater's own switching, so
// that an unseen bus needs no rating: thermal.heater_W is the prior until a step is learnt.
//
// The BMS switches the heater at its own temperatures (not the configured heater_on_C /
// heater_off_C the observer latches on), so the steps are found in the aux power itself:
//  - 15 s blocks (aux power, pack temperature and the share of time moving, each a mean),
//    a ring of 19: 9 before, 1 skipped around the switching, 9 after (135 s a side);
//  - a step: the median of the after blocks minus that of the before blocks (the median drops
//    the compressor's ~40 s bursts and the doors' HVAC at stops), of one sign for five
//    blocks running: then the switching sits in the skipped block (centred); the step 2
//    blocks before and after that within kMaxSpread of it (each side level: no other load
//    switched inside one);
//  - taken if within kMinStep_W..kMaxStep_W; the pack's temperature slope changed with it
//    (the least-squares slope of each side) by at least kMinHeatShare x step / the configured
//    heat capacity (a lower bound: the cells only) and by kMinSlope_C_h at least (a 4 kW
//    heater into 4.7 MJ/K is 3 K/h), so a cabin HVAC or compressor step, which
//    does not heat the pack, and a chiller's (the pack cools) are not; the bus moved as much
//    after as before, and not standing on one side only (a layover's HVAC low mode, a key-off,
//    the charger are steps where the bus stops); the pack not warm
//    (below heater_off_C + kWarmMargin_K);
//  - the power: the median of the last kSteps steps taken (one step: that step; the prior's
//    error, a datasheet's against this bus, is larger than a checked step's).
// A block with the aux current or the temperature usable for less than a third of it breaks
// the ring (the drive data's sensor gaps are seconds: a block is a mean over its usable time).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/signals.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

template <typename T>
class HeaterLearner {
  using U = EstimatorUnits<T>;

 public:
  static constexpr std::size_t kSide = 9;               // blocks a side
  static constexpr std::size_t kBlocks = 2 * kSide + 1;  // and the skipped one between
  static constexpr std::size_t kSteps = 7;              // the median's steps
  // The after median turns with (kSide + 1) / 2 new blocks; all kSide new: centred.
  static constexpr std::uint8_t kCentred = static_cast<std::uint8_t>((kSide + 1) / 2);
  static constexpr double kBlock_s = 15.0;
  static constexpr double kMinStep_W = 1000.0;   // below: the doors' and fans' loads
  static constexpr double kMaxStep_W = 30000.0;  // above: no bus battery heater (HV heaters 5-20 kW)
  static constexpr double kMinHeatShare = 0.2;   // the plant's heat capacity up to 5x the cells'
  static constexpr double kMaxMovingChange = 0.3;
  static constexpr double kMaxSpread = 1.25;     // the step 30 s either side of centred, at most x this
  static constexpr double kMinSlope_C_h = 2.0;   // above the drive's I^2 R and the sides' slope noise
  static constexpr double kWarmMargin_K = 10.0;
  static constexpr double kSlopeDen = (kSide - 1.0) * kSide * (kSide + 1.0) / 12.0;  // sum (i - c)^2

  explicit constexpr HeaterLearner(const ThermalConfig& c)
      : enabled_(c.heater_W > 0.0),
        power_W_(in_units<T>(c.heater_W, U::kPower_W)),  // the prior until a step is taken
        block_s_(numerics::from_double<T>(kBlock_s)),
        min_valid_s_(numerics::from_double<T>(kBlock_s / 3.0)),
        min_step_W_(in_units<T>(kMinStep_W, U::kPower_W)),
        max_step_W_(in_units<T>(kMaxStep_W, U::kPower_W)),
        // Slopes per U::kTime_s (K/ks for Fixed: 2 C/h is 0.56, not 145 raw steps of K/s).
        heat_per_W_(numerics::from_double<T>(
            c.pack_heat_capacity_J_K > 0.0 ? kMinHeatShare / c.pack_heat_capacity_J_K * U::kTime_s * U::kPower_W : 0.0)),
        // Least squares over kSide blocks at kBlock_s: slope = sum (i - c) T_i / (sum (i - c)^2 kBlock_s).
        inv_slope_den_(numerics::from_double<T>(U::kTime_s / (kSlopeDen * kBlock_s))),
        max_moving_change_(numerics::from_double<T>(kMaxMovingChange)),
        max_spread_(numerics::from_double<T>(kMaxSpread)),
        min_dslope_(numerics::from_double<T>(kMinSlope_C_h / 3600.0 * U::kTime_s)),
        warm_C_(numerics::from_double<T>(c.heater_off_C + kWarmMargin_K)) {}

  // One tick: the aux power (aux_usable: measured this tick), the pack temperature, whether
  // the bus moves.
  void update(bool aux_usable, T aux_W, const SignalMonitor<T>& temp, bool moving, T dt) {
    if (!enabled_) return;
    acc_s_ += dt;
    if (aux_usable && temp.usable()) {
      acc_valid_s_ += dt;
      acc_aux_ += aux_W * dt;
      acc_temp_ += temp.value() * dt;
      if (moving) acc_moving_s_ += dt;
    }
    if (acc_s_ < block_s_) return;
    if (acc_valid_s_ >= min_valid_s_) {
      const T inv = T(1) / acc_valid_s_;
      aux_[head_] = acc_aux_ * inv;
      temp_[head_] = acc_temp_ * inv;
      moving_[head_] = static_cast<std::uint8_t>(numerics::to_int32(acc_moving_s_ * inv * T(100) + T(0.5f)));
      head_ = (head_ + 1) % kBlocks;
      if (full_ < kBlocks) ++full_;
      if (full_ == kBlocks) evaluate();
    } else {
      full_ = 0;  // a gap: no step across it
      run_ = 0;
      pending_W_ = T(0);
    }
    acc_s_ = acc_valid_s_ = acc_aux_ = acc_temp_ = acc_moving_s_ = T(0);
  }

  // The heater's electric power (W): learnt, else the prior (thermal.heater_W).
  T power_W() const { return power_W_; }
  bool learnt() const { return steps_ > 0; }
  // For the NV record: the learnt power in 250 W (0: not learnt), and back as one step taken
  // (the median of the next days' steps goes on from it).
  std::uint8_t stored_power() const {
    if (!learnt()) return 0;
    const std::int32_t q = numerics::to_int32(power_W_ * literal<T>(0.004f, 1.0 / U::kPower_W) + T(0.5f));
    return static_cast<std::uint8_t>(q < 1 ? 1 : q > 255 ? 255 : q);
  }
  void restore_power(std::uint8_t power_250W) {
    const T w = numerics::from_int<T>(power_250W) * literal<T>(250.0f, U::kPower_W);
    if (power_250W != 0 && w >= min_step_W_ && w <= max_step_W_) add_step(w);
  }
  std::uint16_t steps() const { return steps_; }

 private:
  // Block i of the ring, 0 the oldest.
  std::size_t at(std::size_t i) const { return (head_ + i) % kBlocks; }

  void evaluate() {
    std::array<T, kSide> b{};
    std::array<T, kSide> a{};
    T slope_b = T(0);
    T slope_a = T(0);
    int moving_b = 0;
    int moving_a = 0;
    for (std::size_t i = 0; i < kSide; ++i) {
      const std::size_t ib = at(i);
      const std::size_t ia = at(kSide + 1 + i);
      b[i] = aux_[ib];
      a[i] = aux_[ia];
      const T x = numerics::from_int<T>(static_cast<int>(i) - static_cast<int>(kSide / 2));
      slope_b += x * temp_[ib];
      slope_a += x * temp_[ia];
      moving_b += moving_[ib];
      moving_a += moving_[ia];
    }
    const T step = median(a) - median(b);
    const T mag = numerics::abs(step);
    const std::int8_t sign = step > T(0) ? 1 : -1;
    if (!(mag >= min_step_W_)) {
      run_ = 0;
      return;
    }
    run_ = sign == run_sign_ && run_ < 255 ? static_cast<std::uint8_t>(run_ + 1) : 1;
    run_sign_ = sign;
    // The step as seen 2 blocks before and after centred must agree with it: a cabin HVAC or
    // compressor switching inside a side moves it as it passes the side's middle.
    if (run_ == kCentred - 2) early_W_ = mag;
    if (run_ == kCentred) pending_W_ = centred_ok(mag, sign, slope_b, slope_a, moving_b, moving_a) ? mag : T(0);
    if (run_ == kCentred + 2 && pending_W_ > T(0)) {
      const T lo = numerics::min(numerics::min(early_W_, mag), pending_W_);
      const T hi = numerics::max(numerics::max(early_W_, mag), pending_W_);
      if (hi <= max_spread_ * lo) add_step(pending_W_);
      pending_W_ = T(0);
    }
  }

  // The checks where the switching sits in the skipped block.
  bool centred_ok(T mag, std::int8_t sign, T slope_b, T slope_a, int moving_b, int moving_a) const {
    if (mag > max_step_W_) return false;
    const T dslope = (slope_a - slope_b) * inv_slope_den_ * numerics::from_int<T>(sign);
    if (!(dslope >= min_dslope_) || dslope < heat_per_W_ * mag) return false;
    const T dmoving = numerics::from_int<T>(moving_a - moving_b) * T(1.0f / (100.0f * kSide));
    if (numerics::abs(dmoving) > max_moving_change_) return false;
    constexpr int kStanding = 10 * static_cast<int>(kSide);  // below 10 % of the side moving
    if ((moving_b < kStanding) != (moving_a < kStanding)) return false;
    return temp_[at(kSide)] < warm_C_;
  }

  void add_step(T w) {
    steps_w_[next_] = w;
    next_ = (next_ + 1) % kSteps;
    if (steps_ < 65535) ++steps_;
    const std::size_t n = steps_ < kSteps ? steps_ : kSteps;
    std::array<T, kSteps> s = steps_w_;
    sort(s.data(), n);
    power_W_ = n % 2 == 1 ? s[n / 2] : T(0.5f) * (s[n / 2 - 1] + s[n / 2]);
  }

  static void sort(T* v, std::size_t n) {
    for (std::size_t i = 1; i < n; ++i) {
      const T x = v[i];
      std::size_t j = i;
      for (; j > 0 && v[j - 1] > x; --j) v[j] = v[j - 1];
      v[j] = x;
    }
  }
  static T median(std::array<T, kSide> v) {
    sort(v.data(), kSide);
    return v[kSide / 2];
  }

  bool enabled_;
  T power_W_;
  T block_s_;
  T min_valid_s_;
  T min_step_W_;
  T max_step_W_;
  T heat_per_W_;     // the least slope change a watt of heater makes (K/s per W)
  T inv_slope_den_;
  T max_moving_change_;
  T max_spread_;
  T min_dslope_;
  T warm_C_;
  // The block being accumulated
  T acc_s_ = T(0);
  T acc_valid_s_ = T(0);
  T acc_aux_ = T(0);
  T acc_temp_ = T(0);
  T acc_moving_s_ = T(0);
  // The ring of blocks
  std::array<T, kBlocks> aux_{};
  std::array<T, kBlocks> temp_{};
  std::array<std::uint8_t, kBlocks> moving_{};  // percent of the block
  std::size_t head_ = 0;  // next slot (the oldest once full)
  std::size_t full_ = 0;
  std::uint8_t run_ = 0;  // blocks the present step has held
  std::int8_t run_sign_ = 0;
  T early_W_ = T(0);    // the step 2 blocks before centred
  T pending_W_ = T(0);  // centred and checked, until 2 blocks after
  // The steps taken
  std::array<T, kSteps> steps_w_{};
  std::size_t next_ = 0;
  std::uint16_t steps_ = 0;
};

}  // namespace busrange::estimator
