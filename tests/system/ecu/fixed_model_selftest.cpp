// The bus model in fixed point (Q14.18, model/fixed_units.hpp) on a fixed input sequence,
// hashed bit for bit. Built for the host and as a Cortex-M3 image (the arm-m3 preset, no FPU)
// run under QEMU mps2-an385; the two lines must be equal (ctest ecu_m3_fixed_bit_exact). The
// model is built at compile time (constexpr) and the inputs are integer arithmetic, so the
// image needs no double and no float at all (ctest ecu_m3_no_float_helpers checks its symbols).
//
// Built a second time with BUSRANGE_FIXED_SELFTEST_MEASURE (fixed_model_measure.elf, not
// compared): the instructions of each model step, counted with QEMU's -icount through
// SysTick as nn_measure.elf does (docs/nn.md, On the ECU), and the stack of one step.
#include <cstdint>

#include "dbc/busrange_dbc_bus.hpp"
#include "dbc/fixed_decode.hpp"
#include "firmware/model/bus_model.hpp"
#include "firmware/model/fixed_regen.hpp"
#include "firmware/model/fixed_units.hpp"
#include "firmware/numerics/fixed_coulomb_counter.hpp"
#include "tests/system/ecu/selftest_io.hpp"
#include "tests/system/ecu/selftest_measure.hpp"

namespace {

using busrange::model::ModelFixed;
using Q = ModelFixed;

constexpr busrange::VehicleParams kFixedBus = busrange::model::in_fixed_units(busrange::kXcelsiorCharge40);
static_assert(busrange::model::fits_fixed_units(kFixedBus), "the default bus fits Q14.18");
// Every parameter converted by the compiler: a conversion at run time would be soft double.
constexpr busrange::model::BusModel<ModelFixed> kBus(kFixedBus);
// PIML: the bundled network's int16 kernel with its integer rescales (model/fixed_regen.hpp).
constexpr busrange::model::BusModel<ModelFixed> kBusPiml(kFixedBus, busrange::model::fixed_piml_regen(kFixedBus));
constexpr std::int64_t kCapacity_uAs = static_cast<std::int64_t>(busrange::kXcelsiorCharge40.capacity_As() * 1e6 + 0.5);

constexpr Q kAccel(1);
constexpr Q kCoast(-0.2);
constexpr Q kBrake(-1.4);
constexpr Q kUphill(0.02);
constexpr Q kDownhill(-0.015);
constexpr Q kWind(-2);
constexpr Q kAux(6);  // kW
constexpr Q kDt(0.01);
constexpr std::int32_t kDt_us = 10000;
constexpr int kSteps = 60000;  // 10 simulated minutes

// model_selftest's drive: 60 s cycles of accelerate, cruise, coast, brake, stand, on a grade
// that changes sign every cycle, with a head wind and 6 kW of auxiliaries.
busrange::model::ModelInputs<Q> input_at(int k) {
  const int t = k % 6000;
  busrange::model::ModelInputs<Q> in;
  in.accel_m_s2 = t < 1500 ? kAccel : (t < 3000 ? Q(0) : (t < 3500 ? kCoast : (t < 4500 ? kBrake : Q(0))));
  in.grade = (k / 6000) % 2 ? kUphill : kDownhill;
  in.wind_m_s = kWind;
  in.aux_power_W = kAux;
  return in;
}

// One tick: the model, the charge, the speed that follows.
struct Drive {
  const busrange::model::BusModel<ModelFixed>& bus = kBus;
  busrange::numerics::FixedCoulombCounter<ModelFixed::kFractionBits> charge{kCapacity_uAs, 100, kCapacity_uAs / 10 * 9};
  Q speed{0};
  busrange::model::ModelOutputs<Q> out{};

