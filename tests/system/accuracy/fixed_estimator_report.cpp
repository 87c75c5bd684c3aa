// The whole estimator in fixed point (Q14.18 in the estimator's units, firmware/estimator/
// units.hpp) against the double reference, tick by tick (issue 13).
//
// The app (app::EcuApp, float) decodes the frames; its EstimatorTap hands each step's inputs
// and dt, and every call between steps, to two more estimators:
//  - Estimator<double>: the reference, its regen block the bundled network's int16 kernel
//    evaluated in double (the de-quantised weights);
//  - Estimator<ModelFixed>: the same network with its integer rescales (model::
//    fixed_piml_regen), its inputs converted here into the fixed units (hA, daV, km).
// Both get the vehicle and configuration a user would give busrange-ecu (never a plant's).
//
// The runs: both bundled demo logs with the demo route (tests/system/ecu/demo_route.csv), and
// one range run of CYC_OCC laps streamed from the virtual bus to the reserve.
// Over every 10 ms tick where both show a SoC:
//  - SoC: max |fixed - double| (percentage points);
//  - the model's battery current (the prediction): RMS of fixed - double (A);
//  - range: max |fixed - double| over the ticks from 10 % of the distance, as a share of the
//    run's total range (the range run: its true total distance; a log: the double
//    estimator's distance + range at its end);
//  - Fixed saturations over the run (numerics::fixed_saturations()).
//
//   fixed_estimator_report [--check] [--logs-only] [--ranges]
// --check: exit 1 unless SoC <= 0.05 pp, current <= 1 A RMS, range <= 0.5 % and no
// saturation on every run. --ranges: the largest magnitude of each quantity in its fixed unit
// over the runs, and its headroom to Q14.18's 8,192.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "firmware/app/ecu_app.hpp"
#include "firmware/estimator/estimator.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/model/fixed_regen.hpp"
#include "firmware/nn/bundled_regen.hpp"
#include "hal/nv_storage.hpp"
#include "hal/replay/replay_can_bus.hpp"
#include "tests/system/accuracy/accuracy_harness.hpp"
#include "tools/common/route_file.hpp"

namespace {

using busrange::Span;
using busrange::Status;
using busrange::VehicleParams;
using busrange::app::Scalar;
using busrange::estimator::Estimator;
using busrange::estimator::EstimatorConfig;
using busrange::estimator::EstimatorInputs;
using busrange::estimator::EstimatorOutputs;
using busrange::estimator::EstimatorUnits;
using busrange::estimator::RouteProfile;
using busrange::estimator::Signal;
using busrange::estimator::SignalSample;
using busrange::model::ModelFixed;
using UF = EstimatorUnits<ModelFixed>;

using RefEstimator = Estimator<double>;

struct Range {
  std::string unit;
  double peak = 0;
};
std::map<std::string, Range>* g_ranges = nullptr;  // --ranges: each quantity's peak over all runs
using FixedEstimator = Estimator<ModelFixed>;

struct Metrics {
  std::string name;
  std::size_t ticks = 0;
  double max_soc_pp = 0;
  double current_sq_sum = 0;
  std::size_t current_n = 0;
  double max_range_pct = 0;
  double total_km = 0;
  std::uint32_t saturations = 0;
  double rms_current_A() const { return current_n > 0 ? std::sqrt(current_sq_sum / static_cast<double>(current_n)) : 0; }
};

SignalSample<ModelFixed> to_fixed(const SignalSample<Scalar>& s, double unit) {
  SignalSample<ModelFixed> f;
  f.value = ModelFixed(static_cast<double>(s.value) / unit);
  f.fresh = s.fresh;
  f.valid = s.valid;
  f.age_s = ModelFixed(static_cast<double>(s.age_s));
  return f;
}
SignalSample<double> to_double(const SignalSample<Scalar>& s) {
  return {static_cast<double>(s.value), s.fresh, s.valid, static_cast<double>(s.age_s)};
}

// The two estimators behind the app's tap, and the comparison of their outputs each tick.
class FixedTap final : public busrange::app::EstimatorTap {
 public:
  FixedTap(const VehicleParams& p, const EstimatorConfig& c)
      : ref_(std::make_unique<RefEstimator>(
            p, c, busrange::model::RegenBlock<double>(p, busrange::model::regen_network_ref<double>(
                                                              busrange::nn::kBundledRegenInt16)))),
        fix_(std::make_unique<FixedEstimator>(p, c,
                                              busrange::model::fixed_piml_regen(busrange::model::in_fixed_units(p)))) {}

  void set_route(const RouteProfile& r) {
    if (ref_->set_route(r) != Status::kOk || fix_->set_route(r) != Status::kOk) {
      std::fprintf(stderr, "fixed_estimator_report: route refused\n");
      std::exit(2);
    }
  }

