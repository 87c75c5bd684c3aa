// busrange-ecu: runs the firmware application (firmware/app) on Linux.
//   --can IFACE   SocketCAN; ticks paced by the real clock; outputs to the bus
//   --replay LOG  a candump log in virtual time: each tick follows the log's clock, as
//                 fast as possible
//   --out LOG     write the output frames to a candump log instead of the bus
//   --nv FILE     the non-volatile store (SoC record); read at start, written at key-off,
//                 every minute and at exit; two alternating slots in FILE (power-fail safe)
//   --route CSV   a route profile: lines "distance_m,speed_m_s,grade" (# comments)
//   --routes F    a route table and block (TOML, data/routes/; sim/config/route_table_toml.hpp):
//                 Route_Command.RouteId picks the route, the look-ahead runs to the block's end
//   --vehicle F   the vehicle's datasheet values (TOML, data/vehicles/; docs/config.md)
//   --config F    the estimator's settings (TOML, data/config/); without these two, the
//                 build's own (the constant table generated from the default files). Est_Version
//                 carries the hash of what was loaded
//   --regen piml [--weights F] [--kernel K]  the regen block's network (PIML; docs/nn.md;
//                 default the bundled one) instead of the vehicle's efficiency table (PBM)
//   --arithmetic fixed  the estimator in fixed point (Q14.18, the Cortex-M3's build: docs/numerics.md)
//                 instead of float; with --regen piml the bundled network's integer kernel; one
//                 --route only (no --routes, --weights, --kernel). --arithmetic double: the
//                 reference build (with --kernel int16: the fixed one's weights, de-quantised)
//   --json        a summary on stdout at the end
// Exit codes: tools/common/exit_code.hpp (the README's table); --replay of a log without one
// valid frame (empty, blank or all malformed) is 3, with no NV record written.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "config/ecu_config.hpp"
#include "firmware/app/ecu_app.hpp"
#include "firmware/model/fixed_regen.hpp"
#include "firmware/estimator/config.hpp"
#include "hal/linux/file_nv_area.hpp"
#include "hal/nv/dual_slot_nv_storage.hpp"
#include "hal/linux/socketcan_bus.hpp"
#include "hal/log/candump_writer.hpp"
#include "hal/nv_storage.hpp"
#include "hal/replay/replay_can_bus.hpp"
#include "sim/config/estimator_config_toml.hpp"
#include "sim/config/route_table_toml.hpp"
#include "sim/config/vehicle_toml.hpp"
#include "tools/common/exit_code.hpp"
#include "tools/common/output_path.hpp"
#include "tools/common/route_file.hpp"
#include "tools/train/host_regen.hpp"

namespace {

using namespace busrange::cli;  // the exit codes

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

using busrange::Status;
namespace hal = busrange::hal;

// Receives from one bus, sends to a candump log: --can with --out.
class LogOutputBus final : public hal::CanBus {
 public:
  LogOutputBus(hal::CanBus& in, hal::CandumpWriter& out) : in_(in), out_(out) {}

