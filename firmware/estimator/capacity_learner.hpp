// CapacityLearner: the pack's usable capacity from the charge counted between two OCV
// points (rests). At each anchor (the start of a rest, or a power-up OCV snap) with a
// previous one, capacity_measured = dQ / dSoC_ocv, if |dSoC| >= capacity.min_delta_soc;
// the estimate moves capacity.gain of the way to it, both bounded to [capacity.min,
// capacity.max] x nominal. Saved in the NV record with its open anchor. (The resistance
// and everything else learnt in service: issue 9, part 2.)
#pragma once

#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/integral.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

template <typename T>
class CapacityLearner {
 public:
  CapacityLearner(double nominal_As, const CapacityConfig& c)
      : nominal_As_(numerics::from_double<T>(nominal_As)),
        lo_(numerics::from_double<T>(c.min * nominal_As)),
        hi_(numerics::from_double<T>(c.max * nominal_As)),
        gain_(numerics::from_double<T>(c.gain)),
        min_delta_soc_(numerics::from_double<T>(c.min_delta_soc)),
        capacity_As_(nominal_As_) {}

  // From the NV record: the capacity (clamped to its bounds) and the open measurement.
  void restore(T capacity_As, std::int64_t charge_since_anchor_uAs, T anchor_soc) {
    capacity_As_ = numerics::clamp(capacity_As, lo_, hi_);
    charge_.reset();
    charge_.add_counts(charge_since_anchor_uAs);
    anchor_soc_ = anchor_soc;
  }

  // The counted current (discharge > 0), every tick once the SoC is known.
  void add_charge(T current_A, T dt) { charge_.add(current_A, dt); }

  // An OCV point. Returns true if the capacity changed (the SoC counters follow it).
  bool at_anchor(T soc_ocv) {
    bool changed = false;
    if (anchor_soc_ >= T(0)) {
      const T dsoc = anchor_soc_ - soc_ocv;  // > 0 after a discharge
      const T dq_As = static_cast<T>(charge_.counts()) * charge_.unit();
      if (numerics::abs(dsoc) >= min_delta_soc_) {
        const T measured = numerics::clamp(dq_As / dsoc, lo_, hi_);
        capacity_As_ = numerics::clamp(capacity_As_ + gain_ * (measured - capacity_As_), lo_, hi_);
        changed = true;
      }
    }
    anchor_soc_ = soc_ocv;
    charge_.reset();
    return changed;
  }

  T capacity_As() const { return capacity_As_; }
  T soh() const { return capacity_As_ / nominal_As_; }
  std::int64_t charge_since_anchor_counts() const { return charge_.counts(); }
  T anchor_soc() const { return anchor_soc_; }

 private:
  T nominal_As_;
  T lo_;
  T hi_;
  T gain_;
  T min_delta_soc_;
  T capacity_As_;
  Integral<T> charge_{numerics::CoulombCounter<T>::kUnit_As};  // since the anchor
  T anchor_soc_ = T(-1);                                       // < 0: none yet
};

}  // namespace busrange::estimator
