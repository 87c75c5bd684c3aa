// The bus model in fixed point (Q14.18 in the fixed units, firmware/model/fixed_units.hpp)
// against the double model, tick by tick (issue 13).
//
// Each run feeds the same 10 ms inputs to three models:
//  - BusModel<double> on the SI parameters: the reference;
//  - BusModel<double> on the parameters in the fixed units: what Q16.16 must hold, exactly
//    (its values give each quantity's measured range; times the units it is the reference);
//  - BusModel<ModelFixed> on the same parameters, its inputs converted once per tick here.
// SoC is integrated from each model's own current: CoulombCounter<double> (10 ms) and
// FixedCoulombCounter (10,000 us), so the SoC error is the whole chain's.
//
// The runs: both bundled demo logs (the virtual bus's truth: speed, acceleration, grade,
// auxiliary power, the BMS charge limit; 0.5 s rows interpolated to 10 ms), a range run of
// CYC_UDDSHDV laps at full load from SoC 0.95 to the reserve, and for the ranges only US06 on
// an 8 % rolling hill with a 10 m/s head wind at 25 kW of auxiliaries.
//
//   fixed_model_report [--check] [--ranges]
// --check: exit 1 unless SoC stays within 0.05 pp of the double model on every tick, the
// battery current within 1 A RMS, and no Fixed operation saturated. --ranges: each
// quantity's min and max in the fixed units over all runs, with its headroom to the
// format's limit (2^13 in Q14.18).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/model/bus_model.hpp"
#include "firmware/model/fixed_regen.hpp"
#include "firmware/model/fixed_units.hpp"
#include "firmware/nn/bundled_regen.hpp"
#include "firmware/numerics/coulomb_counter.hpp"
#include "firmware/numerics/fixed_coulomb_counter.hpp"
#include "sim/cycles/drive_cycle.hpp"

namespace {

using busrange::VehicleParams;
using busrange::model::BusModel;
using busrange::model::FixedUnits;
using busrange::model::ModelFixed;
using busrange::model::ModelInputs;
using busrange::model::ModelOutputs;
using U = FixedUnits;

constexpr double kDt_s = 0.01;
constexpr std::int32_t kDt_us = 10000;

struct Tick {
  double speed_m_s, accel_m_s2, grade, wind_m_s, aux_power_W, charge_limit_A;
};

// A source of ticks: returns false at the end.
using TickSource = std::function<bool(Tick&)>;

// The truth CSV of a demo log, linearly interpolated to 10 ms.
std::vector<Tick> truth_ticks(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> column;
  {
    std::stringstream ss(line);
    std::string name;
    for (std::size_t i = 0; std::getline(ss, name, ','); ++i) column[name] = i;
  }
  const char* names[] = {"time_s", "speed_m_s", "accel_m_s2", "grade", "aux_power_W", "max_charge_current_A"};
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    std::vector<double> row;
    for (const char* n : names) row.push_back(std::stod(cells.at(column.at(n))));
    rows.push_back(row);
  }
  std::vector<Tick> ticks;
  std::size_t i = 0;
  for (double t = rows.front()[0]; t <= rows.back()[0]; t += kDt_s) {
    while (i + 2 < rows.size() && rows[i + 1][0] <= t) ++i;
    const auto& a = rows[i];
    const auto& b = rows[i + 1];
    const double w = std::min(1.0, std::max(0.0, (t - a[0]) / (b[0] - a[0])));
    auto lerp = [&](std::size_t k) { return a[k] + w * (b[k] - a[k]); };
    ticks.push_back(Tick{std::max(0.0, lerp(1)), lerp(2), lerp(3), 0.0, lerp(4), lerp(5)});
  }
  return ticks;
}