 private:
  Status do_send(const hal::CanFrame& f) override { return out_.write(f, "can0"); }
  Status do_receive(hal::CanFrame& f, std::uint32_t timeout_us) override { return in_.receive(f, timeout_us); }
  Status do_set_filters(busrange::Span<const hal::CanFilter> filters) override { return in_.set_filters(filters); }
  std::uint32_t do_frames_lost() const override { return in_.frames_lost(); }  // the socket's kernel drops
  hal::CanBus& in_;
  hal::CandumpWriter& out_;
};

// An NvStorage that holds nothing: without --nv every start is a first start.
class NoNvStorage final : public hal::NvStorage {
  Status do_read(busrange::Span<std::uint8_t>, std::size_t&) override { return Status::kNotFound; }
  Status do_write(busrange::Span<const std::uint8_t>) override { return Status::kOk; }
};

int load_route(const std::string& path, busrange::estimator::RouteProfile& route) {
  std::string error;
  const Status s = busrange::cli::read_route_file(path, route, error);
  if (s == Status::kOk) return kExitOk;
  std::cerr << (s == Status::kParseError ? "" : "busrange-ecu: ") << error << "\n";
  return exit_code_for(s);
}

struct Summary {
  std::string mode;
  double wall_s = 0;
  double virtual_s = 0;
  double max_tick_us = 0;
  // --can: the socket's kernel drops (SO_RXQ_OVFL) and the period from one tick's start to
  // the next (1 us bins up to 1 s; the last bin holds the longer ones).
  std::uint32_t kernel_drops = 0;
  std::vector<std::uint32_t> period_us;
  std::uint64_t periods = 0;
  double max_period_us = 0;
  // The smallest period with at least p of the periods at or below it (nearest rank).
  double period_percentile(double p) const {
    if (periods == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(periods)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < period_us.size(); ++i) {
      seen += period_us[i];
      if (seen >= std::max<std::uint64_t>(rank, 1)) return static_cast<double>(i);
    }
    return static_cast<double>(period_us.size() - 1);
  }
};

// A value of the estimator in SI (Fixed: times its unit) as a double, for printing.
template <typename T>
double si(T v, double unit = 1.0) {
  if constexpr (std::is_floating_point_v<T>) {
    static_cast<void>(unit);
    return static_cast<double>(v);
  } else {
    return v.to_double() * unit;
  }
}

// The route into the app's estimator: the float one takes the profile; the others (fixed, and
// the double reference) its binary32 samples as the ECU's route image holds them
// (estimator::route_sample_in), so the host and the M3 predict from the same raw values.
// Returns kOk or the refusal, `why` said.
template <typename App>
Status set_app_route(App& app, const busrange::estimator::RouteProfile& route, std::string& why) {
  using S = typename App::ScalarType;
  why = "route refused by the estimator";
  if constexpr (std::is_same_v<S, float>) {
    return app.estimator().set_route(route);
  } else {
    std::vector<busrange::estimator::RouteSample<float>> samples(route.size);
    if (const Status s = busrange::estimator::to_samples(route, samples.data()); s != Status::kOk) return s;
    app.estimator().begin_route();
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const Status s = app.estimator().add_route_sample(busrange::estimator::route_sample_in<S>(samples[i]));
      if (s != Status::kOk) {
        app.estimator().clear_route();
        why = "point " + std::to_string(i + 1) + ": refused by the estimator";
        if constexpr (!std::is_floating_point_v<S>) {
          why += " (in fixed point a route holds below 8,388 km from its first point)";
        }
        return s;
      }
    }
    return Status::kOk;
  }
}

