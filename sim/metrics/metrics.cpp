#include "sim/metrics/metrics.hpp"

#include <cmath>

namespace busrange::sim::metrics {

Metric Metric::of(double v) {
  if (!std::isfinite(v)) return absent("not finite (an input is NaN or infinite)");
  return Metric{true, v, ""};
}

namespace {

// Each sample's hold time: to the next sample; the last repeats the interval before it.
// Returns why there are none (fewer than 2 samples, time not increasing), or nullptr.
const char* hold_times(const std::vector<RunSample>& run, std::vector<double>& dt_s) {
  dt_s.clear();
  if (run.size() < 2) return "fewer than 2 samples (no time step)";
  for (std::size_t i = 0; i + 1 < run.size(); ++i) {
    const double dt = run[i + 1].time_s - run[i].time_s;
    if (!(dt > 0.0) || !std::isfinite(dt)) return "time_s does not strictly increase";
    dt_s.push_back(dt);
  }
  dt_s.push_back(dt_s.back());
  return nullptr;
}

bool in_set(const RunSample& s, CurrentSet set) {
  switch (set) {
    case CurrentSet::kMeasuredNegative: return s.battery_current_A < 0.0;
    case CurrentSet::kMeasuredPositive: return s.battery_current_A > 0.0;
    case CurrentSet::kBothNegative: return s.battery_current_A < 0.0 && s.predicted_current_A < 0.0;
  }
  return false;
}

// kWh, per km and per mile; per distance absent with the distance's reason.
EnergyFlow flow(double joules, const Metric& distance_km) {
  EnergyFlow f;
  f.kWh = Metric::of(joules / kJ_per_kWh);
  f.kWh_per_km = f.kWh_per_mi = Metric::absent(f.kWh.available ? distance_km.reason : f.kWh.reason);
  if (f.kWh.available && distance_km.available) {
    f.kWh_per_km = Metric::of(f.kWh.value / distance_km.value);
    f.kWh_per_mi = Metric::of(f.kWh.value / (distance_km.value * 1000.0 / kM_per_mi));
  }
  return f;
}

Metric difference(const Metric& a, const Metric& b) {
  if (!a.available) return a;
  if (!b.available) return b;
  return Metric::of(a.value - b.value);
}

EnergyComparison compare(double measured_J, double predicted_J, const Metric& distance_km) {
  EnergyComparison c;
  c.measured = flow(measured_J, distance_km);
  c.predicted = flow(predicted_J, distance_km);
  c.error.kWh = difference(c.measured.kWh, c.predicted.kWh);
  c.error.kWh_per_km = difference(c.measured.kWh_per_km, c.predicted.kWh_per_km);
  c.error.kWh_per_mi = difference(c.measured.kWh_per_mi, c.predicted.kWh_per_mi);
  if (!c.error.kWh.available) {
    c.error_pct = c.error.kWh;
  } else if (c.measured.kWh.value == 0.0) {
    c.error_pct = Metric::absent("measured energy is 0 (no relative error)");
  } else {
    c.error_pct = Metric::of(100.0 * c.error.kWh.value / c.measured.kWh.value);
  }
  return c;
}

}  // namespace

ErrorStats current_error(const std::vector<RunSample>& run, CurrentSet set) {
  ErrorStats st;
  double sum = 0.0;
  for (const RunSample& s : run) {
    if (!in_set(s, set)) continue;
    ++st.ticks;
    sum += s.battery_current_A - s.predicted_current_A;
  }
  if (st.ticks == 0) {
    st.mean_A = st.std_A = st.cae_As = Metric::absent("no ticks in the set");
    return st;
  }
  const double n = static_cast<double>(st.ticks);
  const double mean = sum / n;
  std::vector<double> dt_s;
  const char* no_time = hold_times(run, dt_s);
  double squares = 0.0, cae = 0.0;
  for (std::size_t i = 0; i < run.size(); ++i) {
    if (!in_set(run[i], set)) continue;
    const double e = run[i].battery_current_A - run[i].predicted_current_A;
    squares += (e - mean) * (e - mean);
    if (!no_time) cae += std::fabs(e) * dt_s[i];
  }
  st.mean_A = Metric::of(mean);
  st.std_A = Metric::of(std::sqrt(squares / n));  // population: the run is the whole set
  st.cae_As = no_time ? Metric::absent(no_time) : Metric::of(cae);
  return st;
}

bool beats(const ErrorStats& a, const ErrorStats& b) {
  return a.mean_A.available && b.mean_A.available && std::fabs(a.mean_A.value) < std::fabs(b.mean_A.value);
}

EnergyReport energy(const std::vector<RunSample>& run) {
  EnergyReport r;
  std::vector<double> dt_s;
  if (const char* no_time = hold_times(run, dt_s)) {
    const Metric none = Metric::absent(no_time);
    const EnergyFlow none_flow{none, none, none};
    r.distance_km = none;
    r.consumed = r.regenerated = EnergyComparison{none_flow, none_flow, none_flow, none};
    r.motor_consumed = r.motor_regenerated = none_flow;
    return r;
  }
  double distance_m = 0.0;
  double consumed_J = 0.0, regenerated_J = 0.0, predicted_consumed_J = 0.0, predicted_regenerated_J = 0.0;
  double motor_consumed_J = 0.0, motor_regenerated_J = 0.0;
  for (std::size_t i = 0; i < run.size(); ++i) {
    const RunSample& s = run[i];
    const double dt = dt_s[i];
    distance_m += s.speed_m_s * dt;
    const double p = s.battery_voltage_V * s.battery_current_A;
    const double p_pred = s.predicted_voltage_V.value_or(s.battery_voltage_V) * s.predicted_current_A;
    const double p_motor = s.motor_voltage_V * s.motor_current_A;
    // Positive and negative parts per tick: a tick of regen never cancels a tick of traction.
    consumed_J += std::fmax(p, 0.0) * dt;
    regenerated_J += std::fmax(-p, 0.0) * dt;
    predicted_consumed_J += std::fmax(p_pred, 0.0) * dt;
    predicted_regenerated_J += std::fmax(-p_pred, 0.0) * dt;
    motor_consumed_J += std::fmax(p_motor, 0.0) * dt;
    motor_regenerated_J += std::fmax(-p_motor, 0.0) * dt;
  }
  r.distance_km = Metric::of(distance_m / 1000.0);
  if (r.distance_km.available && !(r.distance_km.value > 0.0)) {
    r.distance_km = Metric::absent("zero distance (no energy per distance)");
  }
  r.consumed = compare(consumed_J, predicted_consumed_J, r.distance_km);
  r.regenerated = compare(regenerated_J, predicted_regenerated_J, r.distance_km);
  r.motor_consumed = flow(motor_consumed_J, r.distance_km);
  r.motor_regenerated = flow(motor_regenerated_J, r.distance_km);
  return r;
}

SocError terminal_soc_error(const std::vector<RunSample>& run, const CoulombReference& coulomb) {
  SocError e;
  if (run.empty()) {
    e.reference_soc = e.predicted_soc = e.error_pp = e.relative_pct = Metric::absent("no samples");
    return e;
  }
  std::size_t with_truth = 0;
  for (const RunSample& s : run) with_truth += s.true_soc.has_value() ? 1 : 0;
  e.predicted_soc = Metric::of(run.back().predicted_soc);
  if (with_truth == run.size()) {
    e.from_truth = true;
    e.reference_soc = Metric::of(*run.back().true_soc);
  } else if (with_truth > 0) {
    // Half a truth is a broken input, not a reason to count charge instead.
    e.reference_soc = Metric::absent("true_soc on some samples only");
  } else if (!(coulomb.capacity_As > 0.0)) {
    e.reference_soc = Metric::absent("no truth and no capacity for a Coulomb reference");
  } else {
    std::vector<double> dt_s;
    if (const char* no_time = hold_times(run, dt_s)) {
      e.reference_soc = Metric::absent(no_time);
    } else {
      double charge_As = 0.0;
      for (std::size_t i = 0; i < run.size(); ++i) charge_As += run[i].battery_current_A * dt_s[i];
      e.reference_soc = Metric::of(coulomb.initial_soc - charge_As / coulomb.capacity_As);
    }
  }
  const Metric error = difference(e.reference_soc, e.predicted_soc);
  if (!error.available) {
    e.error_pp = e.relative_pct = error;
  } else {
    e.error_pp = Metric::of(100.0 * error.value);
    e.relative_pct = e.reference_soc.value == 0.0 ? Metric::absent("terminal reference SoC is 0")
                                                  : Metric::of(100.0 * error.value / e.reference_soc.value);
  }
  return e;
}

RangeError range_error(const std::vector<RangeSample>& samples, double true_total_range_km, double from) {
  RangeError r;
  const auto all_absent = [&r](const char* why) {
    r.max_abs_error_pct = r.at_distance_km = r.mean_error_pct = r.band_coverage_pct = Metric::absent(why);
    return r;
  };
  if (!(true_total_range_km > 0.0) || !std::isfinite(true_total_range_km)) {
    return all_absent("true total range is not positive");
  }
  const double from_km = from >= 0.0 ? from : kRangeErrorFrom * true_total_range_km;
  double worst_km = 0.0, worst_at_km = 0.0, sum_km = 0.0;
  std::size_t inside = 0;
  bool band = true;
  for (const RangeSample& s : samples) {
    if (!(s.distance_km >= from_km)) continue;
    const double e_km = s.true_remaining_km - s.predicted_range_km;
    if (!std::isfinite(e_km)) return all_absent("not finite (an input is NaN or infinite)");
    if (r.points == 0 || std::fabs(e_km) > worst_km) {
      worst_km = std::fabs(e_km);
      worst_at_km = s.distance_km;
    }
    sum_km += e_km;
    band = band && std::isfinite(s.low_km) && std::isfinite(s.high_km);
    if (s.low_km <= s.true_remaining_km && s.true_remaining_km <= s.high_km) ++inside;
    ++r.points;
  }
  if (r.points == 0) return all_absent("no samples from 10 % of the distance on");
  const double n = static_cast<double>(r.points);
  r.max_abs_error_pct = Metric::of(100.0 * worst_km / true_total_range_km);
  r.at_distance_km = Metric::of(worst_at_km);
  r.mean_error_pct = Metric::of(100.0 * sum_km / n / true_total_range_km);
  r.band_coverage_pct = band ? Metric::of(100.0 * static_cast<double>(inside) / n) : Metric::absent("no band given");
  return r;
}

RouteEndSocError route_end_soc_error(const std::vector<RouteSample>& samples, double true_end_soc) {
  RouteEndSocError r;
  const auto all_absent = [&r](const char* why) {
    r.max_abs_error_pp = r.at_progress = r.mean_error_pp = Metric::absent(why);
    return r;
  };
  if (!std::isfinite(true_end_soc)) return all_absent("no true SoC at the route's end");
  double worst = 0.0, worst_at = 0.0, sum = 0.0;
  for (const RouteSample& s : samples) {
    if (!(s.progress >= kRangeErrorFrom)) continue;
    const double e = 100.0 * (true_end_soc - s.predicted_end_soc);
    if (!std::isfinite(e)) return all_absent("not finite (an input is NaN or infinite)");
    if (r.points == 0 || std::fabs(e) > worst) {
      worst = std::fabs(e);
      worst_at = s.progress;
    }
    sum += e;
    ++r.points;
  }
  if (r.points == 0) return all_absent("no route prediction from 10 % of the route on");
  r.max_abs_error_pp = Metric::of(worst);
  r.at_progress = Metric::of(worst_at);
  r.mean_error_pp = Metric::of(sum / static_cast<double>(r.points));
  return r;
}

}  // namespace busrange::sim::metrics
