// The whole estimator in fixed point (Estimator<ModelFixed>, estimator/units.hpp) with the PIML
// regen block and a route, on a synthetic drive made in integers, hashed bit for bit. Built for
// the host and as a Cortex-M3 image (the arm-m3 preset, no FPU) run under QEMU mps2-an385; the
// two lines must be equal (ctest ecu_m3_estimator_bit_exact). The estimator is built by the
// compiler (constexpr, as the ECU app's is) and copied into RAM; its inputs, route and dt are
// integers, so the image holds no float or double arithmetic (ctest ecu_m3_estimator_no_float_helpers).
//
// Built a second time with BUSRANGE_FIXED_SELFTEST_MEASURE (fixed_estimator_measure.elf): the
// instructions of each estimator step under QEMU's -icount (SysTick), as fixed_model_measure.elf.
#include <cstdint>

#include "firmware/estimator/estimator.hpp"
#include "firmware/estimator/units.hpp"
#include "firmware/model/fixed_regen.hpp"
#include "firmware/model/fixed_units.hpp"
#include "tests/system/ecu/selftest_io.hpp"
#include "tests/system/ecu/selftest_measure.hpp"

namespace {

using busrange::estimator::Estimator;
using busrange::estimator::EstimatorInputs;
using busrange::estimator::EstimatorOutputs;
using busrange::estimator::Signal;
using busrange::model::ModelFixed;
using Q = ModelFixed;

constexpr busrange::VehicleParams kBus = busrange::kXcelsiorCharge40;
// Built by the compiler: every setting converted at compile time, none at run time.
constexpr Estimator<ModelFixed> kEstimator(kBus, busrange::estimator::EstimatorConfig{},
                                           busrange::model::fixed_piml_regen(busrange::model::in_fixed_units(kBus)));
Estimator<ModelFixed> g_estimator = kEstimator;  // in RAM, copied at start-up

constexpr int kTicks = 30000;  // 5 simulated minutes of 10 ms
constexpr std::int32_t kDt_us = 10000;
constexpr Q kDt(0.01);
constexpr std::int32_t kRawPerMetre = 256;       // of 1,024 m in Q14.18
constexpr std::int32_t kRouteLength_m = 3400;    // a lap, 20 m points
constexpr std::int32_t kStartToGo_m = 20000;

// The route: 171 points every 20 m, speeds of a stop-and-go lap, a grade that changes sign.
void load_route(Estimator<ModelFixed>& e) {
  e.begin_route();
  for (std::int32_t i = 0; i * 20 <= kRouteLength_m; ++i) {
    const std::int32_t speed_raw = (4 + (i % 9)) * 262144;  // 4..12 m/s
    const std::int32_t grade_raw = ((i / 40) % 2 ? 1 : -1) * 5243;  // +-2 %
    static_cast<void>(e.add_route_sample({Q::from_raw(i * 20 * kRawPerMetre), Q::from_raw(speed_raw), Q::from_raw(grade_raw)}));
  }
}

// A 60 s cycle (accelerate, cruise, brake, stand) in raw steps: speed in m/s, currents in hA,
// voltages in daV, each fresh at its DBC-like period (speed and meter 100 ms, temperature and
// route 1 s, currents and voltage every tick).
struct Drive {
  std::int32_t speed_raw = 0;
  std::int32_t travelled_mm = 0;  // 32-bit: an int64 division is a library call on the M3

