#include "tools/busrange/evaluate/log_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hal/replay/replay_can_bus.hpp"
#include "hal/nv_storage.hpp"
#include "firmware/model/battery.hpp"

namespace busrange::cli {
namespace {

// The truth's SoC and speed are held this far past its first and last rows.
constexpr double kTruthMargin_s = 0.5;
constexpr double kTruthSpeedMaxRms_m_s = 1.0;  // a truth whose speed differs more is not the log's

}  // namespace

TickRecorder::TickRecorder(const EvaluationSetup& setup, bool from_truth, LogEvaluation& out)
    : setup_(setup), battery_(setup.vehicle), out_(out) {
  out_ = LogEvaluation{};
  out_.from_truth = from_truth;
  out_.capacity_As = setup.vehicle.capacity_As();
}

void TickRecorder::record(const app::EcuApp& ecu, double t_s, double dt, double true_soc, double true_remaining_km,
                          double true_distance_km) {
  if (t_s + 1e-9 < setup_.settle_s) return;
  const auto& est = ecu.estimator();
  const auto& o = est.outputs();
  const bool have_truth = std::isfinite(true_soc);
  if (!started_) {
    model_soc_ = have_truth ? true_soc : static_cast<double>(o.soc);
    out_.initial_reference_soc = model_soc_;
    started_ = true;
  } else {
    model_soc_ -= static_cast<double>(o.model_current_A) * dt / out_.capacity_As;
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  EstimateSample e;
  e.time_s = t_s;
  e.distance_km = static_cast<double>(o.distance_km);
  e.accel_m_s2 = static_cast<double>(o.accel_m_s2);
  e.soc = static_cast<double>(o.soc);
  e.soc_valid = o.soc_valid;
  e.range_km = static_cast<double>(o.range_km);
  e.range_low_km = static_cast<double>(o.range_low_km);
  e.range_high_km = static_cast<double>(o.range_high_km);
  e.range_valid = o.range_valid;
  e.route_valid = o.route_valid;
  e.route_end_soc = static_cast<double>(o.route_end_soc);
  const auto& to_go = est.monitor(estimator::Signal::kRouteDistanceToGo);
  e.route_to_go_km = to_go.usable() ? static_cast<double>(to_go.value()) * 1e-3 : kNaN;
  const double i_model = static_cast<double>(o.model_current_A);
  const double r0 = i_model >= 0 ? setup_.vehicle.r_discharge_ohm : setup_.vehicle.r_charge_ohm;
  e.model_voltage_V = battery_.ocv_V(std::clamp(model_soc_, 0.0, 1.0)) - r0 * i_model;
  e.true_soc = have_truth ? true_soc : kNaN;
  e.true_remaining_km = true_remaining_km;
  e.true_distance_km = true_distance_km;
  out_.estimates.push_back(e);
  if (o.current_source == estimator::CurrentSource::kModel) {
    ++out_.ticks_without_measured_current;
    return;
  }
  sim::metrics::RunSample m;
  m.time_s = t_s;
  m.speed_m_s = static_cast<double>(est.monitor(estimator::Signal::kVehicleSpeed).value());
  m.battery_current_A = static_cast<double>(o.battery_current_A);
  m.predicted_current_A = i_model;
  m.battery_voltage_V = static_cast<double>(o.battery_voltage_V);
  m.motor_current_A = static_cast<double>(est.monitor(estimator::Signal::kMotorInverterCurrent).value());
  m.motor_voltage_V = m.battery_voltage_V;  // one DC link (eq. 17)
  m.predicted_soc = model_soc_;
  if (have_truth) m.true_soc = true_soc;
  out_.samples.push_back(m);
}

void TickRecorder::finish(const app::EcuApp& ecu) {
  const auto& counters = ecu.estimator().bus().regen().counters();
  out_.regen_envelope_clamps = counters.envelope_clamps;
  out_.regen_non_finite = counters.non_finite;
  out_.regen_saturations = counters.saturations;
}

Status evaluate_log(const std::string& log_path, const extract::Truth* truth, const EvaluationSetup& setup,
                    LogEvaluation& out, std::string& error) {
  hal::ReplayCanBus replay;
  hal::ReplayOptions options;
  options.max_reorder_us = hal::ReplayOptions::kDefaultMaxReorder_us;  // ticks from next_tick_us(), as busrange-ecu
  if (const Status s = replay.open(log_path, options); s != Status::kOk) {
    error = replay.reader().error();
    return s == Status::kInvalidArgument ? Status::kParseError : s;
  }
  hal::MemoryNvStorage<estimator::kNvRecordSize> nv;  // empty: each evaluation is a first power-up
  app::EcuApp ecu(setup.vehicle, setup.config, replay, nv, app::ConfigSource::kFile, setup.network);
  const std::int64_t t0 = replay.clock().now_us();
  static_cast<void>(ecu.power_up(t0));  // nothing stored: kNotFound, a first start
  if (setup.route != nullptr && ecu.estimator().set_route(*setup.route) != Status::kOk) {
    error = "the route profile has fewer than two points";
    return Status::kInvalidArgument;
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const bool truth_has_range = truth != nullptr && truth->has_true_range();
  TickRecorder recorder(setup, truth != nullptr, out);

  double speed_sq_sum = 0;
  std::size_t speed_points = 0;
  std::int64_t last_us = t0;
  // Tick times from the log: a gap is jumped, never filled tick by tick (docs/hal.md).
  for (std::int64_t t = t0;; t = replay.next_tick_us(t + app::kTickPeriod_us)) {
    replay.advance_to(t);
    const Status tick = ecu.tick(t);
    const double t_s = static_cast<double>(t - t0) * 1e-6;
    const double dt = static_cast<double>(t - last_us) * 1e-6;
    last_us = t;
    if (tick == Status::kEndOfStream) break;
    if (t_s + 1e-9 < setup.settle_s) continue;

    const auto& est = ecu.estimator();
    // The truth's time_s counts from the run's start, which is the log's first frame.
    const double truth_t = truth != nullptr ? t_s + truth->time_s.front() : 0.0;
    const double true_soc =
        truth != nullptr ? extract::interpolate(truth->time_s, truth->soc, truth_t, kTruthMargin_s) : kNaN;
    const bool have_truth = std::isfinite(true_soc);
    if (truth != nullptr && !have_truth) {
      error = truth->path + ": ends at " + std::to_string(truth->time_s.back()) + " s, before " + log_path +
              " does (" + std::to_string(t_s) + " s): not this log's truth";
      return Status::kParseError;
    }
    const double true_speed = have_truth && !truth->speed_m_s.empty()
                                  ? extract::interpolate(truth->time_s, truth->speed_m_s, truth_t, kTruthMargin_s)
                                  : 0.0;
    if (have_truth && !truth->speed_m_s.empty() && std::isfinite(true_speed) &&
        est.monitor(estimator::Signal::kVehicleSpeed).usable()) {
      const double d = true_speed - static_cast<double>(est.monitor(estimator::Signal::kVehicleSpeed).value());
      speed_sq_sum += d * d;
      ++speed_points;
    }
    const double true_remaining_km =
        have_truth && truth_has_range
            ? extract::interpolate(truth->time_s, truth->true_remaining_km, truth_t, kTruthMargin_s)
            : kNaN;
    const double true_distance_km =
        have_truth && !truth->distance_m.empty()
            ? 1e-3 * extract::interpolate(truth->time_s, truth->distance_m, truth_t, kTruthMargin_s)
            : kNaN;
    recorder.record(ecu, t_s, dt, true_soc, true_remaining_km, true_distance_km);
  }
  if (!replay.reader().error().empty()) {
    error = replay.reader().error();
    return Status::kIoError;  // a read error or a corrupt or truncated gzip stream
  }
  // Malformed lines were reported (file:line) as they were skipped; a log that had any, or
  // no frame at all, is not scored as if it were whole.
  const auto& read = replay.reader().counters();
  if (read.malformed > 0) {
    error = log_path + ": " + std::to_string(read.malformed) + " malformed line(s) (reported above)";
    return Status::kParseError;
  }
  if (read.frames == 0) {
    error = log_path + ": no CAN frames";
    return Status::kParseError;
  }
  if (speed_points > 0 && std::sqrt(speed_sq_sum / static_cast<double>(speed_points)) > kTruthSpeedMaxRms_m_s) {
    error = truth->path + ": its speed_m_s differs from the VehicleSpeed of " + log_path + " by " +
            std::to_string(std::sqrt(speed_sq_sum / static_cast<double>(speed_points))) +
            " m/s rms: not the truth of this log (--truth files go in the order of the --log files)";
    return Status::kParseError;
  }
  recorder.finish(ecu);
  return Status::kOk;
}

}  // namespace busrange::cli