// A drive cycle at 10 ms: speed linear between its samples, the acceleration of the segment.
std::vector<Tick> cycle_ticks(const std::string& path, double aux_W, double wind, double hill_grade) {
  busrange::sim::DriveCycle cycle;
  std::string error;
  if (busrange::sim::load_drive_cycle(path, cycle, error) != busrange::Status::kOk) {
    std::fprintf(stderr, "%s\n", error.c_str());
    std::exit(2);
  }
  std::vector<Tick> ticks;
  const auto& s = cycle.samples();
  for (std::size_t i = 0; i + 1 < s.size(); ++i) {
    const double dt = s[i + 1].time_s - s[i].time_s;
    const double accel = (s[i + 1].speed_m_s - s[i].speed_m_s) / dt;
    for (double t = 0; t < dt - 1e-9; t += kDt_s) {
      const double time = s[i].time_s + t;
      const double grade = s[i].grade + hill_grade * std::sin(time / 60.0);
      ticks.push_back(Tick{s[i].speed_m_s + accel * t, accel, grade, wind, aux_W, -1.0});
    }
  }
  return ticks;
}

// min/max of a named quantity (in the fixed units).
struct Range {
  double lo = INFINITY, hi = -INFINITY;
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};
std::map<std::string, Range> g_ranges;
std::map<std::string, double> g_unit;  // SI per fixed unit, for the table

void note(const char* name, double v, double unit) {
  g_ranges[name].add(v);
  g_unit[name] = unit;
}

template <typename T>
ModelInputs<T> inputs(const Tick& k) {
  ModelInputs<T> in;
  in.speed_m_s = T(k.speed_m_s);
  in.accel_m_s2 = T(k.accel_m_s2);
  in.grade = T(k.grade);
  in.wind_m_s = T(k.wind_m_s);
  in.aux_power_W = T(k.aux_power_W / U::kPower_W);
  in.charge_limit_A = k.charge_limit_A < 0 ? T(-1) : T(k.charge_limit_A / U::kCurrent_A);
  return in;
}

void note_ranges(const VehicleParams& fu, const BusModel<double>& m, const ModelInputs<double>& in,
                 const ModelOutputs<double>& o, double soc) {
  note("speed", in.speed_m_s, 1);
  note("acceleration", in.accel_m_s2, 1);
  note("grade", in.grade, 1);
  note("aux power", in.aux_power_W, U::kPower_W);
  const auto f = m.road().forces(in.speed_m_s, in.accel_m_s2, in.grade, in.wind_m_s);
  note("inertia force", f.inertia_N, U::kForce_N);
  note("aero force", f.aero_N, U::kForce_N);
  note("rolling force", f.rolling_N, U::kForce_N);
  note("grade force", f.grade_N, U::kForce_N);
  note("requested wheel force", o.requested_wheel_force_N, U::kForce_N);
  note("wheel force", o.wheel_force_N, U::kForce_N);
  note("friction force", o.friction_force_N, U::kForce_N);
  note("wheel torque", o.wheel_torque_Nm, U::kTorque_Nm);
  note("wheel speed", o.wheel_speed_rad_s, 1);
  note("motor torque", o.motor_torque_Nm, U::kTorque_Nm);
  note("motor speed", o.motor_speed_rad_s, 1);
  note("mech power", o.mech_power_W, U::kPower_W);
  note("P_EM", o.em_power_W, U::kPower_W);
  note("inverter power", o.inverter_power_W, U::kPower_W);
  note("battery power", o.battery_power_W, U::kPower_W);
  note("battery current", o.battery_current_A, U::kCurrent_A);
  note("motor current", o.motor_current_A, U::kCurrent_A);
  note("aux current", o.aux_current_A, U::kCurrent_A);
  note("battery voltage", o.battery_voltage_V, U::kVoltage_V);
  note("OCV", o.ocv_V, U::kVoltage_V);
  note("1 / battery voltage", o.battery_voltage_V > 0 ? 1.0 / o.battery_voltage_V : 0.0, 1.0 / U::kVoltage_V);
  note("losses (each)", o.loss_machine_W, U::kPower_W);
  note("losses (each)", o.loss_inverter_W, U::kPower_W);
  note("losses (each)", o.loss_resistive_W, U::kPower_W);
  note("losses (each)", o.loss_final_drive_W, U::kPower_W);
  note("losses (each)", o.loss_wheel_radius_W, U::kPower_W);
  note("losses (each)", o.loss_friction_brake_W, U::kPower_W);
  note("regen efficiency", o.regen_efficiency, 1);
  const auto lim = m.battery().limits_at_ocv(o.ocv_V);
  note("discharge power limit", lim.max_power_W, U::kPower_W);
  note("charge power limit", lim.min_power_W, U::kPower_W);
  // Battery internals (eq. 14): the discriminant and the vertex current of the limit.
  note("OCV^2 (eq. 14)", o.ocv_V * o.ocv_V, U::kVoltage_V * U::kVoltage_V);
  const double r = o.battery_power_W >= 0 ? fu.r_discharge_ohm : fu.r_charge_ohm;
  note("4 P R0 (eq. 14)", 4 * o.battery_power_W * r, U::kVoltage_V * U::kVoltage_V);
  note("vertex current V_OC / 2 R0", o.ocv_V / (2 * fu.r_discharge_ohm), U::kCurrent_A);
  note("model SoC", soc, 1);
}