  __attribute__((noinline)) void step(int k) {
    auto in = input_at(k);
    in.speed_m_s = speed;
    out = bus.step(in, charge.soc());
    charge.add(out.battery_current_A, kDt_us);
    speed = speed + out.accel_m_s2 * kDt;
    if (speed < Q(0)) speed = Q(0);
  }
};

#if !defined(BUSRANGE_FIXED_SELFTEST_MEASURE)

std::uint32_t drive_hash(const busrange::model::BusModel<ModelFixed>& bus) {
  Drive d{bus};
  std::uint32_t h = 2166136261u;
  for (int k = 0; k < kSteps; ++k) {
    d.step(k);
    h = hash_value(h, d.out.battery_current_A.raw());
    h = hash_value(h, d.out.battery_voltage_V.raw());
    h = hash_value(h, d.out.motor_torque_Nm.raw());
    h = hash_value(h, d.out.flags);
  }
  return hash_value(h, d.charge.counts());
}

// The battery current's every raw value decoded in integers into hA (dbc/fixed_decode.hpp):
// value and validity hashed.
std::uint32_t decode_hash() {
  using Meta = busrange::dbc::bus::BMS_BattCurrent::Meta::BattCurrent_A;
  constexpr busrange::dbc::FixedSignal<Meta, ModelFixed::kFractionBits> kCurrent(busrange::model::FixedUnits::kCurrent_A);
  static_assert(kCurrent.valid(), "the battery current in hA");
  std::uint32_t h = 2166136261u;
  for (std::uint32_t r = 0; r <= 0xFFFFu; ++r) {
    const auto raw = static_cast<Meta::RawType>(r);
    h = hash_value(h, kCurrent.value(raw).raw());
    h = hash_value(h, static_cast<std::int32_t>(kCurrent.validity(raw)));
  }
  return h;
}

int run() {
  busrange::numerics::reset_fixed_saturations();
  const std::uint32_t h = drive_hash(kBus);
  const std::uint32_t h_piml = drive_hash(kBusPiml);
  const std::uint32_t h_decode = decode_hash();
  const std::uint32_t saturations = busrange::numerics::fixed_saturations();
  Line().text("model-fixed-hash: ").hex(h).text(" piml: ").hex(h_piml).text(" decode: ").hex(h_decode)
      .text(" saturations: ").decimal(saturations).write();
  return saturations == 0 ? 0 : 1;
}

#else  // BUSRANGE_FIXED_SELFTEST_MEASURE: the ECU only, under qemu-system-arm -icount shift=10

volatile int g_sink = 0;

__attribute__((noinline)) void nothing(Drive&, int k) { g_sink = k; }
__attribute__((noinline)) void nops(Drive&, int k) {
  asm volatile(".rept 1000\n nop\n .endr" ::: "memory");
  g_sink = k;
}
__attribute__((noinline)) void model_step(Drive& d, int k) { d.step(k); }
Drive g_piml{kBusPiml};
__attribute__((noinline)) void piml_step(Drive&, int k) { g_piml.step(k); }
// One inference of the fixed network at a regen point varied with k.
volatile std::int32_t g_net_sink = 0;
__attribute__((noinline)) void inference(Drive&, int k) {
  const busrange::model::FixedRegenNetwork::Input x{Q::from_raw(-131072 - 37 * k), Q::from_raw(26214400 + 911 * k),
                                                    Q(0.9), Q::from_raw(196608 - 3 * k)};
  std::uint32_t saturations = 0;
  g_net_sink = busrange::model::kBundledRegenFixed.predict(x, saturations)[0].raw();
}
// One division and one root on operands like the model's (a power over a voltage sum,
// eq. 14's discriminant), varied with k so that nothing folds.
volatile std::int32_t g_raw_sink = 0;
__attribute__((noinline)) void divide(Drive&, int k) {
  g_raw_sink = (Q::from_raw(52428800 + 977 * k) / Q::from_raw(30408704 + 131 * k)).raw();
}
__attribute__((noinline)) void root(Drive&, int k) {
  g_raw_sink = busrange::numerics::sqrt(Q::from_raw(906756096 + 7919 * k)).raw();
}

using Call = void (*)(Drive&, int);

// Bytes of stack below this frame that one step wrote (the stack below painted first).
__attribute__((noinline)) std::uint32_t stack_bytes(Drive& d) {
  constexpr std::uint32_t kDepth = 2048;
  constexpr std::uint32_t kPaint = 0xA5A5A5A5u;
  std::uint32_t sp = 0;
  asm volatile("mov %0, sp" : "=r"(sp));
  auto* const low = reinterpret_cast<volatile std::uint32_t*>(sp - kDepth);
  for (std::uint32_t i = 0; i < kDepth / 4 - 4; ++i) low[i] = kPaint;  // stops 16 B below sp
  model_step(d, 0);
  std::uint32_t untouched = 0;
  while (untouched < kDepth / 4 && low[untouched] == kPaint) ++untouched;
  return kDepth - 4 * untouched;
}

int run() {
  Drive d;
  selftest::InstructionMeter meter;
  // Called through a pointer from memory, as the measured calls are, so that the overhead is theirs.
  static Call probes[] = {nothing, nops};
  const bool counts = meter.calibrate([&d](int i) { probes[0](d, i); }, [&d](int i) { probes[1](d, i); });
  Line().text("icount: ").decimal(meter.per_1000()).text(" ticks per 1000 instructions, call overhead ")
      .decimal(meter.overhead()).text(" ticks").write();
  if (!counts) {
    Line().text("SysTick does not count: run under qemu-system-arm -icount shift=10").write();
    return 1;
  }
  struct Measured {
    const char* name;
    Call call;
    int count;
  };
  const Measured calls[] = {{"model step + charge count", model_step, kSteps},
                            {"PIML model step + charge count", piml_step, kSteps},
                            {"one network inference (int16, integer rescales)", inference, 1000},
                            {"one division", divide, 1000},
                            {"one sqrt", root, 1000}};
  for (const Measured& m : calls) {
    selftest::MeanMax r;
    for (int k = 0; k < m.count; ++k) r.add(meter.instructions([&] { m.call(d, k); }));
    Line().text(m.name).text(": instructions mean ").decimal(r.mean()).text(" max ").decimal(r.max).write();
  }
  Line().text("stack of a model step: ").decimal(stack_bytes(d)).text(" B").write();
  return 0;
}

#endif

}  // namespace

#if defined(__arm__)
extern "C" int ecu_main() { return run(); }
#else
int main() { return run(); }
#endif
