// ServiceMemory: what this bus consumed per metre in each SoC band on the days before,
// learnt in service and kept in the NV record; and what it consumes today, in the same bands.
//
// A band is 0.1 of SoC. Each tick's net battery energy and distance go into today's band of
// the SoC. At key-off (fold()), every band driven for at least service.min_band_m today
// takes today's rate weighted by its distance against what it has learnt, whose weight (km)
// is first multiplied by (1 - service.learn_rate): a day's 20 km outweigh a partial band's
// 5 km, and old days fade. Today starts again. The bands carry the route, the load, the
// weather and how the BMS clipped regen near full (the top band) as they were: on the next
// day the range is the learnt bands' energy from the SoC down to the reserve, scaled by
// today / learnt over the bands driven so far (a heavier or colder day). A band never
// driven takes the distance-weighted mean of the learnt bands below the top one (the top
// band's clipped regen is its own), or the top band's if it is the only one.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/estimator/config.hpp"
#include "firmware/estimator/pack_energy.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/numerics/count_scale.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

inline constexpr std::size_t kSocBands = 10;

// The learnt part, as the NV record keeps it: J/m per band (0: never learnt) and the weight
// of what it rests on (km, at most 255).
struct LearntConsumption {
  std::array<std::uint16_t, kSocBands> J_m{};
  std::array<std::uint8_t, kSocBands> km{};
};

template <typename T>
class ServiceMemory {
  using U = EstimatorUnits<T>;
  // The record's km weights as T: x 1/64 for Fixed (a sum over nine bands of 10 kJ/m x 255 km
  // would not fit; the weights only ever meet as ratios), as they are for a float.
  static constexpr float kWeight = std::is_floating_point_v<T> ? 1.0f : 1.0f / 64.0f;

 public:
  explicit constexpr ServiceMemory(const ServiceConfig& c)
      : min_band_um_(static_cast<std::int64_t>(c.min_band_m * 1e6)),
        learn_rate_(numerics::from_double<T>(c.learn_rate)),
        lo_J_m_(in_units<T>(c.min_J_m, U::kConsumption_J_m)),
        hi_J_m_(in_units<T>(c.max_J_m, U::kConsumption_J_m)) {}

  void restore(const LearntConsumption& l) {
    learnt_ = l;
    for (std::size_t b = 0; b < kSocBands; ++b) {
      if (learnt_.J_m[b] == 0) learnt_.km[b] = 0;
      if (learnt_.km[b] == 0) learnt_.J_m[b] = 0;
    }
    update_fill();
  }
  const LearntConsumption& learnt() const { return learnt_; }

  // One tick: its net battery energy (mJ) and distance (um) at this SoC.
  void add(T soc, std::int64_t energy_mJ, std::int64_t distance_um) {
    const std::size_t b = band_of(soc);
    today_mJ_[b] += energy_mJ;
    today_um_[b] += distance_um;
  }

  // Key-off: today's bands into the learnt ones (integer J/m; the ECU does this once a day).
  void fold() {
    for (std::size_t b = 0; b < kSocBands; ++b) {
      if (today_um_[b] >= min_band_um_ && today_um_[b] > 0) {
        const T rate = numerics::clamp(band_rate(today_mJ_[b], today_um_[b]), lo_J_m_, hi_J_m_);
        const T d_km = km_.value_cast(today_um_[b]) * T(kWeight);
        const T w_old = numerics::from_int<T>(learnt_.km[b]) * T(kWeight) * (T(1) - learn_rate_);
        const T next = (record_J_m(learnt_.J_m[b]) * w_old + rate * d_km) / (w_old + d_km);
        const std::int32_t j = kJm_.counts(next);
        learnt_.J_m[b] = static_cast<std::uint16_t>(j < 1 ? 1 : (j > 65535 ? 65535 : j));
        const T km = numerics::clamp((w_old + d_km) / T(kWeight) + T(0.5f), T(1), T(255));
        learnt_.km[b] = static_cast<std::uint8_t>(numerics::to_int32(km));
      }
      today_mJ_[b] = 0;
      today_um_[b] = 0;
    }
    update_fill();
  }

  bool have_learnt() const {
    for (std::uint16_t r : learnt_.J_m) {
      if (r != 0) return true;
    }
    return false;
  }

  // Today over the learnt days, in the bands driven today: sum(today's energy) / sum(learnt
  // rate x today's distance); 1 with nothing to compare. distance_m: what it rests on.
  struct Ratio {
    T ratio = T(1);
    T distance_m = T(0);
  };
  Ratio today_ratio() const {
    T e_J = T(0), expected_J = T(0), d_m = T(0);
    for (std::size_t b = 0; b < kSocBands; ++b) {
      if (today_um_[b] <= 0) continue;
      const T m = um_.value_cast(today_um_[b]);
      e_J += mJ_.value_cast(today_mJ_[b]);
      expected_J += learnt_J_m(b) * m;
      d_m += m;
    }
    Ratio r;
    if (expected_J > T(0) && e_J > T(0)) {
      r.ratio = e_J / expected_J;
      r.distance_m = d_m;
    }
    return r;
  }

