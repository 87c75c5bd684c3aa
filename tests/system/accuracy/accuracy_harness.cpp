#include "tests/system/accuracy/accuracy_harness.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "hal/nv_storage.hpp"
#include "hal/replay/replay_can_bus.hpp"
#include "sim/config/estimator_config_toml.hpp"
#include "sim/config/vehicle_toml.hpp"
#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/plant/plant_toml.hpp"
#include "sim/vbus/scenarios/scenarios.hpp"

namespace busrange::accuracy {
namespace {

constexpr std::int64_t kEpoch_us = 1700000000000000;
// The app runs this far behind the plant, so that every frame stamped before its tick
// has left the sensors' reorder heap (jitter 6 sigma + 2 steps, sensor_bus.hpp).
constexpr std::int64_t kAppLag_us = 50000;
// A rest correction this long (5 blend time constants) has removed the drift before it.
constexpr double kRestResetS = 150.0;
constexpr double kSampleEvery_s = 1.0;

std::string data_path(const std::string& file, const char* folder) {
  return file.find('/') == std::string::npos ? std::string(BUSRANGE_DATA_DIR) + "/" + folder + "/" + file : file;
}

// Scores the samples (range only where a true remaining range is known).
void score(RunScore& r) {
  const double total = r.true_total_km;
  double err_sum = 0, width_sum = 0;
  std::uint64_t inside = 0;
  r.range_points = 0;
  for (const Sample& s : r.samples) {
    const double e = std::fabs(s.soc - s.true_soc);
    r.max_soc_error_pp = std::max(r.max_soc_error_pp, 100 * e);
    const double margin = 100 * (s.allowance - e);
    if (margin < r.soc_margin_pp) {
      r.soc_margin_pp = margin;
      r.allowance_at_worst_pp = 100 * s.allowance;
      r.worst_soc_t_s = s.t_s;
    }
    if (s.true_remaining_km < 0 || total <= 0 || s.distance_km < 0.1 * total) continue;
    ++r.range_points;
    const double re = (s.range_km - s.true_remaining_km) / total * 100;
    if (std::fabs(re) > r.max_range_error_pct) {
      r.max_range_error_pct = std::fabs(re);
      r.worst_range_t_s = s.t_s;
    }
    err_sum += re;
    width_sum += (s.range_high_km - s.range_low_km) / total * 100;
    if (s.range_low_km <= s.true_remaining_km && s.true_remaining_km <= s.range_high_km) ++inside;
  }
  if (!r.samples.empty()) r.final_allowance_pp = 100 * r.samples.back().allowance;
  if (r.range_points > 0) {
    r.mean_range_error_pct = err_sum / static_cast<double>(r.range_points);
    r.mean_band_width_pct = width_sum / static_cast<double>(r.range_points);
    r.band_coverage = static_cast<double>(inside) / static_cast<double>(r.range_points);
  }
}

// Keeps the drift allowance and the samples while the app runs.
class Scorer {
 public:
  Scorer(const sim::SensorParams& s, double capacity_As) : drift_(s, capacity_As) {}

  // After each app tick, with the truth at (about) that time.
  void after_tick(const app::EcuApp& ecu, double t_s, double dt, double i_batt, double i_motor, double i_aux) {
    const auto& o = ecu.estimator().outputs();
    if (o.current_source != estimator::CurrentSource::kBattery) ++fallback_ticks_;
    drift_.add(o.current_source, i_batt, i_motor, i_aux, dt);
    correcting_s_ = o.ocv_correcting ? correcting_s_ + dt : 0.0;
    if (correcting_s_ >= kRestResetS) drift_.reset();
    (void)t_s;
  }
  bool due(double t_s) {
    if (t_s + 1e-9 < next_sample_s_) return false;
    next_sample_s_ += kSampleEvery_s;
    return true;
  }
  void sample(const app::EcuApp& ecu, double t_s, double distance_m, double true_soc, double remaining_m) {
    const auto& o = ecu.estimator().outputs();
    Sample s;
    s.t_s = t_s;
    s.distance_km = distance_m * 1e-3;
    s.true_soc = true_soc;
    s.true_remaining_km = remaining_m >= 0 ? remaining_m * 1e-3 : -1;
    s.soc = o.soc;
    s.allowance = drift_.allowance();
    s.drift = drift_.drift();
    s.range_km = o.range_km;
    s.range_low_km = o.range_low_km;
    s.range_high_km = o.range_high_km;
    s.window_kWh_km = o.window_kWh_per_km;
    s.trip_kWh_km = o.trip_kWh_per_km;
    s.model_kWh_km = o.model_kWh_per_km;
    s.expected_kWh_km = o.expected_kWh_per_km;
    s.heater_on = o.heater_on ? 1 : 0;
    s.heater_remaining_kWh = o.heater_remaining_kWh;
    s.source = static_cast<int>(o.current_source);
    samples_.push_back(s);
  }
  std::vector<Sample>& samples() { return samples_; }
  std::uint64_t fallback_ticks() const { return fallback_ticks_; }