template <typename App>
void print_json(const App& app, const Summary& s) {
  using S = typename App::ScalarType;
  using U = busrange::estimator::EstimatorUnits<S>;
  const auto& o = app.estimator().outputs();
  const auto& c = app.counters();
  const auto& f = app.estimator().counters();
  const auto& regen = app.estimator().bus().regen();  // which block, and what it could not trust
  // What was learnt of this bus (the pack's temperature picks the knee's band; 25 degC without one).
  const auto& est = app.estimator();
  const auto& temp = est.monitor(busrange::estimator::Signal::kBatteryTemperature);
  const double knee = si(est.charge_limit_learner().free_soc(temp.usable() ? temp.value() : S(25)));
  char r0[32] = "null";  // not learnt: the datasheet's is in use
  if (est.resistance().learnt()) {
    std::snprintf(r0, sizeof r0, "%.4f", 1e3 * si(est.resistance().r0_ohm(), U::kResistance_ohm));
  }
  std::uint32_t saturations = 0;
  if constexpr (!std::is_floating_point_v<S>) saturations = busrange::numerics::fixed_saturations();
  std::uint64_t stale = 0, range = 0, jump = 0;
  for (const auto& per : f.signal) {
    stale += per[0];
    range += per[1];
    jump += per[2];
  }
  std::printf(
      "{\"mode\": \"%s\", \"ticks\": %llu, \"virtual_s\": %.3f, \"wall_s\": %.3f, \"max_tick_us\": %.1f,\n"
      " \"frames_received\": %llu, \"frames_unknown\": %llu, \"frames_dropped\": %llu, \"frames_remote\": %llu, \"frames_error\": %llu, \"decode_errors\": %u, \"frames_sent\": %llu,"
      " \"send_errors\": %u, \"nv_writes\": %u, \"nv_errors\": %u,\n"
      " \"soc\": %.6f, \"soc_model\": %.6f, \"soh\": %.4f, \"current_source\": \"%s\",\n"
      " \"r0_learnt_mohm\": %s, \"heater_W\": %.0f, \"heater_learnt\": %s, \"bms_knee_soc\": %.4f,\n"
      " \"consumed_kWh\": %.3f, \"regenerated_kWh\": %.3f, \"distance_km\": %.3f, \"trip_kWh_per_km\": %.4f,"
      " \"window_kWh_per_km\": %.4f,\n"
      " \"range_km\": %.2f, \"range_low_km\": %.2f, \"range_high_km\": %.2f,"
      " \"route_valid\": %s, \"route_end_soc\": %.4f, \"route_can_complete\": %s,\n"
      " \"faults\": %u, \"stale_count\": %llu, \"range_count\": %llu, \"jump_count\": %llu,"
      " \"time_backwards_count\": %u, \"time_gap_count\": %u, \"overrun_count\": %u, \"fallback_count\": %u,\n"
      " \"param_hash\": \"0x%08x\", \"config_source\": %u,\n"
      " \"regen\": \"%s\", \"regen_envelope_clamps\": %u, \"regen_non_finite\": %u, \"regen_saturations\": %u,\n"
      " \"kernel_drops\": %u, \"tick_period_p50_us\": %.0f, \"tick_period_p99_us\": %.0f, \"tick_period_max_us\": %.0f,"
      " \"max_frame_age_us\": %lld,\n"
      " \"arithmetic\": \"%s\", \"fixed_saturations\": %u}\n",
      s.mode.c_str(), static_cast<unsigned long long>(c.ticks), s.virtual_s, s.wall_s, s.max_tick_us,
      static_cast<unsigned long long>(c.frames_received), static_cast<unsigned long long>(c.frames_unknown),
      static_cast<unsigned long long>(c.frames_dropped), static_cast<unsigned long long>(c.frames_remote),
      static_cast<unsigned long long>(c.frames_error), c.decode_errors, static_cast<unsigned long long>(c.frames_sent), c.send_errors, c.nv_writes, c.nv_errors,
      si(o.soc), si(o.soc_model), si(o.soh), busrange::estimator::to_string(o.current_source), r0,
      si(est.heater().power_W(), U::kPower_W), est.heater().learnt() ? "true" : "false", knee, si(o.consumed_kWh),
      si(o.regenerated_kWh), si(o.distance_km), si(o.trip_kWh_per_km), si(o.window_kWh_per_km), si(o.range_km),
      si(o.range_low_km), si(o.range_high_km), o.route_valid ? "true" : "false", si(o.route_end_soc),
      o.route_can_complete ? "true" : "false", o.faults, static_cast<unsigned long long>(stale),
      static_cast<unsigned long long>(range), static_cast<unsigned long long>(jump), f.time_backwards, f.time_gaps, f.overrun,
      f.current_fallback, static_cast<unsigned>(app.param_hash()), static_cast<unsigned>(app.config_source()),
      regen.mode() == busrange::model::RegenMode::kNetwork ? "network" : "table", regen.counters().envelope_clamps,
      regen.counters().non_finite, regen.counters().saturations, s.kernel_drops, s.period_percentile(0.5),
      s.period_percentile(0.99), s.max_period_us, static_cast<long long>(c.max_frame_age_us),
      std::is_same_v<S, float> ? "float" : (std::is_same_v<S, double> ? "double" : "fixed"), saturations);
}

