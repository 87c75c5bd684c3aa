#include "tools/busrange/evaluate/log_scores.hpp"

#include <algorithm>
#include <cmath>

#include "tools/busrange/json_writer.hpp"

namespace busrange::cli {
namespace {

namespace metrics = sim::metrics;

constexpr double kRouteEnd_km = 0.05;  // at or below 50 m to go: the route's end (a bus stops short of the
                                       // planned distance by its speed lag; the signal has 10 m steps)

// A metric in JSON: its value, or (absent) its reason in "n_a".
void put(JsonWriter& j, JsonWriter& reasons, const char* key, const metrics::Metric& m) {
  if (m.available) {
    j.num(key, m.value);
  } else {
    reasons.str(key, m.reason);
  }
}

void close_reasons(JsonWriter& j, JsonWriter& reasons) {
  reasons.end();
  if (reasons.text() != "{}") j.raw("n_a", reasons.text());
}

void put_stats(JsonWriter& j, const char* key, const metrics::ErrorStats& s) {
  JsonWriter reasons;
  reasons.begin();
  j.begin(key).num("ticks", static_cast<double>(s.ticks));
  put(j, reasons, "mean_A", s.mean_A);
  put(j, reasons, "std_A", s.std_A);
  put(j, reasons, "cae_As", s.cae_As);
  close_reasons(j, reasons);
  j.end();
}

void put_flow(JsonWriter& j, JsonWriter& reasons, const std::string& prefix, const metrics::EnergyFlow& f) {
  put(j, reasons, (prefix + "_kWh").c_str(), f.kWh);
  put(j, reasons, (prefix + "_kWh_per_km").c_str(), f.kWh_per_km);
  put(j, reasons, (prefix + "_kWh_per_mi").c_str(), f.kWh_per_mi);
}

void put_range(JsonWriter& j, const ModelScore& s) {
  JsonWriter reasons;
  reasons.begin();
  j.begin("range").num("points", static_cast<double>(s.range.points));
  if (s.true_total_range_km > 0) j.num("true_total_km", s.true_total_range_km);
  put(j, reasons, "max_abs_error_pct", s.range.max_abs_error_pct);
  put(j, reasons, "at_distance_km", s.range.at_distance_km);
  put(j, reasons, "mean_error_pct", s.range.mean_error_pct);
  put(j, reasons, "band_coverage_pct", s.range.band_coverage_pct);
  close_reasons(j, reasons);
  j.end();
}

void put_route(JsonWriter& j, const ModelScore& s) {
  JsonWriter reasons;
  reasons.begin();
  j.begin("route_end_soc").num("points", static_cast<double>(s.route.points));
  if (s.route_distance_km > 0) j.num("route_km", s.route_distance_km);
  put(j, reasons, "max_abs_error_pp", s.route.max_abs_error_pp);
  put(j, reasons, "at_progress", s.route.at_progress);
  put(j, reasons, "mean_error_pp", s.route.mean_error_pp);
  close_reasons(j, reasons);
  j.end();
}

void put_model(JsonWriter& j, const char* key, const ModelScore& s) {
  j.begin(key);
  JsonWriter reasons;
  reasons.begin();
  j.boolean("soc_from_truth", s.soc.from_truth);
  put(j, reasons, "reference_terminal_soc", s.soc.reference_soc);
  put(j, reasons, "terminal_soc", s.soc.predicted_soc);
  put(j, reasons, "terminal_soc_error_pp", s.soc.error_pp);
  put(j, reasons, "terminal_soc_error_rel_pct", s.soc.relative_pct);
  put(j, reasons, "estimator_soc_max_abs_error_pp", s.estimator_soc_max_abs_error_pp);
  put(j, reasons, "estimator_soc_final_error_pp", s.estimator_soc_final_error_pp);
  put_flow(j, reasons, "consumed", s.energy.consumed.predicted);
  put_flow(j, reasons, "consumed_error", s.energy.consumed.error);
  put(j, reasons, "consumed_error_pct", s.energy.consumed.error_pct);
  put_flow(j, reasons, "regenerated", s.energy.regenerated.predicted);
  put_flow(j, reasons, "regenerated_error", s.energy.regenerated.error);
  put(j, reasons, "regenerated_error_pct", s.energy.regenerated.error_pct);
  put_stats(j, "negative_current_error", s.negative);
  put_stats(j, "positive_current_error", s.positive);
  put_stats(j, "both_negative_current_error", s.both_negative);
  put_range(j, s);
  put_route(j, s);
  j.num("regen_envelope_clamps", s.envelope_clamps).num("regen_non_finite", s.non_finite);
  close_reasons(j, reasons);
  j.end();
}

void put_measured(JsonWriter& j, const metrics::EnergyReport& e) {
  JsonWriter reasons;
  reasons.begin();
  j.begin("measured");
  put(j, reasons, "distance_km", e.distance_km);
  put_flow(j, reasons, "consumed", e.consumed.measured);
  put_flow(j, reasons, "regenerated", e.regenerated.measured);
  put_flow(j, reasons, "motor_consumed", e.motor_consumed);
  put_flow(j, reasons, "motor_regenerated", e.motor_regenerated);
  close_reasons(j, reasons);
  j.end();
}

// The metrics whose spread over many logs is reported, per model.
struct SpreadMetric {
  const char* name;
  metrics::Metric (*get)(const ModelScore&);
};
constexpr SpreadMetric kSpreadMetrics[] = {
    {"terminal_soc_error_pp", [](const ModelScore& s) { return s.soc.error_pp; }},
    {"estimator_soc_max_abs_error_pp", [](const ModelScore& s) { return s.estimator_soc_max_abs_error_pp; }},
    {"negative_current_error_mean_A", [](const ModelScore& s) { return s.negative.mean_A; }},
    {"negative_current_error_std_A", [](const ModelScore& s) { return s.negative.std_A; }},
    {"positive_current_error_mean_A", [](const ModelScore& s) { return s.positive.mean_A; }},
    {"consumed_error_pct", [](const ModelScore& s) { return s.energy.consumed.error_pct; }},
    {"regenerated_error_pct", [](const ModelScore& s) { return s.energy.regenerated.error_pct; }},
    {"range_max_abs_error_pct", [](const ModelScore& s) { return s.range.max_abs_error_pct; }},
    {"route_end_soc_max_abs_error_pp", [](const ModelScore& s) { return s.route.max_abs_error_pp; }},
};

// The q-quantile of sorted values, linear between neighbours.
double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

std::vector<metrics::RangeSample> range_samples(const LogEvaluation& e, double& true_total_km) {
  std::vector<metrics::RangeSample> out;
  true_total_km = 0;
  for (const EstimateSample& s : e.estimates) {
    if (!std::isfinite(s.true_remaining_km)) continue;
    if (true_total_km == 0) true_total_km = s.true_remaining_km;  // the first: nothing driven yet
    if (!s.range_valid) continue;  // sent as NotAvailable: no prediction to score
    metrics::RangeSample r;
    // The truth's distance where it has one (a trip ends with charge left: its remaining range
    // is not its total less the distance), else a range run's total less its remaining range.
    r.distance_km = std::isfinite(s.true_distance_km) ? s.true_distance_km : true_total_km - s.true_remaining_km;
    r.predicted_range_km = s.range_km;
    r.true_remaining_km = s.true_remaining_km;
    r.low_km = s.range_low_km;
    r.high_km = s.range_high_km;
    out.push_back(r);
  }
  return out;
}

std::vector<metrics::RouteSample> route_samples(const LogEvaluation& e, double& route_km, double& true_end_soc) {
  std::vector<metrics::RouteSample> out;
  route_km = 0;
  true_end_soc = std::nan("");
  for (const EstimateSample& s : e.estimates) {
    if (!std::isfinite(s.route_to_go_km)) continue;
    if (route_km == 0) {
      if (s.route_to_go_km <= kRouteEnd_km) continue;  // no route announced yet
      route_km = s.route_to_go_km;
    }
    if (s.route_to_go_km <= kRouteEnd_km) {
      true_end_soc = s.true_soc;  // NaN without a truth
      break;
    }
    if (!s.route_valid) continue;
    out.push_back({1.0 - s.route_to_go_km / route_km, s.route_end_soc});
  }
  return out;
}

ModelScore score(const LogEvaluation& e) {
  ModelScore s;
  s.soc = metrics::terminal_soc_error(e.samples, {e.initial_reference_soc, e.capacity_As});
  {
    double worst = -1, last = 0;
    for (const EstimateSample& x : e.estimates) {
      if (!x.soc_valid || !std::isfinite(x.true_soc)) continue;
      last = 100.0 * (x.true_soc - x.soc);
      worst = std::max(worst, std::fabs(last));
    }
    const char* why = e.from_truth ? "no tick with a valid estimated SoC" : "no truth given";
    s.estimator_soc_max_abs_error_pp = worst < 0 ? metrics::Metric::absent(why) : metrics::Metric::of(worst);
    s.estimator_soc_final_error_pp = worst < 0 ? metrics::Metric::absent(why) : metrics::Metric::of(last);
  }
  s.negative = metrics::current_error(e.samples, metrics::CurrentSet::kMeasuredNegative);
  s.positive = metrics::current_error(e.samples, metrics::CurrentSet::kMeasuredPositive);
  s.both_negative = metrics::current_error(e.samples, metrics::CurrentSet::kBothNegative);
  s.energy = metrics::energy(e.samples);
  const std::vector<metrics::RangeSample> range = range_samples(e, s.true_total_range_km);
  // From 10 % of the distance the run drove (a range run drives its whole range).
  const double driven_km = e.estimates.empty() || !std::isfinite(e.estimates.back().true_distance_km)
                               ? -1.0
                               : metrics::kRangeErrorFrom * e.estimates.back().true_distance_km;
  s.range = metrics::range_error(range, s.true_total_range_km, driven_km);
  if (s.true_total_range_km == 0) {
    const char* why = e.from_truth ? "the truth has no true remaining range (not a range run)" : "no truth given";
    s.range.max_abs_error_pct = s.range.at_distance_km = s.range.mean_error_pct = s.range.band_coverage_pct =
        metrics::Metric::absent(why);
  }
  double true_end_soc = 0;
  const std::vector<metrics::RouteSample> route = route_samples(e, s.route_distance_km, true_end_soc);
  s.route = metrics::route_end_soc_error(route, true_end_soc);
  const char* route_why = nullptr;
  if (s.route_distance_km == 0) {
    route_why = "the log announces no route (Route_Command distance to go)";
  } else if (!e.from_truth) {
    route_why = "no truth given";
  } else if (!std::isfinite(true_end_soc)) {
    route_why = "the log ends before its route does";
  } else if (route.empty()) {
    route_why = "no route prediction (give the route profile: --route)";
  }
  if (route_why != nullptr) {
    s.route.max_abs_error_pp = s.route.at_progress = s.route.mean_error_pp = metrics::Metric::absent(route_why);
  }
  s.envelope_clamps = e.regen_envelope_clamps;
  s.non_finite = e.regen_non_finite;
  return s;
}

Status evaluate_log_pbm_piml(const std::string& log_path, const std::string& truth_path, const EvaluationSetup& setup,
                             const model::RegenNetworkRef<app::Scalar>& network, LogScores& out, std::string& error,
                             LogEvaluation* pbm_run, LogEvaluation* piml_run) {
  out.log = log_path;
  out.truth = truth_path;
  extract::Truth truth;
  if (!truth_path.empty()) {
    if (const Status s = extract::read_truth_csv(truth_path, truth, error); s != Status::kOk) return s;
  }
  const extract::Truth* t = truth_path.empty() ? nullptr : &truth;
  LogEvaluation pbm, piml;
  EvaluationSetup pbm_setup = setup;
  pbm_setup.network = {};
  if (const Status s = evaluate_log(log_path, t, pbm_setup, pbm, error); s != Status::kOk) return s;
  EvaluationSetup piml_setup = setup;
  piml_setup.network = network;
  if (const Status s = evaluate_log(log_path, t, piml_setup, piml, error); s != Status::kOk) return s;
  out.pbm = score(pbm);
  out.piml = score(piml);
  if (pbm_run != nullptr) *pbm_run = std::move(pbm);
  if (piml_run != nullptr) *piml_run = std::move(piml);
  return Status::kOk;
}

std::string log_json(const LogScores& s) {
  JsonWriter row;
  row.begin().str("log", s.log);
  if (!s.truth.empty()) row.str("truth", s.truth);
  if (!s.route.empty()) row.str("route", s.route);
  put_measured(row, s.pbm.energy);
  put_model(row, "pbm", s.pbm);
  put_model(row, "piml", s.piml);
  row.boolean("piml_beats_pbm_on_negative_current", metrics::beats(s.piml.negative, s.pbm.negative));
  row.end();
  return row.text();
}

std::string metric_text(const metrics::Metric& m, const char* format) {
  if (!m.available) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, m.value);
  return buf;
}

std::vector<TableRow> table_rows(const LogScores& s) {
  const ModelScore& a = s.pbm;
  const ModelScore& b = s.piml;
  return {
      {"terminal SoC error (pp)", "terminal_soc_error_pp", a.soc.error_pp, b.soc.error_pp, "%+.3f"},
      {"terminal SoC error (relative %)", "terminal_soc_error_rel_pct", a.soc.relative_pct, b.soc.relative_pct,
       "%+.3f"},
      {"estimator SoC error, max (pp)", "estimator_soc_max_abs_error_pp", a.estimator_soc_max_abs_error_pp,
       b.estimator_soc_max_abs_error_pp, "%.3f"},
      {"estimator SoC error at the end (pp)", "estimator_soc_final_error_pp", a.estimator_soc_final_error_pp,
       b.estimator_soc_final_error_pp, "%+.3f"},
      {"negative-current error mean (A)", "negative_current_error.mean_A", a.negative.mean_A, b.negative.mean_A,
       "%+.2f"},
      {"negative-current error STD (A)", "negative_current_error.std_A", a.negative.std_A, b.negative.std_A, "%.2f"},
      {"negative-current error CAE (A s)", "negative_current_error.cae_As", a.negative.cae_As, b.negative.cae_As,
       "%.0f"},
      {"both negative: error mean (A)", "both_negative_current_error.mean_A", a.both_negative.mean_A,
       b.both_negative.mean_A, "%+.2f"},
      {"positive-current error mean (A)", "positive_current_error.mean_A", a.positive.mean_A, b.positive.mean_A,
       "%+.2f"},
      {"consumed (kWh/mi)", "consumed_kWh_per_mi", a.energy.consumed.predicted.kWh_per_mi,
       b.energy.consumed.predicted.kWh_per_mi, "%.4f"},
      {"consumed error (%)", "consumed_error_pct", a.energy.consumed.error_pct, b.energy.consumed.error_pct, "%+.2f"},
      {"regenerated (kWh/mi)", "regenerated_kWh_per_mi", a.energy.regenerated.predicted.kWh_per_mi,
       b.energy.regenerated.predicted.kWh_per_mi, "%.4f"},
      {"regenerated error (%)", "regenerated_error_pct", a.energy.regenerated.error_pct,
       b.energy.regenerated.error_pct, "%+.2f"},
      {"range error, max from 10 % (% of total)", "range.max_abs_error_pct", a.range.max_abs_error_pct,
       b.range.max_abs_error_pct, "%.2f"},
      {"range band coverage (%)", "range.band_coverage_pct", a.range.band_coverage_pct, b.range.band_coverage_pct,
       "%.1f"},
      {"route-end SoC error, max (pp)", "route_end_soc.max_abs_error_pp", a.route.max_abs_error_pp,
       b.route.max_abs_error_pp, "%.2f"},
  };
}

void print_log_text(std::FILE* out, const LogScores& s) {
  const ModelScore& pbm = s.pbm;
  std::fprintf(out, "%s (SoC reference: %s)\n", s.log.c_str(),
               pbm.soc.from_truth ? "the truth" : "Coulomb count of the measured current");
  std::fprintf(out, "  %-40s %14s %14s\n", "", "PBM (table)", "PIML (network)");
  for (const TableRow& r : table_rows(s)) {
    std::fprintf(out, "  %-40s %14s %14s\n", r.label, metric_text(r.pbm, r.format).c_str(),
                 metric_text(r.piml, r.format).c_str());
  }
  if (!pbm.soc.error_pp.available) std::fprintf(out, "  terminal SoC error n/a: %s\n", pbm.soc.error_pp.reason);
  if (!pbm.range.max_abs_error_pct.available) std::fprintf(out, "  range n/a: %s\n", pbm.range.max_abs_error_pct.reason);
  if (!pbm.route.max_abs_error_pp.available) {
    std::fprintf(out, "  route-end SoC n/a: %s\n", pbm.route.max_abs_error_pp.reason);
  }
  std::fprintf(out, "  measured: %s km, consumed %s kWh/mi, regenerated %s kWh/mi\n",
               metric_text(pbm.energy.distance_km, "%.3f").c_str(),
               metric_text(pbm.energy.consumed.measured.kWh_per_mi, "%.4f").c_str(),
               metric_text(pbm.energy.regenerated.measured.kWh_per_mi, "%.4f").c_str());
}

std::vector<MetricSpread> spread(const std::vector<LogScores>& logs) {
  std::vector<MetricSpread> out;
  for (const char* model : {"pbm", "piml"}) {
    for (const SpreadMetric& m : kSpreadMetrics) {
      std::vector<double> v, abs_v;
      for (const LogScores& l : logs) {
        const metrics::Metric x = m.get(std::string(model) == "pbm" ? l.pbm : l.piml);
        if (!x.available) continue;
        v.push_back(x.value);
        abs_v.push_back(std::fabs(x.value));
      }
      if (v.empty()) continue;  // available in no log: no row
      std::sort(v.begin(), v.end());
      std::sort(abs_v.begin(), abs_v.end());
      MetricSpread s;
      s.name = std::string(model) + "." + m.name;
      s.logs = v.size();
      double sum = 0;
      for (const double x : v) sum += x;
      s.mean = sum / static_cast<double>(v.size());
      s.min = v.front();
      s.median = quantile(v, 0.5);
      s.p90_abs = quantile(abs_v, 0.9);
      s.max = v.back();
      out.push_back(s);
    }
  }
  return out;
}

std::string spread_json(const std::vector<MetricSpread>& s) {
  JsonWriter j;
  j.begin();
  for (const MetricSpread& m : s) {
    j.begin(m.name.c_str())
        .num("logs", static_cast<double>(m.logs))
        .num("mean", m.mean)
        .num("min", m.min)
        .num("median", m.median)
        .num("p90_abs", m.p90_abs)
        .num("max", m.max)
        .end();
  }
  j.end();
  return j.text();
}

void print_spread_text(std::FILE* out, const std::vector<MetricSpread>& s) {
  std::fprintf(out, "over the logs (each metric over the logs that have it)\n");
  std::fprintf(out, "  %-42s %5s %10s %10s %10s %10s %10s\n", "", "logs", "mean", "min", "median", "p90 |x|", "max");
  for (const MetricSpread& m : s) {
    std::fprintf(out, "  %-42s %5zu %10.3f %10.3f %10.3f %10.3f %10.3f\n", m.name.c_str(), m.logs, m.mean, m.min,
                 m.median, m.p90_abs, m.max);
  }
}

}  // namespace busrange::cli