 private:
  DriftAllowance drift_;
  double correcting_s_ = 0;
  double next_sample_s_ = 1.0;  // from the first second on: the first voltage has arrived
  std::uint64_t fallback_ticks_ = 0;
  std::vector<Sample> samples_;
};

}  // namespace

sim::PlantParams load_plant(const std::string& file) {
  sim::PlantParams p;
  if (file.empty()) return p;
  std::string error;
  if (const Status st = sim::load_plant_file(data_path(file, "plant"), p, error); st != Status::kOk) {
    throw SetupError(error, st);
  }
  return p;
}

LoadedSetup load_setup(const EstimatorSetup& setup) {
  LoadedSetup s;
  std::string error;
  if (const Status st = sim::load_vehicle_file(data_path(setup.vehicle_file, "vehicles"), s.vehicle, error);
      st != Status::kOk) {
    throw SetupError(error, st);
  }
  if (const Status st = sim::load_estimator_config_file(data_path(setup.config_file, "config"), s.config, error);
      st != Status::kOk) {
    throw SetupError(error, st);
  }
  return s;
}

void DriftAllowance::add(estimator::CurrentSource src, double i_batt, double i_motor, double i_aux, double dt) {
  switch (src) {
    case estimator::CurrentSource::kBattery:
      drift_As_ += (std::fabs(s_.battery_current.offset) + std::fabs(s_.battery_current.gain_error * i_batt)) * dt;
      break;
    case estimator::CurrentSource::kInverters:
      drift_As_ += (std::fabs(s_.motor_current.offset) + std::fabs(s_.aux_current.offset) +
                    std::fabs(s_.motor_current.gain_error * i_motor) + std::fabs(s_.aux_current.gain_error * i_aux)) *
                   dt;
      break;
    case estimator::CurrentSource::kModel:
      break;  // no sensor: nothing the sensor errors explain (counted in fallback_ticks)
  }
}

RunScore run_range_streamed(const RangeRunSpec& spec, app::EstimatorTap* tap) {
  const auto wall0 = std::chrono::steady_clock::now();
  sim::DriveCycle cycle, then_cycle;
  std::string error;
  for (auto [name, out] : {std::pair{&spec.cycle, &cycle}, std::pair{&spec.then_cycle, &then_cycle}}) {
    if (name->empty()) continue;
    const Status st = sim::load_drive_cycle(std::string(BUSRANGE_DATA_DIR) + "/cycles/advisor/" + *name + ".csv",
                                            *out, error);
    if (st != Status::kOk) throw SetupError(error, st);
  }
  sim::ScenarioConfig c;
  c.plant = load_plant(spec.plant_file);
  c.seed = spec.seed;
  c.mode = sim::LogMode::kDrive;
  c.initial_soc = spec.initial_soc;
  c.epoch_us = kEpoch_us;

  StreamBus can;
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  const LoadedSetup setup = load_setup(spec.estimator);  // never the plant's parameters
  app::EcuApp ecu(setup.vehicle, setup.config, can, nv);
  ecu.set_tap(tap);
  Scorer scorer(c.plant.sensors, c.plant.vehicle.capacity_As());
  bool started = false;
  std::int64_t last_tick_us = 0;
  double total_m = -1;
  c.on_frame = [&can](const hal::CanFrame& f) { can.push(f); };
  c.on_step = [&](const sim::PlantState& s, const sim::MissionContext&, double remaining_m) {
    if (total_m < 0) total_m = remaining_m + s.distance_m;
    const std::int64_t now_us = kEpoch_us + std::llround(s.time_s * 1e6) - kAppLag_us;
    if (now_us < kEpoch_us) return;
    if (!started) {
      (void)ecu.power_up(now_us);  // empty storage: the SoC comes from the first voltage
      started = true;
      last_tick_us = now_us;
    }
    can.set_cursor(now_us);
    (void)ecu.tick(now_us);
    const double dt = static_cast<double>(now_us - last_tick_us) * 1e-6;
    last_tick_us = now_us;
    scorer.after_tick(ecu, s.time_s, dt, s.battery_current_A, s.motor_current_A, s.aux_current_A);
    if (scorer.due(s.time_s)) scorer.sample(ecu, s.time_s, s.distance_m, s.soc, remaining_m);
  };
  const sim::ScenarioResult res = sim::run_range(c, cycle, spec.layover_s, spec.then_cycle.empty() ? nullptr : &then_cycle,
                                                 spec.then_after_laps);

  RunScore r;
  r.name = spec.name;
  r.true_total_km = res.true_range_km;
  r.duration_s = res.duration_s;
  r.samples = std::move(scorer.samples());
  r.fallback_ticks = scorer.fallback_ticks();
  r.heater_W = ecu.estimator().heater().power_W();
  r.heater_steps = ecu.estimator().heater().steps();
  r.plant_heater_W = c.plant.pack.heater_W;
  score(r);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

RunScore replay_log(const std::string& name, const std::string& log_path, const std::string& truth_path,
                    const std::string& plant_file, const WarmStart* warm, const EstimatorSetup& estimator_setup) {
  const auto wall0 = std::chrono::steady_clock::now();
  const sim::PlantParams plant = load_plant(plant_file);
  const LoadedSetup setup = load_setup(estimator_setup);
  // The truth: time, SoC, distance and the currents, by column name.
  struct Row {
    double t, soc, distance, i_batt, i_motor, i_aux;
  };
  std::vector<Row> truth;
  {
    std::ifstream in(truth_path);
    if (!in) throw std::runtime_error("cannot read " + truth_path);
    std::string line;
    std::getline(in, line);
    std::unordered_map<std::string, std::size_t> col;
    {
      std::stringstream h(line);
      std::string name_;
      for (std::size_t i = 0; std::getline(h, name_, ','); ++i) col[name_] = i;
    }
    const std::size_t need[] = {col.at("time_s"), col.at("soc"), col.at("distance_m"), col.at("battery_current_A"),
                                col.at("motor_current_A"), col.at("aux_current_A")};
    std::vector<double> v;
    while (std::getline(in, line)) {
      v.clear();
      std::stringstream ls(line);
      std::string cell;
      while (std::getline(ls, cell, ',')) v.push_back(cell.empty() ? -1.0 : std::stod(cell));
      truth.push_back({v[need[0]], v[need[1]], v[need[2]], v[need[3]], v[need[4]], v[need[5]]});
    }
  }
  if (truth.empty()) throw std::runtime_error(truth_path + ": no rows");

  hal::ReplayCanBus replay;
  if (replay.open(log_path) != Status::kOk) throw std::runtime_error(log_path + ": " + replay.reader().error());
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  app::EcuApp ecu(setup.vehicle, setup.config, replay, nv);
  Scorer scorer(plant.sensors, plant.vehicle.capacity_As());
  const std::int64_t t0 = replay.clock().now_us();
  if (warm) {
    // The record of a key-off warm->off_s before the log, its SoC off the truth by a known amount.
    estimator::PersistentState ps;
    ps.soc = truth.front().soc + warm->soc_offset;
    ps.capacity_As = setup.vehicle.capacity_As();  // the nominal capacity: nothing learnt yet
    ps.saved_at_us = t0 - static_cast<std::int64_t>(warm->off_s * 1e6);
    std::array<std::uint8_t, estimator::kNvRecordSize> buf{};
    const Result<std::size_t> n = estimator::encode_nv_record(ps, buf);
    if (!n.ok() || nv.write(Span<const std::uint8_t>(buf.data(), n.value())) != Status::kOk) {
      throw std::runtime_error("cannot store the warm-start record");
    }
  }
  (void)ecu.power_up(t0);
  std::size_t row = 0;
  std::size_t sampled_row = static_cast<std::size_t>(-1);
  std::int64_t last = t0;
  for (std::int64_t t = t0;; t += app::kTickPeriod_us) {
    replay.advance_to(t);
    const Status st = ecu.tick(t);
    const double t_s = static_cast<double>(t - kEpoch_us) * 1e-6;
    while (row + 1 < truth.size() && truth[row + 1].t <= t_s + 1e-9) ++row;
    const Row& tr = truth[row];
    scorer.after_tick(ecu, t_s, static_cast<double>(t - last) * 1e-6, tr.i_batt, tr.i_motor, tr.i_aux);
    last = t;
    // Samples at the first tick of each truth row (the truth has no state between them).
    if (row != sampled_row && scorer.due(t_s)) {
      scorer.sample(ecu, t_s, tr.distance, tr.soc, -1);
      sampled_row = row;
    }
    if (st == Status::kEndOfStream) break;
  }
  RunScore r;
  r.name = name;
  r.duration_s = static_cast<double>(last - t0) * 1e-6;
  r.samples = std::move(scorer.samples());
  r.fallback_ticks = scorer.fallback_ticks();
  score(r);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

void write_samples_csv(const RunScore& s, const std::string& path, int every) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fputs("t_s,distance_km,true_soc,soc,soc_allowance,true_remaining_km,range_km,range_low_km,range_high_km,"
             "window_kWh_km,trip_kWh_km,model_kWh_km,expected_kWh_km,source,heater_on,heater_remaining_kWh\n",
             f);
  for (std::size_t i = 0; i < s.samples.size(); i += static_cast<std::size_t>(every)) {
    const Sample& x = s.samples[i];
    std::fprintf(f, "%.0f,%.3f,%.6f,%.6f,%.6f,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%d,%d,%.3f\n", x.t_s, x.distance_km,
                 x.true_soc, x.soc, x.allowance, x.true_remaining_km, x.range_km, x.range_low_km, x.range_high_km,
                 x.window_kWh_km, x.trip_kWh_km, x.model_kWh_km, x.expected_kWh_km, x.source, x.heater_on,
                 x.heater_remaining_kWh);
  }
  std::fclose(f);
}

}  // namespace busrange::accuracy