  void restore(Span<const std::uint8_t> record, Scalar off_s, std::int64_t off_us) override {
    static_cast<void>(ref_->restore(record, static_cast<double>(off_s), off_us));
    static_cast<void>(fix_->restore(record, ModelFixed(std::min(static_cast<double>(off_s), 8000.0)), off_us));
  }
  void step(const EstimatorInputs<Scalar>& in, Scalar dt_s, std::int32_t dt_us) override {
    EstimatorInputs<double> d;
    EstimatorInputs<ModelFixed> f;
    for (std::size_t i = 0; i < busrange::estimator::kSignalCount; ++i) {
      d.signals[i] = to_double(in.signals[i]);
      f.signals[i] = to_fixed(in.signals[i], busrange::estimator::signal_unit<ModelFixed>(static_cast<Signal>(i)));
    }
    d.charge_limit_A = to_double(in.charge_limit_A);
    f.charge_limit_A = to_fixed(in.charge_limit_A, UF::kCurrent_A);
    d.pack_abs_current_A = static_cast<double>(in.pack_abs_current_A);
    f.pack_abs_current_A = ModelFixed(static_cast<double>(in.pack_abs_current_A) / UF::kCurrent_A);
    d.charging = f.charging = in.charging;
    // The reference gets the tick exactly (the app's float dt is 0.01f, 2.2e-8 s short, and its
    // once-a-second range would run every 101 ticks where Fixed's, on the microseconds, runs every 100).
    const double dt_exact = dt_us >= 0 ? static_cast<double>(dt_us) * 1e-6 : static_cast<double>(dt_s);
    const EstimatorOutputs<double>& r = ref_->step(d, dt_exact, dt_us);
    const EstimatorOutputs<ModelFixed>& x = fix_->step(f, ModelFixed(static_cast<double>(dt_s)), dt_us);
    ++m_.ticks;
    if (g_ranges != nullptr) note_ranges(x);
    if (!(r.soc_valid && x.soc_valid)) return;
    m_.max_soc_pp = std::max(m_.max_soc_pp, std::abs(x.soc.to_double() - r.soc) * 100.0);
    const double di = x.model_current_A.to_double() * UF::kCurrent_A - r.model_current_A;
    m_.current_sq_sum += di * di;
    ++m_.current_n;
    if (r.range_valid && x.range_valid) {
      // Every tick's error counts; it changes only where a range is predicted (once a second),
      // so a point is kept where it changes (a range run has 5.7 million ticks).
      const double e = std::abs(x.range_km.to_double() - r.range_km);
      if (ranges_.empty() || e != ranges_.back().error_km) ranges_.push_back({r.distance_km, e});
    }
    last_total_km_ = r.distance_km + r.range_km;
  }
  void end_of_drive() override {
    ref_->end_of_drive();
    fix_->end_of_drive();
  }
  void note_overrun() override {
    ref_->note_overrun();
    fix_->note_overrun();
  }
  void note_frames_lost(std::uint32_t n) override {
    ref_->note_frames_lost(n);
    fix_->note_frames_lost(n);
  }

  // Each quantity's largest magnitude in its fixed unit (--ranges).
  void note_ranges(const EstimatorOutputs<ModelFixed>& x) {
    const auto note = [](const char* name, ModelFixed v, const char* unit) {
      Range& r = (*g_ranges)[name];
      r.unit = unit;
      r.peak = std::max(r.peak, std::abs(v.to_double()));
    };
    const auto& rp = fix_->route().prediction();
    note("battery current (hA)", x.battery_current_A, "100 A");
    note("model current (hA)", x.model_current_A, "100 A");
    note("link voltage (daV)", x.battery_voltage_V, "10 V");
    note("capacity (hA x 1,024 s)", fix_->capacity_As(), "102,400 A s");
    note("route pass energy", rp.energy_J, "1.024 MJ");
    note("route pass time", rp.time_s, "1,024 s");
    note("route pass distance", rp.distance_m, "1,024 m");
    note("route rate (kJ/m)", rp.consumption_J_m, "1 kJ/m");
    note("heater power (kW)", fix_->heater().power_W(), "1 kW");
    note("output consumed_kWh", x.consumed_kWh, "1 kWh");
    note("output distance_km", x.distance_km, "1 km");
    note("output usable_kWh", x.usable_kWh, "1 kWh");
    note("output range_high_km", x.range_high_km, "1 km");
    note("output capacity_Ah", x.capacity_Ah, "1 Ah");
    note("output expected_kWh_per_km", x.expected_kWh_per_km, "1 kWh/km");
  }

  // The metrics, the range's against `total_km` (<= 0: the reference's distance + range at the end).
  Metrics finish(const std::string& name, double total_km) {
    m_.name = name;
    m_.total_km = total_km > 0 ? total_km : last_total_km_;
    const double from_km = ranges_.empty() ? 0.0 : 0.1 * ranges_.back().distance_km;
    for (const RangePoint& p : ranges_) {
      if (p.distance_km >= from_km && m_.total_km > 0) {
        m_.max_range_pct = std::max(m_.max_range_pct, p.error_km / m_.total_km * 100.0);
      }
    }
    m_.saturations = busrange::numerics::fixed_saturations();
    return m_;
  }

