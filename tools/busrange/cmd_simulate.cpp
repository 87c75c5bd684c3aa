// busrange simulate: the bus model over a drive cycle at 10 ms steps.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "tools/busrange/command.hpp"
#include "tools/busrange/options.hpp"
#include "tools/common/output_path.hpp"
#include "firmware/model/model_flags.hpp"
#include "tools/busrange/json_writer.hpp"
#include "sim/config/vehicle_toml.hpp"
#include "sim/cycles/drive_cycle.hpp"
#include "sim/simulate/simulator.hpp"
#include "tools/train/host_regen.hpp"

namespace busrange::cli {
namespace {

constexpr double kJ_per_kWh = 3.6e6;
constexpr double kM_per_mi = 1609.344;

struct SimulateArgs {
  std::string cycle;
  std::string vehicle;
  std::string trace;
  bool no_trace = false;
  double payload_kg = -1;
  double aux_kw = -1;
  double initial_soc = 0.9;
  double wind_m_s = 0.0;
  bool use_float = false;
  bool json = false;
  std::string regen = "table";
  std::string weights;
  std::string kernel;
};

std::string stem_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

void print_text(const sim::SimulationSummary& s) {
  const auto& e = s.energy;
  const double mi = s.distance_m / kM_per_mi, km = s.distance_m / 1000.0;
  const double cons = e.terminal_consumed / kJ_per_kWh, regen = e.terminal_regenerated / kJ_per_kWh;
  const double net = e.terminal_net() / kJ_per_kWh;
  std::printf("cycle %s (%s model, regen %s): %.0f s, %.3f km (%.3f mi)\n", s.cycle.c_str(), s.scalar.c_str(),
              s.regen == "network" ? "network (PIML)" : "table (PBM)", s.duration_s, km, mi);
  if (s.regen == "network") {
    std::printf("network outputs held to the envelope %u times, non-finite %u times\n", s.regen_envelope_clamps,
                s.regen_non_finite);
  }
  std::printf("energy at the battery terminals:\n");
  std::printf("  consumed     %8.3f kWh  %6.3f kWh/mi  %6.3f kWh/km\n", cons, cons / mi, cons / km);
  std::printf("  regenerated  %8.3f kWh  %6.3f kWh/mi  %6.3f kWh/km\n", regen, regen / mi, regen / km);
  std::printf("  net          %8.3f kWh  %6.3f kWh/mi  %6.3f kWh/km\n", net, net / mi, net / km);
  std::printf("SoC %.4f -> %.4f; battery %.1f..%.1f A, min %.1f V\n", s.initial_soc, s.terminal_soc,
              s.min_battery_current_A, s.max_battery_current_A, s.min_battery_voltage_V);
  std::printf("trace miss: %.1f s off the cycle (> 2 mph behind), largest shortfall %.2f m/s, "
              "traction asked %.3f kWh, delivered %.3f kWh, missed %.3f kWh\n",
              s.miss.seconds_off_cycle, s.miss.max_shortfall_m_s, s.miss.traction_asked_J / kJ_per_kWh,
              s.miss.traction_delivered_J / kJ_per_kWh, s.miss.traction_missed_J() / kJ_per_kWh);
  const double residual = e.chemical - e.losses_and_uses();
  std::printf("energy balance: cells %.4f kWh = wheel %.4f + losses %.4f + aux %.4f kWh "
              "(residual %.2e)\n",
              e.chemical / kJ_per_kWh, e.wheel / kJ_per_kWh,
              (e.losses_and_uses() - e.wheel - e.aux) / kJ_per_kWh, e.aux / kJ_per_kWh,
              e.chemical != 0 ? residual / e.chemical : 0.0);
}

void print_json(const sim::SimulationSummary& s, const std::string& trace_path) {
  const auto& e = s.energy;
  const double mi = s.distance_m / kM_per_mi, km = s.distance_m / 1000.0;
  JsonWriter j;
  j.begin()
      .str("cycle", s.cycle)
      .str("scalar", s.scalar)
      .str("regen", s.regen)
      .num("regen_envelope_clamps", static_cast<double>(s.regen_envelope_clamps))
      .num("regen_non_finite", static_cast<double>(s.regen_non_finite))
      .num("steps", static_cast<double>(s.steps))
      .num("duration_s", s.duration_s)
      .num("distance_km", km)
      .num("distance_mi", mi)
      .num("consumed_kWh", e.terminal_consumed / kJ_per_kWh)
      .num("regenerated_kWh", e.terminal_regenerated / kJ_per_kWh)
      .num("net_kWh", e.terminal_net() / kJ_per_kWh)
      .num("consumed_kWh_per_mi", e.terminal_consumed / kJ_per_kWh / mi)
      .num("regenerated_kWh_per_mi", e.terminal_regenerated / kJ_per_kWh / mi)
      .num("net_kWh_per_mi", e.terminal_net() / kJ_per_kWh / mi)
      .num("consumed_kWh_per_km", e.terminal_consumed / kJ_per_kWh / km)
      .num("regenerated_kWh_per_km", e.terminal_regenerated / kJ_per_kWh / km)
      .num("net_kWh_per_km", e.terminal_net() / kJ_per_kWh / km)
      .num("initial_soc", s.initial_soc)
      .num("terminal_soc", s.terminal_soc);
  j.begin("trace_miss")
      .num("seconds_off_cycle", s.miss.seconds_off_cycle)
      .num("max_shortfall_m_s", s.miss.max_shortfall_m_s)
      .num("traction_asked_kWh", s.miss.traction_asked_J / kJ_per_kWh)
      .num("traction_delivered_kWh", s.miss.traction_delivered_J / kJ_per_kWh)
      .num("traction_missed_kWh", s.miss.traction_missed_J() / kJ_per_kWh)
      .num("cycle_distance_km", s.miss.cycle_distance_m / 1000.0)
      .end();
  j.begin("energy_kWh")
      .num("cells", e.chemical / kJ_per_kWh)
      .num("wheel", e.wheel / kJ_per_kWh)
      .num("wheel_radius", e.wheel_radius / kJ_per_kWh)
      .num("final_drive", e.final_drive / kJ_per_kWh)
      .num("machine", e.machine / kJ_per_kWh)
      .num("inverter", e.inverter / kJ_per_kWh)
      .num("resistive", e.resistive / kJ_per_kWh)
      .num("friction_brake", e.friction_brake / kJ_per_kWh)
      .num("aux", e.aux / kJ_per_kWh)
      .end();
  j.begin("flags_seen")
      .boolean("torque_limited", s.flags_seen & model::kTorqueLimited)
      .boolean("discharge_limited", s.flags_seen & model::kDischargeLimited)
      .boolean("charge_limited", s.flags_seen & model::kChargeLimited)
      .boolean("friction_braking", s.flags_seen & model::kFrictionBraking)
      .boolean("over_speed", s.flags_seen & model::kOverSpeed)
      .boolean("soc_clamped", s.flags_seen & (model::kSocClampedLow | model::kSocClampedHigh))
      .end();
  j.str("trace", trace_path).end();
  std::printf("%s\n", j.text().c_str());
}

void run(const SimulateArgs& a) {
  sim::DriveCycle cycle;
  std::string error;
  if (const Status s = sim::load_drive_cycle(a.cycle, cycle, error); s != Status::kOk) {
    std::fprintf(stderr, "busrange simulate: %s\n", error.c_str());
    throw Exit{exit_code_for(s)};
  }
  VehicleParams vehicle = kXcelsiorCharge40;
  if (!a.vehicle.empty()) {
    if (const Status s = sim::load_vehicle_file(a.vehicle, vehicle, error); s != Status::kOk) {
      std::fprintf(stderr, "busrange simulate: %s\n", error.c_str());
      throw Exit{exit_code_for(s)};
    }
  }
  if (a.payload_kg >= 0) vehicle.payload_kg = a.payload_kg;
  if (a.aux_kw >= 0) vehicle.aux_power_W = a.aux_kw * 1000.0;
  if (const char* bad = first_invalid_field(vehicle)) {
    std::fprintf(stderr, "busrange simulate: implausible vehicle parameter %s\n", bad);
    throw Exit{kExitBadInput};
  }

  std::string trace_path;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> trace(nullptr, &std::fclose);
  if (!a.no_trace) {
    trace_path = a.trace.empty() ? stem_of(a.cycle) + "_trace.csv" : a.trace;
    if (std::string why; !output_path_is_safe(trace_path, {a.cycle, a.vehicle, a.weights}, why)) {
      std::fprintf(stderr, "busrange simulate: %s\n", why.c_str());
      throw Exit{kExitIo};
    }
    trace.reset(std::fopen(trace_path.c_str(), "w"));
    if (!trace) {
      std::fprintf(stderr, "busrange simulate: cannot write %s: %s\n", trace_path.c_str(), std::strerror(errno));
      throw Exit{kExitIo};
    }
    std::fprintf(trace.get(),
                 "time_s,cycle_speed_m_s,speed_m_s,accel_m_s2,wheel_force_N,motor_torque_Nm,"
                 "motor_speed_rad_s,p_em_W,battery_current_A,battery_voltage_V,soc\n");
  }
  sim::TraceSink sink;
  if (trace) {
    std::FILE* f = trace.get();
    sink = [f](const sim::TraceRow& r) {
      std::fprintf(f, "%.2f,%.4f,%.4f,%.5f,%.2f,%.3f,%.4f,%.1f,%.3f,%.3f,%.7f\n", r.time_s, r.cycle_speed_m_s,
                   r.speed_m_s, r.accel_m_s2, r.wheel_force_N, r.motor_torque_Nm, r.motor_speed_rad_s,
                   r.em_power_W, r.battery_current_A, r.battery_voltage_V, r.soc);
    };
  }
  sim::SimulationOptions opt;
  opt.initial_soc = a.initial_soc;
  opt.wind_m_s = a.wind_m_s;
  std::unique_ptr<train::HostRegen> network;
  train::RegenKernel bundled_kernel = train::RegenKernel::kFloat;
  if (a.regen == "piml") {
    train::RegenKernel kernel = a.use_float ? train::RegenKernel::kFloat : train::RegenKernel::kDouble;
    if (!a.kernel.empty() && !train::parse_kernel(a.kernel, kernel)) throw Exit{kExitUsage};  // CLI11 checked it
    if (!a.weights.empty()) {
      if (const Status s = train::HostRegen::load(a.weights, kernel, network, error); s != Status::kOk) {
        std::fprintf(stderr, "busrange simulate: %s\n", error.c_str());
        throw Exit{exit_code_for(s)};
      }
    }
    bundled_kernel = kernel;
  }
  const bool piml = a.regen == "piml";
  sim::SimulationSummary s;
  if (a.use_float) {
    const model::RegenNetworkRef<float> ref =
        !piml ? model::RegenNetworkRef<float>{} : network ? network->ref<float>() : train::bundled_regen_ref<float>(bundled_kernel);
    const model::RegenBlock<float> regen(vehicle, ref);
    s = sim::simulate<float>(cycle, vehicle, opt, sink, &regen);
  } else {
    const model::RegenNetworkRef<double> ref = !piml    ? model::RegenNetworkRef<double>{}
                                               : network ? network->ref<double>()
                                                         : train::bundled_regen_ref<double>(bundled_kernel);
    const model::RegenBlock<double> regen(vehicle, ref);
    s = sim::simulate<double>(cycle, vehicle, opt, sink, &regen);
  }
  if (trace && std::fflush(trace.get()) != 0) {
    std::fprintf(stderr, "busrange simulate: writing %s failed: %s\n", trace_path.c_str(), std::strerror(errno));
    throw Exit{kExitIo};
  }
  if (a.json) {
    print_json(s, trace_path);
  } else {
    print_text(s);
    if (!trace_path.empty()) std::printf("trace: %s\n", trace_path.c_str());
  }
}

void setup(CLI::App& root) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* sub = root.add_subcommand(
      "simulate", "Run the bus model over a drive cycle at 10 ms steps; print the energy summary");
  sub->add_option("--cycle", args->cycle, "Drive cycle CSV (FASTSim or ADVISOR format)")->required();
  sub->add_option("--vehicle", args->vehicle, "Vehicle TOML file (default: the built-in Xcelsior CHARGE 40)");
  sub->add_option("--payload-kg", args->payload_kg, "Passenger and load mass, kg (overrides the vehicle file)")
      ->check(finite_in(0.0, 1e5));
  sub->add_option("--aux-kw", args->aux_kw, "Auxiliary load, kW (overrides the vehicle file)")
      ->check(finite_in(0.0, 1e3));
  sub->add_option("--initial-soc", args->initial_soc, "State of charge at the start, 0..1")
      ->check(finite_in(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--wind-m-s", args->wind_m_s, "Wind along the direction of travel, m/s (tailwind > 0)")
      ->check(finite_in(-60.0, 60.0));  // beyond a hurricane's 60 m/s the road load is not a bus's
  sub->add_option("--trace", args->trace, "Trace CSV to write (default: <cycle>_trace.csv)");
  sub->add_flag("--no-trace", args->no_trace, "Do not write a trace");
  sub->add_flag("--float", args->use_float, "Run the model in float (the ECU's scalar) instead of double");
  sub->add_option("--regen", args->regen, "Regen block: table (the analytical model, PBM) or piml (a network)")
      ->check(CLI::IsMember({"table", "piml"}))
      ->capture_default_str();
  sub->add_option("--weights", args->weights, "Network weights file (.brnn, from busrange-train) for --regen piml (default: the bundled network, built in)")
      ->check(CLI::ExistingFile);
  sub->add_option("--kernel", args->kernel, "Network kernel: double, float, int16, int8 (default: the model's scalar)")
      ->check(CLI::IsMember({"double", "float", "int16", "int8"}));
  sub->add_flag("--json", args->json, "Print the summary as one JSON object");
  sub->callback([args] {
    if (args->regen != "piml" && (!args->weights.empty() || !args->kernel.empty())) {
      std::fprintf(stderr, "busrange simulate: --weights and --kernel apply to --regen piml only\n");
      throw Exit{kExitUsage};
    }
    run(*args);
  });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
