// busrange evaluate: logs replayed through the firmware with the PBM regen table and with
// the PIML network, scored by the thesis's metrics (docs/metrics.md) against the measured
// signals and the truth where one is given.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sim/config/estimator_config_toml.hpp"
#include "sim/config/vehicle_toml.hpp"
#include "sim/metrics/metrics.hpp"
#include "tools/busrange/command.hpp"
#include "tools/busrange/evaluate/log_evaluation.hpp"
#include "tools/busrange/json_writer.hpp"
#include "tools/train/host_regen.hpp"

namespace busrange::cli {
namespace {

namespace metrics = sim::metrics;

struct EvaluateArgs {
  std::vector<std::string> logs, truths;
  std::string vehicle, config, weights, kernel = "float";
  bool json = false, quiet = false;
};

// One model (PBM or PIML) on one log.
struct ModelScore {
  metrics::SocError soc;
  metrics::ErrorStats negative, positive, both_negative;
  metrics::EnergyReport energy;
  std::uint32_t envelope_clamps = 0, non_finite = 0;
};

ModelScore score(const LogEvaluation& e) {
  ModelScore s;
  s.soc = metrics::terminal_soc_error(e.samples, {e.initial_reference_soc, e.capacity_As});
  s.negative = metrics::current_error(e.samples, metrics::CurrentSet::kMeasuredNegative);
  s.positive = metrics::current_error(e.samples, metrics::CurrentSet::kMeasuredPositive);
  s.both_negative = metrics::current_error(e.samples, metrics::CurrentSet::kBothNegative);
  s.energy = metrics::energy(e.samples);
  s.envelope_clamps = e.regen_envelope_clamps;
  s.non_finite = e.regen_non_finite;
  return s;
}

// A metric in JSON: its value, or (absent) its reason in "n_a".
void put(JsonWriter& j, JsonWriter& reasons, const char* key, const metrics::Metric& m) {
  if (m.available) {
    j.num(key, m.value);
  } else {
    reasons.str(key, m.reason);
  }
}

void put_stats(JsonWriter& j, const char* key, const metrics::ErrorStats& s) {
  JsonWriter reasons;
  reasons.begin();
  j.begin(key).num("ticks", static_cast<double>(s.ticks));
  put(j, reasons, "mean_A", s.mean_A);
  put(j, reasons, "std_A", s.std_A);
  put(j, reasons, "cae_As", s.cae_As);
  reasons.end();
  if (reasons.text() != "{}") j.raw("n_a", reasons.text());
  j.end();
}

void put_flow(JsonWriter& j, JsonWriter& reasons, const std::string& prefix, const metrics::EnergyFlow& f) {
  put(j, reasons, (prefix + "_kWh").c_str(), f.kWh);
  put(j, reasons, (prefix + "_kWh_per_km").c_str(), f.kWh_per_km);
  put(j, reasons, (prefix + "_kWh_per_mi").c_str(), f.kWh_per_mi);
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
  put_flow(j, reasons, "consumed", s.energy.consumed.predicted);
  put_flow(j, reasons, "consumed_error", s.energy.consumed.error);
  put(j, reasons, "consumed_error_pct", s.energy.consumed.error_pct);
  put_flow(j, reasons, "regenerated", s.energy.regenerated.predicted);
  put_flow(j, reasons, "regenerated_error", s.energy.regenerated.error);
  put(j, reasons, "regenerated_error_pct", s.energy.regenerated.error_pct);
  reasons.end();
  put_stats(j, "negative_current_error", s.negative);
  put_stats(j, "positive_current_error", s.positive);
  put_stats(j, "both_negative_current_error", s.both_negative);
  j.num("regen_envelope_clamps", s.envelope_clamps).num("regen_non_finite", s.non_finite);
  if (reasons.text() != "{}") j.raw("n_a", reasons.text());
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
  reasons.end();
  if (reasons.text() != "{}") j.raw("n_a", reasons.text());
  j.end();
}

// "12.3" or "n/a"
std::string text(const metrics::Metric& m, const char* format) {
  if (!m.available) return "n/a";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, m.value);
  return buf;
}

void print_text(const std::string& log, const ModelScore& pbm, const ModelScore* piml) {
  std::printf("%s (SoC reference: %s)\n", log.c_str(), pbm.soc.from_truth ? "the truth" : "Coulomb count of the measured current");
  std::printf("  %-40s %14s %14s\n", "", "PBM (table)", piml ? "PIML (network)" : "");
  auto row = [&](const char* name, const metrics::Metric& a, const metrics::Metric* b, const char* format) {
    std::printf("  %-40s %14s %14s\n", name, text(a, format).c_str(), b ? text(*b, format).c_str() : "");
  };
  row("terminal SoC error (pp)", pbm.soc.error_pp, piml ? &piml->soc.error_pp : nullptr, "%+.3f");
  row("terminal SoC error (relative %)", pbm.soc.relative_pct, piml ? &piml->soc.relative_pct : nullptr, "%+.3f");
  row("negative-current error mean (A)", pbm.negative.mean_A, piml ? &piml->negative.mean_A : nullptr, "%+.2f");
  row("negative-current error STD (A)", pbm.negative.std_A, piml ? &piml->negative.std_A : nullptr, "%.2f");
  row("negative-current error CAE (A s)", pbm.negative.cae_As, piml ? &piml->negative.cae_As : nullptr, "%.0f");
  row("both negative: error mean (A)", pbm.both_negative.mean_A, piml ? &piml->both_negative.mean_A : nullptr, "%+.2f");
  row("positive-current error mean (A)", pbm.positive.mean_A, piml ? &piml->positive.mean_A : nullptr, "%+.2f");
  row("consumed (kWh/mi)", pbm.energy.consumed.predicted.kWh_per_mi,
      piml ? &piml->energy.consumed.predicted.kWh_per_mi : nullptr, "%.4f");
  row("consumed error (%)", pbm.energy.consumed.error_pct, piml ? &piml->energy.consumed.error_pct : nullptr, "%+.2f");
  row("regenerated (kWh/mi)", pbm.energy.regenerated.predicted.kWh_per_mi,
      piml ? &piml->energy.regenerated.predicted.kWh_per_mi : nullptr, "%.4f");
  row("regenerated error (%)", pbm.energy.regenerated.error_pct, piml ? &piml->energy.regenerated.error_pct : nullptr,
      "%+.2f");
  if (!pbm.soc.error_pp.available) std::printf("  terminal SoC error n/a: %s\n", pbm.soc.error_pp.reason);
  std::printf("  measured: %s km, consumed %s kWh/mi, regenerated %s kWh/mi\n",
              text(pbm.energy.distance_km, "%.3f").c_str(), text(pbm.energy.consumed.measured.kWh_per_mi, "%.4f").c_str(),
              text(pbm.energy.regenerated.measured.kWh_per_mi, "%.4f").c_str());
}

[[noreturn]] void fail(const std::string& what, Status s) {
  std::fprintf(stderr, "busrange evaluate: %s\n", what.c_str());
  throw Exit{exit_code_for(s)};
}

void run(const EvaluateArgs& a) {
  if (!a.truths.empty() && a.truths.size() != a.logs.size()) {
    std::fprintf(stderr, "busrange evaluate: %zu --truth files for %zu --log files (one per log, same order)\n",
                 a.truths.size(), a.logs.size());
    throw Exit{kExitUsage};
  }
  EvaluationSetup setup;
  std::string error;
  if (!a.vehicle.empty()) {
    if (const Status s = sim::load_vehicle_file(a.vehicle, setup.vehicle, error); s != Status::kOk) fail(error, s);
  }
  if (!a.config.empty()) {
    if (const Status s = sim::load_estimator_config_file(a.config, setup.config, error); s != Status::kOk) fail(error, s);
  }
  std::unique_ptr<train::HostRegen> loaded;
  train::RegenKernel kernel = train::RegenKernel::kFloat;
  static_cast<void>(train::parse_kernel(a.kernel, kernel));  // CLI11 checked it
  if (!a.weights.empty()) {
    if (const Status s = train::HostRegen::load(a.weights, kernel, loaded, error); s != Status::kOk) fail(error, s);
  }
  const model::RegenNetworkRef<app::Scalar> network =
      loaded ? loaded->ref<app::Scalar>() : train::bundled_regen_ref<app::Scalar>(kernel);

  JsonWriter j;
  j.begin().str("vehicle", a.vehicle.empty() ? "built-in" : a.vehicle);
  j.str("weights", a.weights.empty() ? train::bundled_regen_name() : a.weights)
      .str("network", loaded ? loaded->sizes() : "4-16-16-1")
      .str("kernel", a.kernel);
  j.begin_array("logs");
  for (std::size_t i = 0; i < a.logs.size(); ++i) {
    if (!a.quiet) std::fprintf(stderr, "busrange evaluate: %s (%zu of %zu)\n", a.logs[i].c_str(), i + 1, a.logs.size());
    extract::Truth truth;
    const bool with_truth = !a.truths.empty();
    if (with_truth) {
      if (const Status s = extract::read_truth_csv(a.truths[i], truth, error); s != Status::kOk) fail(error, s);
    }
    LogEvaluation pbm_run;
    if (const Status s = evaluate_log(a.logs[i], with_truth ? &truth : nullptr, setup, pbm_run, error); s != Status::kOk) {
      fail(error, s);
    }
    const ModelScore pbm = score(pbm_run);
    EvaluationSetup piml_setup = setup;
    piml_setup.network = network;
    LogEvaluation piml_run;
    if (const Status s = evaluate_log(a.logs[i], with_truth ? &truth : nullptr, piml_setup, piml_run, error);
        s != Status::kOk) {
      fail(error, s);
    }
    const ModelScore piml = score(piml_run);
    if (a.json) {
      JsonWriter row;
      row.begin().str("log", a.logs[i]);
      if (with_truth) row.str("truth", a.truths[i]);
      put_measured(row, pbm.energy);
      put_model(row, "pbm", pbm);
      put_model(row, "piml", piml);
      row.boolean("piml_beats_pbm_on_negative_current", metrics::beats(piml.negative, pbm.negative));
      row.end();
      j.raw(nullptr, row.text());
    } else {
      print_text(a.logs[i], pbm, &piml);
    }
  }
  if (a.json) {
    j.end_array().end();
    std::printf("%s\n", j.text().c_str());
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* sub = root.add_subcommand(
      "evaluate", "Replay logs through the firmware with the PBM table and the PIML network; the thesis's metrics");
  sub->add_option("--log", args->logs, "candump -L log (plain or .gz); repeat for more")->required();
  sub->add_option("--truth", args->truths, "the log's truth CSV (busrange vbus); one per --log, same order");
  sub->add_option("--vehicle", args->vehicle, "vehicle TOML file (default: the built-in bus)");
  sub->add_option("--config", args->config, "estimator configuration TOML (default: the built-in settings)");
  sub->add_option("--weights", args->weights, "network weights file (.brnn) for PIML (default: the bundled network, built in)");
  sub->add_option("--kernel", args->kernel, "network kernel: float (the ECU's), double, int16, int8")
      ->check(CLI::IsMember({"double", "float", "int16", "int8"}))
      ->capture_default_str();
  sub->add_flag("--json", args->json, "print one JSON object: per log, the measured energy and each model's metrics");
  sub->add_flag("--quiet", args->quiet, "no progress on stderr");
  sub->callback([args] { run(*args); });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
