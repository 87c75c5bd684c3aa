// The thesis's metrics (Tables 5-10), defined once: current error statistics, energy per
// distance, terminal SoC error, range error. docs/metrics.md gives each definition.
//
// Conventions, everywhere:
// - error = measured - predicted (reference - predicted for SoC, true - predicted for range).
//   Battery current is positive in discharge, so a negative current error in regen means the
//   model under-predicts regen (the thesis's PBM -40 A, Table 6).
// - Time: each sample holds for the time to the next sample (zero-order hold, as the 10 ms
//   tick); the last sample holds for the interval before it. Time must strictly increase.
// - A metric without data (no ticks in its set, no truth, zero distance, a non-finite input)
//   is absent with a reason; an available metric is always finite. A tick whose measured
//   current is NaN is in no current set (every comparison with NaN is false).
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace busrange::sim::metrics {

inline constexpr double kJ_per_kWh = 3.6e6;
inline constexpr double kM_per_mi = 1609.344;
// Range error counts from 10 % of the true total range on (a range run ends empty, so that is
// 10 % of its distance): before it, the estimate still rests on its initial guesses.
inline constexpr double kRangeErrorFrom = 0.10;

// A value, or why there is none. value is 0 when absent; read it only when available.
struct Metric {
  bool available = false;
  double value = 0.0;
  const char* reason = "not computed";  // a string literal; "" when available

  static Metric of(double v);  // absent ("not finite ...") if v is NaN or infinite
  static Metric absent(const char* why) { return Metric{false, 0.0, why}; }
};

// One 10 ms tick of a run. Currents positive in discharge.
struct RunSample {
  double time_s = 0.0;
  double speed_m_s = 0.0;
  double battery_current_A = 0.0;             // measured
  double predicted_current_A = 0.0;
  double battery_voltage_V = 0.0;             // measured
  std::optional<double> predicted_voltage_V;  // none: the predicted power uses the measured voltage
  double motor_current_A = 0.0;               // measured, at the motor inverter
  double motor_voltage_V = 0.0;
  double predicted_soc = 0.0;                 // the model's, at the end of this tick
  std::optional<double> true_soc;             // the plant's truth at the end of this tick, where one exists
};

// ---- current error (Table 6; the filtered view: Figures 23-24) -----------------------------
enum class CurrentSet {
  kMeasuredNegative,  // regen: measured < 0
  kMeasuredPositive,  // traction: measured > 0 (the network must leave it unchanged)
  kBothNegative,      // the filtered view: measured < 0 and predicted < 0
};

struct ErrorStats {
  std::size_t ticks = 0;  // ticks in the set
  Metric mean_A;          // mean of measured - predicted
  Metric std_A;           // population standard deviation (divides by ticks)
  Metric cae_As;          // cumulative absolute error: sum |error| dt
};

ErrorStats current_error(const std::vector<RunSample>& run, CurrentSet set);

// a beats b: a smaller |mean|. False unless both means are available.
bool beats(const ErrorStats& a, const ErrorStats& b);

// ---- energy per distance (Table 7: kWh/mi) -------------------------------------------------
// Consumed = integral of the positive part of V I, regenerated = of the negative part,
// reported positive. Distance = integral of speed.
struct EnergyFlow {
  Metric kWh;
  Metric kWh_per_km;
  Metric kWh_per_mi;
};

struct EnergyComparison {
  EnergyFlow measured, predicted;
  EnergyFlow error;  // measured - predicted
  Metric error_pct;  // 100 error / measured
};

struct EnergyReport {
  Metric distance_km;
  EnergyComparison consumed, regenerated;        // at the battery terminals
  EnergyFlow motor_consumed, motor_regenerated;  // at the motor inverter, measured only
};

EnergyReport energy(const std::vector<RunSample>& run);

// ---- terminal SoC --------------------------------------------------------------------------
// The reference is the truth when every sample has one; else the Coulomb SoC of the measured
// battery current from coulomb.initial_soc. The caller starts every model's SoC at the
// reference's initial SoC (the truth's, or coulomb.initial_soc).
struct CoulombReference {
  double initial_soc = 0.0;  // SoC before the first sample
  double capacity_As = 0.0;  // usable capacity; <= 0: none (no Coulomb reference)
};

struct SocError {
  bool from_truth = false;
  Metric reference_soc;  // at the end of the run
  Metric predicted_soc;  // the last sample's
  Metric error_pp;       // 100 (reference - predicted), percentage points
  Metric relative_pct;   // 100 (reference - predicted) / reference
};

SocError terminal_soc_error(const std::vector<RunSample>& run, const CoulombReference& coulomb);

// ---- range error ---------------------------------------------------------------------------
// Range runs only; the axis is distance.
struct RangeSample {
  double distance_km = 0.0;
  double predicted_range_km = 0.0;
  double true_remaining_km = 0.0;
  // The stated band (NaN: none; then the coverage is absent).
  double low_km = std::numeric_limits<double>::quiet_NaN();
  double high_km = std::numeric_limits<double>::quiet_NaN();
};

struct RangeError {
  Metric max_abs_error_pct;  // max |true - predicted| / true total range, from kRangeErrorFrom on
  Metric at_distance_km;     // where it was (the first such sample)
  Metric mean_error_pct;     // mean of (true - predicted) / total over the same samples (signed)
  Metric band_coverage_pct;  // share of those samples with low <= true <= high
  std::size_t points = 0;    // samples from kRangeErrorFrom on
};

// Scored from `from_km` of distance on; < 0: kRangeErrorFrom of the true total range (a range
// run, which ends empty). A trip that ends with charge left is scored from 10 % of its distance.
RangeError range_error(const std::vector<RangeSample>& samples, double true_total_range_km, double from_km = -1.0);

// ---- route completion ------------------------------------------------------------------------
// The predicted SoC at the route's end, over the block, against the true SoC there. The axis
// is the share of the route driven (0 at its start, 1 at its end); scored from kRangeErrorFrom
// on, as the range.
struct RouteSample {
  double progress = 0.0;           // distance driven / route distance
  double predicted_end_soc = 0.0;  // 0..1
};

struct RouteEndSocError {
  Metric max_abs_error_pp;  // max 100 |true - predicted|, from kRangeErrorFrom of the route on
  Metric at_progress;       // where it was (the first such sample)
  Metric mean_error_pp;     // mean of 100 (true - predicted) (signed)
  std::size_t points = 0;
};

RouteEndSocError route_end_soc_error(const std::vector<RouteSample>& samples, double true_end_soc);

}  // namespace busrange::sim::metrics