  // range_m() at scale 1, computed again only when the SoC has moved by 1e-4 (0.02 km of a
  // 200 km range), the capacity or the learnt bands changed: ten bands of OCV trapezoids
  // are not worth a tick.
  T range_m_cached(T soc, const PackEnergy<T>& pack, T capacity_As) {
    if (!cache_valid_ || numerics::abs(soc - cache_soc_) > T(1e-4f) || capacity_As != cache_capacity_As_) {
      cache_range_m_ = range_m(soc, pack, capacity_As, T(1));
      cache_soc_ = soc;
      cache_capacity_As_ = capacity_As;
      cache_valid_ = true;
    }
    return cache_range_m_;
  }

  // The distance (m) the learnt bands give from `soc` down to the reserve, each band's
  // energy at its rate x scale.
  T range_m(T soc, const PackEnergy<T>& pack, T capacity_As, T scale) const {
    const T reserve = pack.reserve_soc();
    T range = T(0);
    for (std::size_t b = 0; b < kSocBands; ++b) {
      const T lo = numerics::max(numerics::from_int<T>(static_cast<std::int32_t>(b)) * T(0.1f), reserve);
      const T hi = numerics::min(numerics::from_int<T>(static_cast<std::int32_t>(b + 1)) * T(0.1f), soc);
      if (!(hi > lo)) continue;
      const T rate = numerics::max(learnt_J_m(b) * scale, lo_J_m_);
      range += pack.between_J(lo, hi, capacity_As) / rate;
    }
    return range;
  }

  // The band's learnt rate, else the fill (the mean below the top band); 0 if none.
  // In T's consumption unit (J/m; kJ/m for Fixed).
  T learnt_J_m(std::size_t b) const { return learnt_.J_m[b] != 0 ? record_J_m(learnt_.J_m[b]) : fill_J_m_; }

 private:
  // The rate of a band never driven: the distance-weighted mean of the learnt bands below
  // the top one, else the top band's.
  void update_fill() {
    T sum = T(0), w = T(0);
    for (std::size_t b = 0; b + 1 < kSocBands; ++b) {
      const T km = numerics::from_int<T>(learnt_.km[b]) * T(kWeight);
      sum += record_J_m(learnt_.J_m[b]) * km;
      w += km;
    }
    fill_J_m_ = w > T(0) ? sum / w : record_J_m(learnt_.J_m[kSocBands - 1]);
    cache_valid_ = false;
  }

  static std::size_t band_of(T soc) {
    const T s = numerics::clamp(soc, T(0), T(0.999f));
    return static_cast<std::size_t>(numerics::to_int32(s * T(10)));
  }
  // The record's J/m (an integer) in T's consumption unit.
  static constexpr T record_J_m(std::uint16_t J_m) { return kJm_.value_cast(J_m); }
  // A band's energy over its distance, J/m: the float code's own expression, or the two sums
  // in the trip's units (MJ / km = kJ/m) for Fixed.
  static T band_rate(std::int64_t mJ, std::int64_t um) {
    if constexpr (std::is_floating_point_v<T>) {
      return static_cast<T>(mJ) * T(1000) / static_cast<T>(um);
    } else {
      return mJ_.value(mJ) / um_.value(um);
    }
  }
  static constexpr numerics::CountScale<T> kJm_{1.0 / U::kConsumption_J_m};  // J/m
  static constexpr numerics::CountScale<T> km_ = numerics::CountScale<T>::of_literal(1e-9f, 1.0);  // um -> km (x kWeight)
  static constexpr numerics::CountScale<T> um_ = numerics::CountScale<T>::of_literal(1e-6f, U::kDistance_m);
  static constexpr numerics::CountScale<T> mJ_ = numerics::CountScale<T>::of_literal(1e-3f, U::kEnergy_J);

  std::int64_t min_band_um_;
  T learn_rate_;
  T lo_J_m_;
  T hi_J_m_;
  LearntConsumption learnt_{};
  T fill_J_m_ = T(0);
  bool cache_valid_ = false;
  T cache_soc_ = T(0);
  T cache_capacity_As_ = T(0);
  T cache_range_m_ = T(0);
  std::array<std::int64_t, kSocBands> today_mJ_{};
  std::array<std::int64_t, kSocBands> today_um_{};
};

}  // namespace busrange::estimator
