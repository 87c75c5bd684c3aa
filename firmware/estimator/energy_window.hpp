// EnergyWindow: energy and its parts over the last window.length_m of distance, as a ring
// of kWindowSegments fixed-distance segments (integer counts: a float sum over a day of
// 10 ms steps would lose most of each step). A tick's amounts are added to the segment
// being filled and to the running sum; when the segment is full, the oldest one leaves the
// sum. Segment's += and -= share the one list of its fields (Segment::each).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/estimator/config.hpp"

namespace busrange::estimator {

inline constexpr std::size_t kWindowSegments = 50;

// Amounts over a stretch of road (a tick, a segment, the window), in integer units.
struct Segment {
  std::int64_t distance_um = 0;
  std::int64_t energy_mJ = 0;             // battery V x I (net)
  std::int64_t model_energy_mJ = 0;       // the model's battery energy
  std::int64_t regen_mJ = 0;              // measured regen (battery side), with a BMS limit known
  std::int64_t model_regen_limit_mJ = 0;  // model regen at full efficiency, clipped at the BMS limit
  std::int64_t model_regen_free_mJ = 0;   // same, clipped at the vehicle's max charge current
  std::int64_t heater_mJ = 0;             // battery heater (taken as on) x dt
  std::int64_t aux_mJ = 0;                // aux inverter current x voltage x dt (time energy)
  std::int64_t time_ms = 0;

  constexpr Segment& operator+=(const Segment& d) { return each(d, [](std::int64_t& x, std::int64_t y) { x += y; }); }
  constexpr Segment& operator-=(const Segment& d) { return each(d, [](std::int64_t& x, std::int64_t y) { x -= y; }); }

 private:
  // The one list of the fields: op(this field, d's field) for each.
  template <typename Op>
  constexpr Segment& each(const Segment& d, Op op) {
    op(distance_um, d.distance_um);
    op(energy_mJ, d.energy_mJ);
    op(model_energy_mJ, d.model_energy_mJ);
    op(regen_mJ, d.regen_mJ);
    op(model_regen_limit_mJ, d.model_regen_limit_mJ);
    op(model_regen_free_mJ, d.model_regen_free_mJ);
    op(heater_mJ, d.heater_mJ);
    op(aux_mJ, d.aux_mJ);
    op(time_ms, d.time_ms);
    return *this;
  }
};

class EnergyWindow {
 public:
  explicit constexpr EnergyWindow(const WindowConfig& c)
      : segment_um_(static_cast<std::int64_t>(c.length_m / static_cast<double>(kWindowSegments - 1) * 1e6)) {}

  // One tick's amounts.
  void add(const Segment& d) {
    Segment& s = ring_[head_];
    s += d;
    sum_ += d;
    if (s.distance_um < segment_um_) return;
    // Close the segment; the oldest one leaves the window.
    head_ = (head_ + 1) % kWindowSegments;
    sum_ -= ring_[head_];
    ring_[head_] = Segment{};
  }

  // Over the whole ring: the last (kWindowSegments - 1) full segments and the open one.
  const Segment& sum() const { return sum_; }

  // The newest stretch of at least min_um: the open segment and as many of the newest full
  // ones as it takes (all of the ring if it holds less). For the route look-ahead's road behind.
  Segment tail(std::int64_t min_um) const {
    Segment t = ring_[head_];
    for (std::size_t k = 1; k < kWindowSegments && t.distance_um < min_um; ++k) {
      t += ring_[(head_ + kWindowSegments - k) % kWindowSegments];
    }
    return t;
  }

 private:
  std::int64_t segment_um_;
  std::array<Segment, kWindowSegments> ring_{};
  std::size_t head_ = 0;  // the segment being filled
  Segment sum_{};
};

}  // namespace busrange::estimator