struct RunResult {
  std::string name;
  std::size_t ticks = 0;
  double hours = 0;
  double soc_start = 0, soc_end_double = 0;
  double max_soc_error_pp = 0;
  double rms_current_error_A = 0;
  double max_current_error_A = 0;
  double mean_current_error_A = 0;
  std::uint32_t saturations = 0;
};

// Runs the ticks from `soc0`; stops at the end or when the double SoC reaches `stop_soc`
// (the source repeats while `repeat`).
// piml: both models with the bundled network's int16 kernel as their regen block: the
// reference through its float boundary (QuantMlp::predict), the fixed model through the
// integer rescales (model::kBundledRegenFixed); else the efficiency table (PBM).
RunResult run(const std::string& name, const VehicleParams& si, const std::vector<Tick>& lap, double soc0,
              double stop_soc, bool repeat, bool ranges, bool piml = false) {
  using busrange::model::RegenBlock;
  const VehicleParams fu = busrange::model::in_fixed_units(si);
  const BusModel<double> ref =
      piml ? BusModel<double>(si, RegenBlock<double>(si, busrange::model::regen_network_ref<double>(
                                                             busrange::nn::kBundledRegenInt16)))
           : BusModel<double>(si);
  const BusModel<double> scaled(fu);
  ranges = ranges && !piml;  // the ranges are the table's runs
  busrange::numerics::reset_fixed_saturations();
  const BusModel<ModelFixed> fixed =
      piml ? BusModel<ModelFixed>(fu, busrange::model::fixed_piml_regen(fu)) : BusModel<ModelFixed>(fu);
  busrange::numerics::CoulombCounter<double> soc_ref(si.capacity_As(), soc0);
  busrange::numerics::FixedCoulombCounter<ModelFixed::kFractionBits> soc_fixed(soc_ref.capacity_counts(), static_cast<std::int32_t>(U::kCurrent_A),
                                                         soc_ref.counts());
  RunResult r;
  r.name = name;
  r.soc_start = soc0;
  double sum_sq = 0, sum = 0;
  for (;;) {
    bool stop = false;
    for (const Tick& k : lap) {
      const double soc_d = soc_ref.soc();
      // The reference in SI; the two others in the fixed units (inputs<>()).
      ModelInputs<double> in_si;
      in_si.speed_m_s = k.speed_m_s;
      in_si.accel_m_s2 = k.accel_m_s2;
      in_si.grade = k.grade;
      in_si.wind_m_s = k.wind_m_s;
      in_si.aux_power_W = k.aux_power_W;
      in_si.charge_limit_A = k.charge_limit_A;
      const ModelOutputs<double> o_ref = ref.step(in_si, soc_d);
      if (ranges) {
        const ModelInputs<double> in_fu = inputs<double>(k);
        note_ranges(fu, scaled, in_fu, scaled.step(in_fu, soc_d), soc_d);
      }
      const ModelOutputs<ModelFixed> o_fix = fixed.step(inputs<ModelFixed>(k), soc_fixed.soc());
      soc_ref.add(o_ref.battery_current_A, kDt_s);
      soc_fixed.add(o_fix.battery_current_A, kDt_us);
      const double e = o_fix.battery_current_A.to_double() * U::kCurrent_A - o_ref.battery_current_A;
      sum_sq += e * e;
      sum += e;
      r.max_current_error_A = std::max(r.max_current_error_A, std::abs(e));
      const double soc_err = std::abs(static_cast<double>(soc_fixed.counts() - soc_ref.counts())) /
                             static_cast<double>(soc_ref.capacity_counts()) * 100.0;
      r.max_soc_error_pp = std::max(r.max_soc_error_pp, soc_err);
      ++r.ticks;
      if (soc_ref.soc() <= stop_soc) {
        stop = true;
        break;
      }
    }
    if (stop || !repeat) break;
  }
  r.hours = static_cast<double>(r.ticks) * kDt_s / 3600.0;
  r.soc_end_double = soc_ref.soc();
  r.rms_current_error_A = std::sqrt(sum_sq / static_cast<double>(r.ticks));
  r.mean_current_error_A = sum / static_cast<double>(r.ticks);
  r.saturations = busrange::numerics::fixed_saturations();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  bool check = false, ranges = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--check") == 0) check = true;
    else if (std::strcmp(argv[i], "--ranges") == 0) ranges = true;
    else {
      std::fprintf(stderr, "usage: fixed_model_report [--check] [--ranges]\n");
      return 2;
    }
  }
  const std::string data = BUSRANGE_DATA_DIR;
  const VehicleParams bus = busrange::kXcelsiorCharge40;
  VehicleParams full = bus;
  full.payload_kg = full.max_payload_kg;

  std::vector<RunResult> results;
  const auto dyno = truth_ticks(data + "/logs/dyno_seed1_truth.csv");
  const auto drive = truth_ticks(data + "/logs/drive_cbd_seed1_truth.csv");
  results.push_back(run("dyno_seed1 (demo log)", bus, dyno, 0.85, 0.0, false, ranges));
  results.push_back(run("drive_cbd_seed1 (demo log)", bus, drive, 0.85, 0.0, false, ranges));
  const auto uddshdv = cycle_ticks(data + "/cycles/advisor/CYC_UDDSHDV.csv", bus.aux_power_W, 0.0, 0.0);
  results.push_back(run("range run: CYC_UDDSHDV laps, full load, 0.95 -> 0.10", full, uddshdv, 0.95, 0.10, true, ranges));
  results.push_back(run("PIML dyno_seed1 (demo log)", bus, dyno, 0.85, 0.0, false, ranges, true));
  results.push_back(run("PIML drive_cbd_seed1 (demo log)", bus, drive, 0.85, 0.0, false, ranges, true));
  results.push_back(run("PIML range run: CYC_UDDSHDV laps, 0.95 -> 0.10", full, uddshdv, 0.95, 0.10, true, ranges, true));
  if (ranges) {
    const auto us06 = cycle_ticks(data + "/cycles/fastsim/us06.csv", 25e3, -10.0, 0.08);
    results.push_back(run("US06, 8 % hill, 10 m/s head wind, 25 kW aux, full load", full, us06, 0.99, 0.0, false, true));
  }

  bool ok = true;
  std::printf("%-58s %9s %7s %11s %11s %11s %11s %5s\n", "run", "ticks", "hours", "SoC err pp", "I rms A",
              "I max A", "I mean A", "sat");
  for (const RunResult& r : results) {
    std::printf("%-58s %9zu %7.2f %11.5f %11.4f %11.4f %11.5f %5u\n", r.name.c_str(), r.ticks, r.hours,
                r.max_soc_error_pp, r.rms_current_error_A, r.max_current_error_A, r.mean_current_error_A,
                r.saturations);
    if (r.max_soc_error_pp > 0.05 || r.rms_current_error_A > 1.0 || r.saturations != 0) ok = false;
  }
  if (ranges) {
    const double kRange = static_cast<double>(std::int64_t{1} << (31 - ModelFixed::kFractionBits));
    std::printf("\n%-30s %12s %12s %10s %12s  (fixed units; SI = value x unit)\n", "quantity", "min", "max", "unit SI",
                "headroom");
    for (const auto& [name, range] : g_ranges) {
      const double peak = std::max(std::abs(range.lo), std::abs(range.hi));
      std::printf("%-30s %12.5f %12.5f %10g %11.0fx\n", name.c_str(), range.lo, range.hi, g_unit[name],
                  peak > 0 ? kRange / peak : INFINITY);
    }
  }
  if (check && !ok) {
    std::printf("FAIL: SoC error > 0.05 pp, current RMS error > 1 A or a saturation\n");
    return 1;
  }
  return 0;
}