 private:
  struct RangePoint {
    double distance_km;
    double error_km;
  };
  std::unique_ptr<RefEstimator> ref_;
  std::unique_ptr<FixedEstimator> fix_;
  Metrics m_;
  std::vector<RangePoint> ranges_;
  double last_total_km_ = 0;
};

Metrics replay_demo_log(const std::string& name, const std::string& log, const busrange::accuracy::LoadedSetup& s,
                        const RouteProfile& route) {
  busrange::numerics::reset_fixed_saturations();
  busrange::hal::ReplayCanBus replay;
  busrange::hal::ReplayOptions options;
  options.max_gap_us = busrange::app::kMaxTickGap_us;
  options.max_reorder_us = busrange::hal::ReplayOptions::kDefaultMaxReorder_us;
  if (replay.open(log, options) != Status::kOk) {
    std::fprintf(stderr, "fixed_estimator_report: %s\n", replay.reader().error().c_str());
    std::exit(2);
  }
  const EstimatorConfig c = busrange::app::dbc_estimator_config(s.config);
  FixedTap tap(s.vehicle, c);
  tap.set_route(route);
  busrange::hal::MemoryNvStorage<busrange::estimator::kNvStorageSize> nv;
  busrange::app::EcuApp app(s.vehicle, s.config, replay, nv);
  app.set_tap(&tap);
  std::int64_t t = replay.clock().now_us();
  static_cast<void>(app.power_up(t));
  for (;;) {
    replay.advance_to(t);
    if (app.tick(t) == Status::kEndOfStream) break;
    t = replay.next_tick_us(t + busrange::app::kTickPeriod_us);
  }
  return tap.finish(name, 0.0);
}

Metrics range_run(const busrange::accuracy::LoadedSetup& s, const RouteProfile& /*route*/) {
  busrange::numerics::reset_fixed_saturations();
  busrange::accuracy::RangeRunSpec spec;
  spec.name = "range run: CYC_OCC laps, 0.95 -> reserve";
  FixedTap tap(s.vehicle, busrange::app::dbc_estimator_config(s.config));
  const busrange::accuracy::RunScore r = busrange::accuracy::run_range_streamed(spec, &tap);
  return tap.finish(spec.name, r.true_total_km);
}

}  // namespace

int main(int argc, char** argv) {
  bool check = false, logs_only = false, ranges = false;
  std::map<std::string, Range> peaks;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--check") == 0) {
      check = true;
    } else if (std::strcmp(argv[i], "--logs-only") == 0) {
      logs_only = true;
    } else if (std::strcmp(argv[i], "--ranges") == 0) {
      ranges = true;
      g_ranges = &peaks;
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("usage: fixed_estimator_report [--check] [--logs-only] [--ranges]\n");
      return 0;
    } else {
      std::fprintf(stderr, "fixed_estimator_report: unknown option %s (see --help)\n", argv[i]);
      return 2;
    }
  }
  const std::string data = BUSRANGE_DATA_DIR;
  const busrange::accuracy::LoadedSetup setup = busrange::accuracy::load_setup({});
  RouteProfile route;
  std::string error;
  if (busrange::cli::read_route_file(BUSRANGE_DEMO_ROUTE, route, error) != Status::kOk) {
    std::fprintf(stderr, "fixed_estimator_report: %s\n", error.c_str());
    return 2;
  }
  std::vector<Metrics> runs;
  runs.push_back(replay_demo_log("dyno_seed1 (demo log)", data + "/logs/dyno_seed1.log.gz", setup, route));
  runs.push_back(replay_demo_log("drive_cbd_seed1 (demo log)", data + "/logs/drive_cbd_seed1.log.gz", setup, route));
  if (!logs_only) runs.push_back(range_run(setup, route));

  bool ok = true;
  std::printf("%-42s %9s %10s %9s %10s %9s %5s\n", "run", "ticks", "SoC pp", "I rms A", "range %", "total km", "sat");
  for (const Metrics& m : runs) {
    std::printf("%-42s %9zu %10.5f %9.4f %10.4f %9.1f %5u\n", m.name.c_str(), m.ticks, m.max_soc_pp, m.rms_current_A(),
                m.max_range_pct, m.total_km, m.saturations);
    if (!(m.max_soc_pp <= 0.05) || !(m.rms_current_A() <= 1.0) || !(m.max_range_pct <= 0.5) || m.saturations != 0) {
      ok = false;
    }
  }
  if (ranges) {
    std::printf("\n%-30s %12s %14s %10s\n", "quantity (fixed)", "peak", "unit", "headroom");
    for (const auto& [name, r] : peaks) {
      std::printf("%-30s %12.4f %14s %9.1fx\n", name.c_str(), r.peak, r.unit.c_str(), r.peak > 0 ? 8192.0 / r.peak : INFINITY);
    }
  }
  if (check && !ok) {
    std::printf("FAIL: SoC > 0.05 pp, current > 1 A RMS, range > 0.5 %% of the total or a saturation\n");
    return 1;
  }
  return 0;
}
