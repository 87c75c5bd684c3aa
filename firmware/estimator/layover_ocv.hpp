// LayoverOcv: an OCV point from a layover, a quasi-rest under the aux load (issue 11).
//
// A rest (|I| < rest.current_A for rest.time_s) never happens in service: layovers are
// short (5 min) and the aux, HVAC and compressor draw 5-60 A. A layover is quiet enough:
// while |I| < layover.current_A, each pack-meter sample gives
//   x = OCV^-1(V + R0 I) - SoC_count,
// the OCV SoC's offset from the Coulomb count at that instant (the count carries the
// layover's own discharge, so x does not drift with it). What is left in x is the pack's
// relaxation: the RC branch discharging towards the OCV after the drive (tens of seconds
// at 25 degC, minutes in a cold pack). x is averaged over blocks of layover.block_s; the
// last three block means m0, m1, m2 of an exponential relaxation are a geometric series, so
// its end value is Aitken's extrapolation
//   d1 = m1 - m0, d2 = m2 - m1, r = d2 / d1,   x_inf = m2 + d2 r / (1 - r)
// (only for a monotone series with 0 < r <= layover.max_ratio: else x_inf = m2). The point's
// relaxation error (1 sigma) is the extrapolated part |x_inf - m2|, or |d2| when nothing
// was extrapolated. A quasi-rest of at least layover.time_s (three blocks) gives the point
// when it ends (the current rises, the charger connects, the key goes off: finish()); the
// estimator adds its OCV error (voltage, R0 I at layover.current_A, temperature over
// the OCV slope) and hands it to the capacity learner as a partial-window point.
// The blocks and the OCV inverse run at the pack meter's rate (1 s); a quiet tick adds its dt.
#pragma once

#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

template <typename T>
struct LayoverPoint {
  bool valid = false;
  T offset = T(0);       // x_inf: OCV SoC - counted SoC (add the count now)
  T relax_sigma = T(0);  // the relaxation's share of its SoC error (1 sigma)
  T current_A = T(0);    // layover.current_A: the bound of its current (R0 I in the OCV error)
};

template <typename T>
class LayoverOcv {
 public:
  // pack_meter_cycle_s: PackMeter_Measure's cycle time (the DBC's), the samples' spacing.
  constexpr LayoverOcv(const LayoverConfig& c, double pack_meter_cycle_s)
      : current_A_(in_units<T>(c.current_A, EstimatorUnits<T>::kCurrent_A)),
        min_blocks_(static_cast<std::uint8_t>(c.block_s > 0.0 && c.time_s / c.block_s < 255.0
                                                   ? c.time_s / c.block_s + 0.999 : 255.0)),
        block_s_(numerics::from_double<T>(c.block_s)),
        max_ratio_(numerics::from_double<T>(c.max_ratio)),
        per_block_(samples_per_block(c.block_s, pack_meter_cycle_s)) {}

  // The estimator decides, each tick, whether the pack is quiet: |I| below layover.current_A
  // with a measured current (quiet_current()), the SoC known, not on the charger, inside the OCV
  // table's temperatures. Not quiet: finish() (if active()). Quiet: add_time(dt), and
  // add_sample() on a pack-meter sample. A current from the model only (a sensor gap) is quiet:
  // time goes on, nothing is sampled.
  bool quiet_current(T current_A) const { return numerics::abs(current_A) < current_A_; }
  bool active() const { return since_s_ > T(0) || blocks_ > 0 || block_n_ > 0; }
  void add_time(T dt) { since_s_ = numerics::min(since_s_ + dt, T(EstimatorUnits<T>::kMaxAge_s)); }

  // A pack-meter sample while quiet: x (OCV SoC - counted SoC). A block is
  // layover.block_s of the meter's samples (60 at 1 s); a gap longer than a block with no
  // sample starts the quasi-rest again.
  void add_sample(T x) {
    if (!advance()) return;
    block_x_ += x;
    if (++block_n_ < per_block_) return;
    const T n = numerics::from_int<T>(block_n_);
    m_[0] = m_[1];
    m_[1] = m_[2];
    m_[2] = block_x_ / n;
    blocks_ = blocks_ < 255 ? static_cast<std::uint8_t>(blocks_ + 1) : blocks_;
    block_x_ = T(0);
    block_n_ = 0;
  }

  // The quasi-rest ends now (the current rises, the charger, the key goes off): its point, if it
  // lasted layover.time_s with three whole blocks.
  LayoverPoint<T> finish() {
    LayoverPoint<T> p;
    if (advance() && blocks_ >= 3 && blocks_ >= min_blocks_) {
      const T d1 = m_[1] - m_[0];
      const T d2 = m_[2] - m_[1];
      T extra = T(0);
      // Of one sign (not d1 x d2 > 0: two 1e-4 steps' product is below Fixed's resolution).
      const bool same_sign = (d1 > T(0) && d2 > T(0)) || (d1 < T(0) && d2 < T(0));
      if (same_sign && numerics::abs(d2) <= max_ratio_ * numerics::abs(d1)) {
        const T r = d2 / d1;
        // Below 1 for a float (max_ratio < 1); in Fixed, steps of a few raw make it round to 1.
        if (r < T(1)) extra = d2 * r / (T(1) - r);
      }
      p.valid = true;
      p.offset = m_[2] + extra;
      p.relax_sigma = extra != T(0) ? numerics::abs(extra) : numerics::abs(d2);
      p.current_A = current_A_;
    }
    reset();
    return p;
  }

  std::uint8_t blocks() const { return blocks_; }

 private:
  // False (and reset) after a gap longer than a block since the last sample.
  bool advance() {
    if (since_s_ > block_s_) {
      reset();
      return false;
    }
    since_s_ = T(0);
    return true;
  }

  void reset() {
    since_s_ = T(0);
    block_x_ = T(0);
    block_n_ = 0;
    blocks_ = 0;
  }

  T current_A_;
  std::uint8_t min_blocks_;  // layover.time_s in blocks (at least 3)
  T block_s_;
  T max_ratio_;
  std::uint16_t per_block_;  // samples a block
  T since_s_ = T(0);  // quiet time since the last sample (a tick only adds here)
  T block_x_ = T(0);  // the sum of this block's samples
  std::uint16_t block_n_ = 0;
  std::uint8_t blocks_ = 0;  // complete blocks in this quasi-rest
  T m_[3] = {T(0), T(0), T(0)};  // the last three block means of x, oldest first

  static constexpr std::uint16_t samples_per_block(double block_s, double cycle_s) {
    const double n = cycle_s > 0.0 ? block_s / cycle_s + 0.5 : 1.0;
    return n < 1.0 ? 1 : n > 60000.0 ? 60000 : static_cast<std::uint16_t>(n);
  }
};

}  // namespace busrange::estimator
