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
// estimator adds its OCV error (voltage, R0 I at the last block's current, temperature over
// the OCV slope) and hands it to the capacity learner as a partial-window point.
// Integrations and the OCV inverse run at the pack meter's rate (1 s); a tick only counts time.
#pragma once

#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

template <typename T>
struct LayoverPoint {
  bool valid = false;
  T offset = T(0);       // x_inf: OCV SoC - counted SoC (add the count now)
  T relax_sigma = T(0);  // the relaxation's share of its SoC error (1 sigma)
  T current_A = T(0);    // the last block's mean current (for R0 I in the OCV error)
};

template <typename T>
class LayoverOcv {
 public:
  constexpr explicit LayoverOcv(const LayoverConfig& c)
      : current_A_(numerics::from_double<T>(c.current_A)),
        time_s_(numerics::from_double<T>(c.time_s)),
        block_s_(numerics::from_double<T>(c.block_s)),
        max_ratio_(numerics::from_double<T>(c.max_ratio)) {}

  // Each tick: is the pack quiet (|I| below layover.current_A with a measured current, the
  // SoC known, not on the charger, inside the OCV table's temperatures)? `broken`: something
  // says it is not (a current above, the charger, the temperature). Neither (a current from
  // the model only, in a sensor gap): time goes on, nothing is sampled. Returns the point of
  // a quasi-rest that has just ended, if it lasted layover.time_s.
  LayoverPoint<T> update(bool broken, T dt) {
    if (broken) return finish();
    quiet_s_ = numerics::min(quiet_s_ + dt, T(1.0e6f));
    block_t_ += dt;
    if (!(block_t_ < block_s_)) {
      if (block_n_ == 0) return reset_without_point();  // a block without a pack-meter sample
      const T n = static_cast<T>(block_n_);
      m_[0] = m_[1];
      m_[1] = m_[2];
      m_[2] = block_x_ / n;
      last_current_A_ = block_i_ / n;
      blocks_ = blocks_ < 255 ? static_cast<std::uint8_t>(blocks_ + 1) : blocks_;
      block_t_ = T(0);
      block_x_ = T(0);
      block_i_ = T(0);
      block_n_ = 0;
    }
    return LayoverPoint<T>{};
  }

  // The current is below layover.current_A: quiet (the estimator decides with update()).
  bool quiet_current(T current_A) const { return numerics::abs(current_A) < current_A_; }

  // A pack-meter sample while quiet: x (OCV SoC - counted SoC) and the current.
  void add_sample(T x, T current_A) {
    block_x_ += x;
    block_i_ += current_A;
    if (block_n_ < 60000) ++block_n_;
  }

  // The quasi-rest ends now (the key goes off): its point, if it lasted long enough.
  LayoverPoint<T> finish() {
    LayoverPoint<T> p;
    if (blocks_ >= 3 && !(quiet_s_ < time_s_)) {
      const T d1 = m_[1] - m_[0];
      const T d2 = m_[2] - m_[1];
      T extra = T(0);
      if (d1 * d2 > T(0) && numerics::abs(d2) <= max_ratio_ * numerics::abs(d1)) {
        const T r = d2 / d1;
        extra = d2 * r / (T(1) - r);
      }
      p.valid = true;
      p.offset = m_[2] + extra;
      p.relax_sigma = extra != T(0) ? numerics::abs(extra) : numerics::abs(d2);
      p.current_A = last_current_A_;
    }
    reset_without_point();
    return p;
  }

  T quiet_s() const { return quiet_s_; }
  std::uint8_t blocks() const { return blocks_; }

 private:
  LayoverPoint<T> reset_without_point() {
    quiet_s_ = T(0);
    block_t_ = T(0);
    block_x_ = T(0);
    block_i_ = T(0);
    block_n_ = 0;
    blocks_ = 0;
    return LayoverPoint<T>{};
  }

  T current_A_;
  T time_s_;
  T block_s_;
  T max_ratio_;
  T quiet_s_ = T(0);
  T block_t_ = T(0);
  T block_x_ = T(0);  // sums of this block's samples
  T block_i_ = T(0);
  std::uint16_t block_n_ = 0;
  std::uint8_t blocks_ = 0;  // complete blocks in this quasi-rest
  T m_[3] = {T(0), T(0), T(0)};  // the last three block means of x, oldest first
  T last_current_A_ = T(0);
};

}  // namespace busrange::estimator