  void inputs(int k, EstimatorInputs<Q>& in) {
    const int t = k % 6000;
    const std::int32_t accel_raw = t < 1500 ? 209715 : (t < 3000 ? 0 : (t < 4000 ? -314573 : 0));  // 0.8, -1.2 m/s^2
    speed_raw += accel_raw / 100;
    if (speed_raw < 0 || t >= 4000) speed_raw = 0;
    travelled_mm += speed_raw * 10 / 262144;  // mm a tick
    const std::int32_t battery_hA_raw = t < 1500 ? 393216 : (t < 3000 ? 104858 : (t < 4000 ? -209715 : 26214));  // 150, 40, -80, 10 A
    const std::int32_t aux_hA_raw = 26214;                                                                  // 10 A
    const std::int32_t volts_raw = 57 * 262144 - battery_hA_raw / 2;                                        // 570 V - 0.05 Ohm x I
    for (auto& s : in.signals) s.fresh = false;
    in.charge_limit_A.fresh = false;
    const auto set = [&in](Signal s, std::int32_t raw, bool fresh) {
      auto& x = in[s];
      x.value = Q::from_raw(raw);
      x.fresh = fresh;
      x.valid = true;
      x.age_s = Q(0);
    };
    set(Signal::kVehicleSpeed, speed_raw, k % 10 == 0);
    set(Signal::kBatteryCurrent, battery_hA_raw, true);
    set(Signal::kBatteryVoltage, volts_raw, true);
    set(Signal::kBatteryTemperature, 25 * 262144, k % 100 == 0);
    set(Signal::kMotorInverterCurrent, battery_hA_raw - aux_hA_raw, true);
    set(Signal::kAuxInverterCurrent, aux_hA_raw, true);
    const std::int32_t to_go_m = kStartToGo_m - travelled_mm / 1000;
    set(Signal::kRouteDistanceToGo, (to_go_m > 0 ? to_go_m : 0) * kRawPerMetre, k % 100 == 0);
    set(Signal::kPackVoltage, volts_raw, k % 10 == 0);
    in.pack_abs_current_A = Q::from_raw(battery_hA_raw < 0 ? -battery_hA_raw : battery_hA_raw);
    if (k % 10 == 0) {
      in.charge_limit_A.value = Q(3);  // 300 A
      in.charge_limit_A.fresh = true;
      in.charge_limit_A.valid = true;
    }
  }
};

Drive g_drive;
EstimatorInputs<Q> g_inputs{};

__attribute__((noinline)) const EstimatorOutputs<Q>& estimator_step(int k) {
  g_drive.inputs(k, g_inputs);
  return g_estimator.step(g_inputs, kDt, kDt_us);
}

#if !defined(BUSRANGE_FIXED_SELFTEST_MEASURE)

int run() {
  busrange::numerics::reset_fixed_saturations();
  load_route(g_estimator);
  std::uint32_t h = 2166136261u;
  for (int k = 0; k < kTicks; ++k) {
    const EstimatorOutputs<Q>& o = estimator_step(k);
    h = hash_value(h, o.soc.raw());
    h = hash_value(h, o.model_current_A.raw());
    h = hash_value(h, o.range_km.raw());
    h = hash_value(h, o.consumed_kWh.raw());
    h = hash_value(h, o.distance_km.raw());
    h = hash_value(h, o.route_end_soc.raw());
    h = hash_value(h, o.faults);
  }
  const EstimatorOutputs<Q>& o = g_estimator.outputs();
  const std::uint32_t saturations = busrange::numerics::fixed_saturations();
  // The plausibility of the run, in raw steps: 0.9 km or more driven, a range, a route end.
  const bool plausible = o.distance_km.raw() > 235929 && o.range_km.raw() > 0 && o.route_valid;
  Line().text("estimator-fixed-hash: ").hex(h).text(" soc_raw: ").decimal(static_cast<std::uint32_t>(o.soc.raw()))
      .text(" range_raw: ").decimal(static_cast<std::uint32_t>(o.range_km.raw())).text(" saturations: ").decimal(saturations)
      .text(plausible ? " plausible" : " implausible").write();
  return saturations == 0 && plausible ? 0 : 1;
}

#else  // BUSRANGE_FIXED_SELFTEST_MEASURE: the ECU only, under qemu-system-arm -icount shift=10

volatile int g_sink = 0;

int run() {
  selftest::InstructionMeter meter;
  const bool counts = meter.calibrate([](int i) { g_sink = i; },
                                      [](int i) {
                                        asm volatile(".rept 1000\n nop\n .endr" ::: "memory");
                                        g_sink = i;
                                      });
  if (!counts) {
    Line().text("SysTick does not count: run under qemu-system-arm -icount shift=10").write();
    return 1;
  }
  load_route(g_estimator);
  selftest::MeanMax steps;
  for (int k = 0; k < kTicks; ++k) steps.add(meter.instructions([k] { static_cast<void>(estimator_step(k)); }));
  Line().text("estimator step (PIML, route): instructions mean ").decimal(steps.mean()).text(" max ").decimal(steps.max)
      .text(" saturations ").decimal(busrange::numerics::fixed_saturations()).write();
  return 0;
}

#endif

}  // namespace

#if defined(__arm__)
extern "C" int ecu_main() { return run(); }
#else
int main() { return run(); }
#endif
