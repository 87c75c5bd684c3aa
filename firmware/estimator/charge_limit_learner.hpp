// ChargeLimitLearner: the SoC below which the BMS charge limit stops cutting regen (the knee of
// its taper), learnt per pack-temperature band from BMS_Limits against the SoC, in place of the
// configured regen_clip.free_soc (now the prior).
//
// The limit a BMS sends is its table at the pack's SoC and temperature: full (its plateau) up to
// the knee, tapering above (CC-CV charging), all of it lower when the pack is cold. The learner
// keeps, per temperature band and SoC bin of 0.025, the lowest limit of the bin's latest visit
// (the limit at the bin's top: a taper is cut there). The knee is where the limit starts to
// fall: the first bin, going up, more than 10 % below the bin two under it, with a flat span
// under that. Bins 0.05 apart are 30-60 min apart, so the pack's temperature (the BMS's
// derating, 2 %/K on a cold pack) moves the limit a few %, while a taper falls 12-60 %. Not
// bracketed yet, the evidence bounds the prior: full up to the top of the highest flat span,
// falling above the lowest fall. A depot charge with the ECU awake
// sweeps the whole taper, so by the morning the knee is known; the NV record keeps it (one byte)
// for a power-up.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/estimator/units.hpp"
#include "firmware/numerics/count_scale.hpp"
#include "firmware/numerics/scalar.hpp"

namespace busrange::estimator {

inline constexpr std::size_t kLimitSocBins = 40;  // SoC bins of 0.025
inline constexpr std::size_t kLimitTempBands = 4; // pack temperature: < 5, 5-15, 15-25, >= 25 degC

template <typename T>
class ChargeLimitLearner {
  using U = EstimatorUnits<T>;
  // A bin's 0.1 A count as T in the learner's unit: 0.1 A for a float (the count itself), the
  // tick's hA for Fixed (60,000 counts of 6,000 A would not fit as they are).
  static constexpr double kBinUnit = std::is_floating_point_v<T> ? 1.0 : 0.1 / U::kCurrent_A;
  static constexpr numerics::CountScale<T> kBin{kBinUnit};
  static constexpr numerics::CountScale<T> kToBin{0.1 / U::kCurrent_A};  // a limit in T's current unit -> 0.1 A

 public:
  // Flat: a bin at least 90 % of the one two under it (0.05 of SoC: a taper falls 12-60 % in
  // that, the pack's warming or cooling a few % in the 30-60 min between them).
  static constexpr T kFlat = T(0.90f);

  // prior_free_soc: regen_clip.free_soc; rated_A: the pack's rated charge current (the vehicle
  // file's max_charge_current_A), the plateau a taper is followed back to before one is seen.
  constexpr ChargeLimitLearner(double prior_free_soc, double rated_A)
      : prior_(numerics::from_double<T>(prior_free_soc)), rated_dA_(numerics::from_double<T>(rated_A * 10.0 * kBinUnit)) {}

  // One BMS_Limits value (fresh) at the SoC and pack temperature it was sent at.
  void sample(T soc, T temp_C, T limit_A) {
    if (!(soc >= T(0) && soc <= T(1)) || !(limit_A >= T(0) && limit_A < literal<T>(6000.0f, U::kCurrent_A)) ||
        !(temp_C > T(-60) && temp_C < T(100))) {
      return;
    }
    const std::size_t band = band_of(temp_C);
    const std::size_t bin = bin_of(soc);
    // In 0.1 A: the bins are 320 B, not 640.
    const auto value = static_cast<std::uint16_t>(kToBin.counts(limit_A) + 1);
    std::uint16_t& cell = limit_[band][bin];
    // A new visit of the bin starts its minimum again: only the latest visit counts.
    cell = band != band_ || bin != bin_ || cell == 0 ? value : (value < cell ? value : cell);
    band_ = band;
    bin_ = bin;
    knees_[band] = knee_of(band);  // here, once a sample, not in each range prediction
  }

  // The SoC below which regen is free at this pack temperature: the band's knee; if this band
  // has none, the nearest band's (a BMS's knee moves little with temperature, its plateau
  // does), else the stored one; else, within this band's bounds, its traced taper or the prior.
  T free_soc(T temp_C) const {
    const std::size_t band = band_of(temp_C);
    for (std::size_t d = 0; d < kLimitTempBands; ++d) {
      if (band + d < kLimitTempBands && knee_known(band + d)) return knees_[band + d].knee;
      if (d <= band && knee_known(band - d)) return knees_[band - d].knee;
    }
    if (restored_ > T(0)) return restored_;
    const Knee& k = knees_[band];
    // A taper seen but no plateau under it: the taper followed back to the rated current.
    return bounded(k, k.traced > T(0) ? k.traced : prior_);
  }
  bool knee_known(std::size_t band) const { return knees_[band].knee > T(0); }