std::int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

static int run(int argc, char** argv) {  // main, with the exit code before stdout is flushed
  CLI::App cli{"busrange-ecu: the range estimator's 10 ms task on Linux (SocketCAN or a replayed candump log)"};
  std::string can_iface, replay_log, out_log, nv_path, route_path, routes_path, vehicle_path, config_path;
  std::string regen = "table", weights_path, kernel_name, arithmetic = "float";
  bool json = false;
  auto* can_opt = cli.add_option("--can", can_iface, "SocketCAN interface (e.g. vcan0); real-time ticks");
  auto* replay_opt = cli.add_option("--replay", replay_log, "candump -L log (.gz ok) replayed in virtual time");
  can_opt->excludes(replay_opt);
  cli.add_option("--out", out_log, "write output frames to this candump log instead of the bus");
  cli.add_option("--nv", nv_path, "non-volatile store file (the SoC record)");
  cli.add_option("--route", route_path, "route profile CSV: distance_m,speed_m_s,grade");
  cli.add_option("--routes", routes_path, "route table and block (TOML, data/routes/): RouteId picks the route");
  cli.add_option("--vehicle", vehicle_path, "vehicle TOML file (data/vehicles/); default: the build's");
  cli.add_option("--config", config_path, "estimator configuration TOML (data/config/); default: the build's");
  cli.add_option("--regen", regen, "regen block: table (the vehicle's efficiency table, PBM) or piml (a network)")
      ->check(CLI::IsMember({"table", "piml"}))
      ->capture_default_str();
  cli.add_option("--weights", weights_path,
                 "network weights file (.brnn) for --regen piml (default: the bundled network, built in)");
  cli.add_option("--kernel", kernel_name, "network kernel: float (default), double, int16, int8")
      ->check(CLI::IsMember({"double", "float", "int16", "int8"}));
  cli.add_option("--arithmetic", arithmetic,
                 "the estimator's arithmetic: float, fixed (Q14.18 integers, the Cortex-M3 build's) or double "
                 "(the reference)")
      ->check(CLI::IsMember({"float", "fixed", "double"}))
      ->capture_default_str();
  cli.add_flag("--json", json, "print a JSON summary on stdout");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  if (can_iface.empty() == replay_log.empty()) {
    std::cerr << "busrange-ecu: give exactly one of --can IFACE or --replay LOG (see --help)\n";
    return kExitUsage;
  }

  // The outputs never destroy an input (the NV store is written with a rename, which would
  // also replace a device node by a regular file).
  for (const std::string& output : {out_log, nv_path}) {
    if (std::string why;
        !output_path_is_safe(output, {replay_log, route_path, routes_path, weights_path, vehicle_path, config_path}, why)) {
      std::cerr << "busrange-ecu: " << why << "\n";
      return kExitIo;
    }
  }
  if (!nv_path.empty() && nv_path == out_log) {
    std::cerr << "busrange-ecu: " << nv_path << " given as both --nv and --out\n";
    return kExitUsage;
  }

  // The vehicle and the estimator's settings: the files given, else the build's own (the
  // constant table generated from the default files, as on the ECU).
  busrange::VehicleParams vehicle = busrange::generated::kEcuVehicle;
  busrange::estimator::EstimatorConfig config = busrange::generated::kEcuConfig;
  auto config_source = busrange::app::ConfigSource::kGeneratedTable;
  if (!vehicle_path.empty() || !config_path.empty()) {
    std::string error;
    Status s = Status::kOk;
    if (!vehicle_path.empty()) s = busrange::sim::load_vehicle_file(vehicle_path, vehicle, error);
    if (s == Status::kOk && !config_path.empty()) {
      config = busrange::estimator::EstimatorConfig{};  // a file's missing keys keep the defaults
      s = busrange::sim::load_estimator_config_file(config_path, config, error);
    }
    if (s != Status::kOk) {
      std::cerr << error << "\n";  // the loaders name the file, line and key
      return exit_code_for(s);
    }
    config_source = busrange::app::ConfigSource::kFile;
  }

  // The regen block's network (PIML): a weights file (kept alive for the app's life) or the
  // bundled one built in.
  if (regen != "piml" && (!weights_path.empty() || !kernel_name.empty())) {
    std::cerr << "busrange-ecu: --weights and --kernel go with --regen piml\n";
    return kExitUsage;
  }
  const bool fixed = arithmetic == "fixed";
  if (fixed && (!weights_path.empty() || !kernel_name.empty())) {
    std::cerr << "busrange-ecu: --arithmetic fixed runs the bundled network's integer kernel: "
                 "no --weights or --kernel\n";
    return kExitUsage;
  }
  if (arithmetic != "float" && !routes_path.empty()) {
    std::cerr << "busrange-ecu: --routes (a route table, loaded in float) goes with --arithmetic float\n";
    return kExitUsage;
  }
  std::unique_ptr<busrange::train::HostRegen> network;
  busrange::model::RegenNetworkRef<busrange::app::Scalar> network_ref{};
  busrange::model::RegenNetworkRef<double> network_ref_double{};
  if (regen == "piml") {
    busrange::train::RegenKernel kernel = busrange::train::RegenKernel::kFloat;
    if (!kernel_name.empty()) static_cast<void>(busrange::train::parse_kernel(kernel_name, kernel));  // CLI11 checked
    if (weights_path.empty()) {
      network_ref = busrange::train::bundled_regen_ref<busrange::app::Scalar>(kernel);
      network_ref_double = busrange::train::bundled_regen_ref<double>(kernel);
    } else {
      std::string error;
      if (const Status s = busrange::train::HostRegen::load(weights_path, kernel, network, error); s != Status::kOk) {
        std::cerr << "busrange-ecu: " << error << "\n";  // the loader names the file
        return exit_code_for(s);
      }
      network_ref = network->ref<busrange::app::Scalar>();
      network_ref_double = network->ref<double>();
    }
  }

  busrange::estimator::RouteProfile route;
  if (!route_path.empty()) {
    if (const int rc = load_route(route_path, route); rc != kExitOk) return rc;
  }
  if (!route_path.empty() && !routes_path.empty()) {
    std::cerr << "busrange-ecu: give one of --route CSV or --routes TABLE\n";
    return kExitUsage;
  }
  busrange::sim::RouteTable<busrange::app::Scalar> route_table;
  if (!routes_path.empty()) {
    busrange::sim::RouteTableFile file;
    std::string error;
    if (const Status s = busrange::sim::load_route_table_file(routes_path, file, error); s != Status::kOk) {
      std::cerr << error << "\n";  // the loader names the file and line
      return exit_code_for(s);
    }
    route_table.assign(file);
  }
  // --nv: two alternating slots in one file, each in its own 4 KiB page (power-fail safe).
  std::optional<hal::FileNvArea> file_nv;
  std::optional<hal::DualSlotNvStorage> slot_nv;
  NoNvStorage no_nv;
  if (!nv_path.empty()) {
    file_nv.emplace(nv_path, 2 * hal::kFileNvSlotStride);
    slot_nv.emplace(*file_nv, 256);
  }
  hal::NvStorage& nv = slot_nv ? static_cast<hal::NvStorage&>(*slot_nv) : no_nv;

  hal::CandumpWriter writer;
  if (!out_log.empty()) {
    if (writer.open(out_log) != Status::kOk) {
      std::cerr << "busrange-ecu: " << writer.error() << "\n";  // the writer names the file
      return kExitIo;
    }
  }

  Summary summary;
  const auto wall_start = std::chrono::steady_clock::now();
  // The app in the arithmetic asked for, on `bus` (the replay or the socket).
  const auto make_float_app = [&](hal::CanBus& bus) {
    return busrange::app::EcuApp(vehicle, config, bus, nv, config_source, network_ref);
  };
  std::unique_ptr<busrange::app::FixedAppEstimator> fixed_estimator;
  if (fixed) {
    using busrange::model::ModelFixed;
    const busrange::VehicleParams fu = busrange::model::in_fixed_units(vehicle);
    const busrange::model::RegenBlock<ModelFixed> block =
        regen == "piml" ? busrange::model::fixed_piml_regen(fu) : busrange::model::RegenBlock<ModelFixed>(fu);
    fixed_estimator = std::make_unique<busrange::app::FixedAppEstimator>(
        vehicle, busrange::app::dbc_estimator_config(config), block);
  }
  const auto make_fixed_app = [&](hal::CanBus& bus) {
    const std::uint32_t hash = busrange::estimator::loaded_hash(vehicle, busrange::app::dbc_estimator_config(config));
    return busrange::app::FixedEcuApp(*fixed_estimator, hash, config_source, bus, nv);
  };
  const auto make_double_app = [&](hal::CanBus& bus) {
    return busrange::app::DoubleEcuApp(vehicle, config, bus, nv, config_source, network_ref_double);
  };
  const auto run_app = [&](auto make_app) -> int {
    const auto finish = [&](auto& app, std::int64_t now_us) {
      if (app.save(now_us) != Status::kOk) std::cerr << nv_path << ": " << (file_nv ? file_nv->error() : "") << "\n";
      if (writer.is_open() && writer.close() != Status::kOk) {
        std::cerr << "busrange-ecu: " << writer.error() << "\n";  // the writer names the file
        return kExitIo;
      }
      summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
      if (json) print_json(app, summary);
      return kExitOk;
    };
    // Power-up: every NV result leaves a working app (kNotFound: a first start); the route was
    // checked point by point when it was loaded, so the estimator takes it.
    const auto start_app = [&](auto& app, std::int64_t now_us) {
      const Status s = app.power_up(now_us);
      if (s == Status::kParseError) std::cerr << nv_path << ": stored record unusable; SoC from the first voltage\n";
      if (s == Status::kIoError) std::cerr << nv_path << ": " << file_nv->error() << "\n";
      if (std::string why; route.size >= 2 && set_app_route(app, route, why) != Status::kOk) {
        std::cerr << route_path << ": " << why << "\n";
        return false;
      }
      if constexpr (std::is_same_v<decltype(app), busrange::app::EcuApp&>) {  // refused for the others above
        if (!routes_path.empty()) app.set_route_table(route_table.ref());
      }
      return true;
    };

    if (!replay_log.empty()) {
      summary.mode = "replay";
      hal::ReplayCanBus replay;
      hal::ReplayOptions options;
      if (writer.is_open()) options.transmit_log = &writer;
      options.max_gap_us = busrange::app::kMaxTickGap_us;
      options.max_reorder_us = hal::ReplayOptions::kDefaultMaxReorder_us;  // ticks from next_tick_us()
      const Status s = replay.open(replay_log, options);
      if (s != Status::kOk) {
        std::cerr << "busrange-ecu: " << replay.reader().error() << "\n";  // the reader names the file
        return exit_code_for(s);  // kNotFound, kIoError: 4
      }
      auto app = make_app(replay);
      const std::int64_t t0 = replay.clock().now_us();
      std::int64_t t = t0;
      if (!start_app(app, t)) return kExitBadInput;
      while (!g_stop) {
        replay.advance_to(t);
        if (app.tick(t) == Status::kEndOfStream) break;
        // A gap in the log (more than 60 s) or its time going back: the next tick is at the
        // log's next frame, never filled tick by tick (counted and flagged by the estimator).
        t = replay.next_tick_us(t + busrange::app::kTickPeriod_us);
      }
      if (!replay.reader().error().empty()) {
        // A read error (a truncated or corrupt gzip) ended the replay: what was written so far
        // is flushed and closed, and the exit code is the I/O error's.
        std::cerr << "busrange-ecu: " << replay.reader().error() << "\n";  // the reader names file and line
        summary.virtual_s = static_cast<double>(t - t0) * 1e-6;
        static_cast<void>(finish(app, t));  // kExitIo at most, which this is already
        return kExitIo;
      }
      summary.virtual_s = static_cast<double>(t - t0) * 1e-6;
      // A log without one frame (empty, blank or every line malformed) gave nothing to estimate
      // from: exit 3, and no NV record saved (it would hold the defaults, SoC 0.5) and no --json
      // summary (the "SoC 0.5, range 141 km" of no data). Whatever --out holds is closed.
      if (replay.reader().counters().frames == 0) {
        const auto& c = replay.reader().counters();
        std::cerr << "busrange-ecu: " << replay_log << ": no CAN frames in the log (" << c.lines << " lines, "
                  << c.malformed << " malformed): nothing to estimate from\n";
        if (writer.is_open()) static_cast<void>(writer.close());
        return kExitBadInput;
      }
      return finish(app, t);
    }

    summary.mode = "can";
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    hal::SocketCanBus can;
    if (can.open(can_iface) != Status::kOk) {
      std::cerr << can_iface << ": " << can.error() << "\n";
      return kExitIo;
    }
    LogOutputBus to_log(can, writer);
    hal::CanBus& bus = writer.is_open() ? static_cast<hal::CanBus&>(to_log) : can;
    auto app = make_app(bus);
    if (!start_app(app, wall_us())) return kExitBadInput;
    const auto period = std::chrono::microseconds(busrange::app::kTickPeriod_us);
    auto next = std::chrono::steady_clock::now();
    std::int64_t last_save_us = wall_us();
    const std::int64_t t0 = last_save_us;
    summary.period_us.assign(1'000'001, 0);
    std::optional<std::chrono::steady_clock::time_point> last_begin;
    while (!g_stop) {
      const auto begin = std::chrono::steady_clock::now();
      if (last_begin) {
        const double p_us = std::chrono::duration<double, std::micro>(begin - *last_begin).count();
        const auto bin = static_cast<std::size_t>(std::min(std::max(p_us, 0.0), 1e6) + 0.5);
        ++summary.period_us[std::min(bin, summary.period_us.size() - 1)];
        ++summary.periods;
        summary.max_period_us = std::max(summary.max_period_us, p_us);
      }
      last_begin = begin;
      const std::int64_t now = wall_us();  // wall time: the NV stamp must survive a power cycle
      // A live bus has no end of stream; receive errors are counted in app.counters().
      static_cast<void>(app.tick(now));
      summary.kernel_drops = can.kernel_drops();
      const double took_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin).count();
      if (took_us > static_cast<double>(busrange::app::kTickPeriod_us)) app.note_overrun();
      if (took_us > summary.max_tick_us) summary.max_tick_us = took_us;
      if (now - last_save_us > 60'000'000) {
        // Counted in app.counters().nv_errors (and in --json); said once here.
        if (app.save(now) != Status::kOk && app.counters().nv_errors == 1) {
          std::cerr << nv_path << ": cannot write the NV record: " << (file_nv ? file_nv->error() : "") << "\n";
        }
        last_save_us = now;
      }
      next += period;
      std::this_thread::sleep_until(next);
    }
    summary.virtual_s = static_cast<double>(wall_us() - t0) * 1e-6;
    return finish(app, wall_us());
  };
  if (fixed) return run_app(make_fixed_app);
  return arithmetic == "double" ? run_app(make_double_app) : run_app(make_float_app);
}

int main(int argc, char** argv) { return with_stdout_flushed(run(argc, argv)); }
