#include "tools/busrange/evaluate/streamed_range.hpp"

#include <cmath>

#include "hal/nv_storage.hpp"
#include "hal/replay/queue_can_bus.hpp"
#include "sim/vbus/scenarios/scenarios.hpp"

namespace busrange::cli {
namespace {

constexpr std::int64_t kEpoch_us = 1700000000000000;
// The apps run this far behind the plant, so that every frame stamped before their tick has
// left the sensors' reorder heap (jitter 6 sigma + 2 steps, sensor_bus.hpp).
constexpr std::int64_t kAppLag_us = 50000;

}  // namespace

Status stream_range_run(const StreamedRangeSpec& spec, const EvaluationSetup& setup,
                        const model::RegenNetworkRef<app::Scalar>& network, StreamedRange& out, std::string& error) {
  out = StreamedRange{};
  if (spec.cycle.empty()) {
    error = "range run: no drive cycle";
    return Status::kInvalidArgument;
  }
  EvaluationSetup pbm_setup = setup, piml_setup = setup;
  pbm_setup.network = {};
  piml_setup.network = network;
  hal::QueueCanBus pbm_can, piml_can;
  hal::MemoryNvStorage<estimator::kNvStorageSize> pbm_nv, piml_nv;
  app::EcuApp pbm(pbm_setup.vehicle, pbm_setup.config, pbm_can, pbm_nv, app::ConfigSource::kFile, pbm_setup.network);
  app::EcuApp piml(piml_setup.vehicle, piml_setup.config, piml_can, piml_nv, app::ConfigSource::kFile,
                   piml_setup.network);
  TickRecorder pbm_rec(pbm_setup, true, out.pbm), piml_rec(piml_setup, true, out.piml);

  sim::ScenarioConfig c;
  c.plant = spec.plant;
  c.seed = spec.seed;
  c.mode = sim::LogMode::kDrive;
  c.initial_soc = spec.initial_soc;
  c.epoch_us = kEpoch_us;
  bool started = false;
  std::int64_t t0 = 0, last_us = 0;
  c.on_frame = [&](const hal::CanFrame& f) {
    pbm_can.push(f);
    piml_can.push(f);
    ++out.frames;
  };
  c.on_step = [&](const sim::PlantState& s, const sim::MissionContext&, double remaining_m) {
    const std::int64_t now_us = kEpoch_us + std::llround(s.time_s * 1e6) - kAppLag_us;
    if (now_us < kEpoch_us) return;
    if (!started) {
      static_cast<void>(pbm.power_up(now_us));  // nothing stored: kNotFound, a first start
      static_cast<void>(piml.power_up(now_us));
      started = true;
      t0 = last_us = now_us;
    }
    pbm_can.set_cursor(now_us);
    piml_can.set_cursor(now_us);
    static_cast<void>(pbm.tick(now_us));
    static_cast<void>(piml.tick(now_us));
    const double t_s = static_cast<double>(now_us - t0) * 1e-6;
    const double dt = static_cast<double>(now_us - last_us) * 1e-6;
    last_us = now_us;
    const double remaining_km = remaining_m >= 0 ? remaining_m * 1e-3 : std::nan("");
    pbm_rec.record(pbm, t_s, dt, s.soc, remaining_km, s.distance_m * 1e-3);
    piml_rec.record(piml, t_s, dt, s.soc, remaining_km, s.distance_m * 1e-3);
  };
  const sim::ScenarioResult r = sim::run_range(c, spec.cycle, spec.layover_s);
  pbm_rec.finish(pbm);
  piml_rec.finish(piml);
  out.true_range_km = r.true_range_km;
  out.duration_s = r.duration_s;
  if (!started || out.pbm.samples.empty()) {
    error = "range run: the bus did not run (is the initial SoC above the reserve?)";
    return Status::kInvalidArgument;
  }
  return Status::kOk;
}

}  // namespace busrange::cli