  // For the NV record: the knee of the warmest band that knows one (the BMS's full table), in
  // 1/250 of SoC (0: none), else the stored one, else the warmest traced taper; and back.
  std::uint8_t stored_knee() const {
    for (std::size_t b = kLimitTempBands; b-- > 0;) {
      if (knee_known(b)) return to_250(knees_[b].knee);
    }
    if (restored_ > T(0)) return to_250(restored_);
    for (std::size_t b = kLimitTempBands; b-- > 0;) {  // no knee anywhere: a traced taper
      if (knees_[b].traced > T(0)) return to_250(bounded(knees_[b], knees_[b].traced));
    }
    return 0;
  }
  void restore_knee(std::uint8_t knee_250) {
    restored_ = knee_250 > 0 && knee_250 <= 250 ? numerics::from_int<T>(knee_250) * T(0.004f) : T(0);
  }

 private:
  struct Knee {
    T knee = T(0);        // 0: not bracketed
    T full_to = T(0);     // the limit is full at least up to here
    T falls_from = T(1);  // and falls somewhere below here
    T traced = T(0);      // the lowest fall traced back to the rated current (0: none)
  };

  // A knee guess held between where the band's limit was seen full and where it falls.
  static constexpr T bounded(const Knee& k, T soc) {
    return numerics::clamp(soc, k.full_to, numerics::max(k.falls_from, k.full_to));
  }

  static constexpr std::size_t band_of(T temp_C) {
    return temp_C < T(5) ? 0 : temp_C < T(15) ? 1 : temp_C < T(25) ? 2 : 3;
  }
  static constexpr std::size_t bin_of(T soc) {
    const std::int32_t i = numerics::to_int32(soc * T(40));  // soc in [0, 1]: the floor
    return i >= static_cast<std::int32_t>(kLimitSocBins) ? kLimitSocBins - 1 : static_cast<std::size_t>(i);
  }
  static constexpr T edge(std::size_t bin) { return numerics::from_int<T>(static_cast<std::int32_t>(bin)) * T(0.025f); }
  static std::uint8_t to_250(T soc) { return static_cast<std::uint8_t>(numerics::to_int32(soc * T(250) + T(0.5f))); }
  static constexpr T bin_value(std::uint16_t count) { return kBin.value_cast(count); }

  // Bin i against bin i - 2 (both seen): within kFlat of it.
  static bool flat(const std::array<std::uint16_t, kLimitSocBins>& b, std::size_t i) {
    return bin_value(b[i]) >= kFlat * bin_value(b[i - 2]);
  }
  // Where the fall seen at bin i begins: the taper through bins i and i + 1 (a line: the bins'
  // values are the limit at their tops) back to the plateau; within bins i - 1 .. i + 1.
  static T fall_start(const std::array<std::uint16_t, kLimitSocBins>& b, std::size_t i, T plateau) {
    const auto v = [&b](std::size_t j) { return bin_value(b[j]); };
    T start = edge(i);
    if (i + 1 < kLimitSocBins && b[i + 1] != 0 && b[i + 1] < b[i]) {
      const T per_soc = (v(i) - v(i + 1)) * T(40);  // the fall per unit SoC
      start = edge(i + 1) - (plateau - v(i)) / per_soc;
    }
    return numerics::clamp(start, edge(i - 1), edge(i + 1));
  }
  // Going up: the first fall over two bins with a flat span under it; the bounds from the rest.
  Knee knee_of(std::size_t band) const {
    const auto& b = limit_[band];
    Knee k;
    for (std::size_t i = 2; i < kLimitSocBins; ++i) {
      if (b[i] == 0 || b[i - 2] == 0) continue;
      if (flat(b, i)) {
        k.full_to = numerics::max(k.full_to, edge(i + 1));
      } else {
        k.falls_from = numerics::min(k.falls_from, edge(i + 1));
        if (k.knee == T(0) && i >= 3 && b[i - 1] != 0 && b[i - 3] != 0 && flat(b, i - 1)) {
          const T plateau = numerics::max(bin_value(b[i - 2]), bin_value(b[i - 3]));
          k.knee = fall_start(b, i, plateau);
        }
        if (k.traced == T(0)) {  // the lowest fall: bins i - 2 and i on the taper's line
          const T lo = bin_value(b[i - 2]);
          const T hi = bin_value(b[i]);
          const T per_soc = (lo - hi) * T(20);
          // At most 0.25 below the fall (a taper spans 0.05-0.25 of SoC): a shallow line from
          // a cold pack's drift would run far.
          k.traced = numerics::max(edge(i + 1) - (rated_dA_ - hi) / per_soc, edge(i + 1) - T(0.25f));
        }
      }
    }
    return k;
  }

  T prior_;
  T rated_dA_;         // in kBinUnit (the bins' 0.1 A for a float)
  T restored_ = T(0);  // the NV record's knee (0: none)
  std::array<std::array<std::uint16_t, kLimitSocBins>, kLimitTempBands> limit_{};  // 0.1 A + 1; 0: not seen
  std::array<Knee, kLimitTempBands> knees_{};
  std::size_t band_ = kLimitTempBands;  // the last sample's (none yet)
  std::size_t bin_ = kLimitSocBins;
};

}  // namespace busrange::estimator
