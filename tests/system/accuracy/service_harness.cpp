#include "tests/system/accuracy/service_harness.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "firmware/app/ecu_app.hpp"
#include "hal/nv_storage.hpp"
#include "sim/config/route_table_toml.hpp"
#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/scenarios/service.hpp"

namespace busrange::accuracy {
namespace {

constexpr std::int64_t kEpoch_us = 1700000000000000;
constexpr std::int64_t kAppLag_us = 50000;        // behind the plant: the sensors' reorder horizon
constexpr std::int64_t kAfterRun_us = 300000;     // the ECU runs on after the power goes
constexpr double kSampleEvery_s = 1.0;

}  // namespace

ServiceScore run_service_streamed(const ServiceRunSpec& spec) {
  const auto wall0 = std::chrono::steady_clock::now();
  sim::DriveCycle cycle, block_cycle;
  std::string error;
  const bool blocks = !spec.block_cycle.empty() && spec.day_laps.empty();
  if (blocks) {
    if (const Status st = sim::load_drive_cycle(std::string(BUSRANGE_DATA_DIR) + "/cycles/advisor/" + spec.block_cycle +
                                                    ".csv",
                                                block_cycle, error);
        st != Status::kOk) {
      throw SetupError(error, st);
    }
  }
  sim::RouteTableFile block_file, plan_file;
  if (blocks) {
    for (auto [name, file] : {std::pair{&spec.block_routes, &block_file}, std::pair{&spec.plan_routes, &plan_file}}) {
      if (const Status st = sim::load_route_table_file(std::string(BUSRANGE_DATA_DIR) + "/" + *name, *file, error);
          st != Status::kOk) {
        throw SetupError(error, st);
      }
    }
  }
  const sim::RouteTable<app::Scalar> block_table(block_file), plan_table(plan_file);
  if (const Status st = sim::load_drive_cycle(std::string(BUSRANGE_DATA_DIR) + "/cycles/advisor/" + spec.cycle + ".csv",
                                              cycle, error);
      st != Status::kOk) {
    throw SetupError(error, st);
  }
  const LoadedSetup setup = load_setup(spec.estimator);  // never the plant's parameters

  sim::ScenarioConfig c;
  c.plant = spec.plant;
  c.seed = spec.seed;
  c.mode = spec.log_mode;
  c.initial_soc = 0.95;
  c.epoch_us = kEpoch_us;
  sim::ServiceOptions o;
  const bool matrix_days = spec.day_laps.empty();
  if (matrix_days) {
    o.days = 3;
    o.day_legs = {{{&cycle, spec.learn_laps, 1}}, {{&cycle, 1, 1}}, {{&cycle, spec.check_laps, 1}}};
    o.reserve_day = 1;
    if (blocks) {
      o.days = 4;
      o.day_legs[2] = {{&cycle, 1, 1}, {&block_cycle, spec.block_laps, 2}};
      o.day_legs.push_back(o.day_legs[2]);
      o.unannounced_day = 3;
    }
  } else {
    o.days = static_cast<int>(spec.day_laps.size());
    for (const int laps : spec.day_laps) o.day_legs.push_back({{&cycle, laps, 1}});
    o.reserve_day = -1;
  }
  o.ecu_awake_while_charging = spec.ecu_awake_while_charging;
  const ServiceHooks no_hooks;
  const ServiceHooks& hooks = spec.hooks != nullptr ? *spec.hooks : no_hooks;

  StreamBus can;
  if (hooks.delivered) can.set_on_delivered(hooks.delivered);
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  std::optional<app::EcuApp> ecu;
  std::int64_t last_tick_us = 0;
  std::int64_t power_off_us = -1;  // when the bus's power went (the ECU runs on a little)
  double next_sample_s = 0;
  ServiceScore r;
  r.name = spec.name;
  r.true_soh = spec.true_soh;
  r.days.resize(static_cast<std::size_t>(o.days));
  // The plant's knee (the truth, for the score only): the highest SoC its charge curve holds
  // within 3 % of its top (the learner's flatness).
  double knee_true = 0;
  {
    const auto& curve = spec.plant.bms.charge_current_vs_soc;
    double top = 0;
    for (int i = 0; i <= 1000; ++i) top = std::max(top, curve(i * 1e-3));
    for (int i = 0; i <= 1000; ++i) {
      if (curve(i * 1e-3) >= 0.97 * top) knee_true = i * 1e-3;
    }
  }

  c.on_frame = [&](const hal::CanFrame& f) {
    if (ecu) can.push(f);  // an ECU that is off hears nothing
  };
  c.on_step = [&](const sim::PlantState& s, const sim::MissionContext& m, double) {
    const std::int64_t now_us = kEpoch_us + std::llround(s.time_s * 1e6) - kAppLag_us;
    if (m.ecu_powered && !ecu) {
      ecu.emplace(setup.vehicle, setup.config, can, nv);
      if (blocks) ecu->set_route_table(m.day == 2 ? block_table.ref() : plan_table.ref());
      const Status restored = ecu->power_up(now_us);  // kNotFound on the first morning: the SoC from the first voltage
      ++r.power_ups;
      if (hooks.powered_up) hooks.powered_up(*ecu, now_us, restored);
      last_tick_us = now_us - app::kTickPeriod_us;
      power_off_us = -1;
    }
    if (!ecu) return;
    if (!m.ecu_powered && power_off_us < 0) power_off_us = now_us;
    // Every 10 ms up to now (a coarse rest step of the plant is many ticks).
    for (std::int64_t t = last_tick_us + app::kTickPeriod_us; t <= now_us; t += app::kTickPeriod_us) {
      can.set_cursor(t);
      if (hooks.before_tick) hooks.before_tick(t);
      (void)ecu->tick(t);
      if (hooks.ticked) hooks.ticked(*ecu, t, m);
      last_tick_us = t;
      if (power_off_us >= 0 && t - power_off_us >= kAfterRun_us) break;
    }
    if (power_off_us >= 0 && last_tick_us - power_off_us >= kAfterRun_us) {
      (void)ecu->shut_down(last_tick_us);  // the power latch: saved even if the key-off frame was lost
      if (hooks.shut_down) hooks.shut_down(*ecu, last_tick_us);
      ecu.reset();
      while (can.pending() > 0) can.drop_front();
      return;
    }
    if (m.phase != sim::ServicePhase::kDuty && m.phase != sim::ServicePhase::kLayover) return;
    if (s.time_s + 1e-9 < next_sample_s) return;
    next_sample_s = s.time_s + kSampleEvery_s;
    const auto& out = ecu->estimator().outputs();
    ServiceSample x;
    x.day = m.day;
    x.t_s = s.time_s;
    x.distance_m = s.distance_m;
    x.true_soc = s.soc;
    x.soc = out.soc;
    x.soh = out.soh;
    x.range_km = out.range_km;
    x.range_low_km = out.range_low_km;
    x.range_high_km = out.range_high_km;
    x.basis = out.range_basis;
    x.soc_valid = out.soc_valid && out.range_valid;
    x.route_valid = out.route_valid;
    x.route_lookback = out.route_lookback;
    x.route_end_soc = out.route_end_soc;
    x.route_id = m.route_id;
    if (x.soc_valid && m.day >= 0 && m.day < o.days) {
      ServiceDayScore& d = r.days[static_cast<std::size_t>(m.day)];
      const double e = std::fabs(x.soc - x.true_soc);
      const double stated = out.soc_uncertainty;
      ++d.samples;
      d.max_soc_error_pp = std::max(d.max_soc_error_pp, 100 * e);
      d.max_soc_error_over_stated = std::max(d.max_soc_error_over_stated, stated > 0 ? e / stated : 1e9);
      d.min_stated_pp = std::min(d.min_stated_pp, 100 * stated);
      d.max_stated_pp = std::max(d.max_stated_pp, 100 * stated);
      d.max_soh_error = std::max(d.max_soh_error, std::fabs(x.soh - spec.true_soh));
      d.soh_end = x.soh;
      const auto& rl = ecu->estimator().resistance();
      d.r0_learnt = rl.learnt();
      d.r0_learnt_ohm = rl.r0_ohm();
      d.r0_true_ohm = spec.plant.vehicle.r_discharge_ohm * spec.plant.pack.resistance_factor_vs_temp(s.pack_temp_C);
      d.knee_learnt = ecu->estimator().charge_limit_learner().free_soc(static_cast<float>(s.pack_temp_C));
      d.knee_true = knee_true;
      if (d.samples == 1) d.knee_first = d.knee_learnt;
      d.heater_W = ecu->estimator().heater().power_W();
      d.heater_steps = ecu->estimator().heater().steps();
    }
    if (spec.keep_samples) r.samples.push_back(x);
  };
  const sim::ScenarioResult res = sim::run_service(c, o);
  if (!matrix_days) {
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    return r;
  }

  // Day 1's range truth: the distance left to where it reached the reserve.
  const sim::ServiceDay& d1 = res.days.at(1);
  double d1_start = -1, d1_end = -1;
  for (const ServiceSample& x : r.samples) {
    if (x.day != 1) continue;
    if (d1_start < 0) d1_start = x.distance_m;
    d1_end = x.distance_m;
  }
  d1_end = d1_start + d1.distance_m;  // the plant's own count of the day
  const double total_km = (d1_end - d1_start) * 1e-3;
  r.range_total_km = total_km;
  double err_sum = 0;
  std::uint64_t inside = 0;
  for (const ServiceSample& x : r.samples) {
    if (!x.soc_valid) continue;  // NotAvailable on the bus: nothing shown, nothing wrong
    if (x.day == 1 && d1.reached_reserve && total_km > 0) {
      const double driven_km = (x.distance_m - d1_start) * 1e-3;
      if (driven_km < 0.1 * total_km) continue;
      const double truth = total_km - driven_km;
      const double e = (x.range_km - truth) / total_km * 100;
      r.max_range_error_pct = std::max(r.max_range_error_pct, std::fabs(e));
      err_sum += e;
      ++r.range_points;
      if (x.range_low_km <= truth && truth <= x.range_high_km) ++inside;
    } else if (x.day == 2) {
      r.max_soc_error_after_pp = std::max(r.max_soc_error_after_pp, 100 * std::fabs(x.soc - x.true_soc));
      r.max_soh_error_after = std::max(r.max_soh_error_after, std::fabs(x.soh - spec.true_soh));
      r.soh_end = x.soh;
    }
  }
  if (r.range_points > 0) {
    r.mean_range_error_pct = err_sum / static_cast<double>(r.range_points);
    r.band_coverage = static_cast<double>(inside) / static_cast<double>(r.range_points);
  }
  if (!d1.reached_reserve) r.max_range_error_pct = 1e9;  // no range run: fails every bound
  if (blocks) {
    // The blocks: the route-end SoC against the true SoC at the day's key-off (the block's end).
    r.have_blocks = true;
    for (const int day : {2, 3}) {
      const sim::ServiceDay& d = res.days.at(static_cast<std::size_t>(day));
      double start = -1, change = -1;
      std::uint64_t points = 0;
      double worst = 0;
      for (const ServiceSample& x : r.samples) {
        if (x.day != day) continue;
        if (start < 0) start = x.distance_m;
        if (change < 0 && x.route_id == 2) change = x.distance_m;
        const double driven = x.distance_m - start;
        const bool scored = day == 2 ? driven >= 0.1 * d.distance_m : change >= 0 && x.distance_m >= change + 1000.0;
        if (!scored || !x.soc_valid) continue;
        ++points;
        // Not shown (NotAvailable: a new pass after a RouteId change, before it ends) is counted apart.
        if (!x.route_valid) {
          ++(day == 2 ? r.block_announced_unshown : r.block_unannounced_unshown);
          continue;
        }
        worst = std::max(worst, 100 * std::fabs(x.route_end_soc - d.soc_at_key_off));
      }
      if (points == 0 || (day == 2 ? r.block_announced_unshown : r.block_unannounced_unshown) * 2 > points) worst = 1e9;
      (day == 2 ? r.block_announced_points : r.block_unannounced_points) = points;
      (day == 2 ? r.block_announced_pp : r.block_unannounced_pp) = worst;
      if (day == 3) r.block_change_km = change >= 0 && start >= 0 ? (change - start) * 1e-3 : -1;
      if (day == 2) r.block_km = d.distance_m * 1e-3;
    }
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace busrange::accuracy
