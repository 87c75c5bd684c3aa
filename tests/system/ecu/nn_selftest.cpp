// The bundled regen network (firmware/nn/bundled_regen.hpp) in float, int16 and int8 on a
// fixed grid of regen operating points: each kernel's outputs hashed bit for bit (FNV-1a
// over the float bit patterns), the integer kernels' saturations counted. Built twice, like
// model_selftest: for the host and as a Cortex-M4F image run under QEMU; the printed lines
// must be equal (ctest ecu_nn_bit_exact). The grid comes from integer arithmetic and one
// correctly rounded int -> float division per input, so both make the same inputs.
//
// Built a third time with BUSRANGE_NN_SELFTEST_MEASURE (the ECU image nn_measure.elf, not
// compared): instead of the hashes it prints the instructions per inference, counted with
// QEMU's -icount through SysTick, and the stack of one inference (docs/nn.md, On the ECU).
#include <array>
#include <cstdint>

#include "firmware/nn/bundled_regen.hpp"
#include "firmware/nn/regen_shapes.hpp"
#include "firmware/vehicle/vehicle_params.hpp"
#include "tests/system/ecu/selftest_io.hpp"
#if defined(BUSRANGE_NN_MEASURE_THESIS)
#include "thesis_weights.hpp"
#endif

namespace {

namespace nn = busrange::nn;
using Input = std::array<float, nn::BundledRegenShape::kInputs>;
static_assert(nn::BundledRegenShape::kInputs >= 3 && nn::BundledRegenShape::kInputs <= 5,
              "theta, optionally SoC and battery temperature (nn::RegenInput)");

// The grid: 25 speeds x 20 torques x 8 SoC x 5 battery temperatures = 20,000 points over
// the bundled bus's regen envelope (firmware/vehicle/vehicle_params.hpp), in integer units:
// speed 10 .. 440 rad/s; regen torque 5 .. 100 % of the machine's limit at that speed
// (1400 Nm, 160 kW); eta_EM the Willans line's at that torque (ElectricMachine::
// willans_efficiency: e |T| / (|T| + T_loss)); SoC 0.10 .. 1.00; -20 .. 40 degC.
constexpr const busrange::VehicleParams& kBus = busrange::kXcelsiorCharge40;
constexpr int kSpeeds = 25;
constexpr int kTorques = 20;
constexpr int kSocs = 8;
constexpr int kTemperatures = 5;
constexpr int kPoints = kSpeeds * kTorques * kSocs * kTemperatures;
constexpr std::int32_t kMinSpeed_crad_s = 1000;  // 0.01 rad/s
constexpr auto kMaxSpeed_crad_s = static_cast<std::int32_t>(kBus.motor_max_speed_rad_s * 100.0);
constexpr auto kMaxTorque_dNm = static_cast<std::int32_t>(kBus.motor_max_torque_Nm * 10.0);  // 0.1 Nm
// T_max = P_max / omega: in 0.1 Nm over 0.01 rad/s, P_max x 1000.
constexpr auto kMaxPowerScaled = static_cast<std::int32_t>(kBus.motor_max_power_W * 1000.0);
constexpr auto kWillansE_1e4 = static_cast<std::int32_t>(kBus.willans_efficiency * 10000.0);
constexpr auto kWillansLoss_dNm = static_cast<std::int32_t>(kBus.willans_loss_torque_Nm * 10.0);
static_assert(kMaxSpeed_crad_s == 44000 && kMaxTorque_dNm == 14000 && kMaxPowerScaled == 160000000 &&
                  kWillansE_1e4 == 9500 && kWillansLoss_dNm == 80,
              "the envelope in integer units (exact)");

Input point_at(int k) {
  const int speed_i = k % kSpeeds;
  const int torque_i = (k / kSpeeds) % kTorques;
  const int soc_i = (k / (kSpeeds * kTorques)) % kSocs;
  const int temperature_i = k / (kSpeeds * kTorques * kSocs);
  const std::int32_t speed_crad_s =
      kMinSpeed_crad_s + (kMaxSpeed_crad_s - kMinSpeed_crad_s) * speed_i / (kSpeeds - 1);
  const std::int32_t power_limit_dNm = kMaxPowerScaled / speed_crad_s;
  const std::int32_t limit_dNm = power_limit_dNm < kMaxTorque_dNm ? power_limit_dNm : kMaxTorque_dNm;
  const std::int32_t torque_abs_dNm = limit_dNm * (torque_i + 1) / kTorques;
  const std::int32_t eta_1e4 = kWillansE_1e4 * torque_abs_dNm / (torque_abs_dNm + kWillansLoss_dNm);
  const std::int32_t soc_1e4 = 1000 + 9000 * soc_i / (kSocs - 1);
  const std::int32_t temperature_cdegC = -2000 + 1500 * temperature_i;
  Input x{};
  x[nn::kRegenTorque] = static_cast<float>(-torque_abs_dNm) / 10.0f;
  x[nn::kRegenSpeed] = static_cast<float>(speed_crad_s) / 100.0f;
  x[nn::kRegenMachineEfficiency] = static_cast<float>(eta_1e4) / 10000.0f;
  // The inputs the bundled network has, as model::regen_features passes them.
  if constexpr (nn::BundledRegenShape::kInputs > nn::kRegenSoc) {
    x[nn::kRegenSoc] = static_cast<float>(soc_1e4) / 10000.0f;
  }
  if constexpr (nn::BundledRegenShape::kInputs > nn::kRegenBatteryTemperature) {
    x[nn::kRegenBatteryTemperature] = static_cast<float>(temperature_cdegC) / 100.0f;
  }
  return x;
}


#if !defined(BUSRANGE_NN_SELFTEST_MEASURE)

// One integer kernel's hash, saturations and the points with at least one.
struct QuantResult {
  std::uint32_t hash = 2166136261u;
  std::uint32_t saturations = 0;
  std::uint32_t saturated_points = 0;
};

template <typename Net>
void run_quant(const Net& net, const Input& x, QuantResult& r) {
  std::uint32_t saturations = 0;
  r.hash = hash_value(r.hash, net.predict(x, saturations)[nn::kRegenPowerOutput]);
  r.saturations += saturations;
  if (saturations != 0u) ++r.saturated_points;
}

void print_quant(const char* name, const QuantResult& r) {
  Line()
      .text(name)
      .hex(r.hash)
      .text(" saturations: ")
      .decimal(r.saturations)
      .text(" at points: ")
      .decimal(r.saturated_points)
      .write();
}

int run() {
  std::uint32_t input_hash = 2166136261u;
  std::uint32_t float_hash = 2166136261u;
  QuantResult int16;
  QuantResult int8;
  for (int k = 0; k < kPoints; ++k) {
    const Input x = point_at(k);
    for (const float v : x) input_hash = hash_value(input_hash, v);
    float_hash = hash_value(float_hash, nn::kBundledRegenFloat.predict(x)[nn::kRegenPowerOutput]);
    run_quant(nn::kBundledRegenInt16, x, int16);
    run_quant(nn::kBundledRegenInt8, x, int8);
  }
  Line().text("nn-inputs: ").decimal(static_cast<std::uint32_t>(kPoints)).text(" points, hash ").hex(input_hash).write();
  Line().text("nn-float-hash: ").hex(float_hash).write();
  print_quant("nn-int16-hash: ", int16);
  print_quant("nn-int8-hash: ", int8);
  return 0;
}

#else  // BUSRANGE_NN_SELFTEST_MEASURE: the ECU only, under qemu-system-arm -icount shift=10

static_assert(sizeof(void*) == 4, "the measuring image is for the Cortex-M4F");

// SysTick (ARMv7-M): CSR, RVR, CVR. Under -icount QEMU's clock follows the executed
// instructions, so the 24-bit down-counter counts them (a calibrated number of ticks each).
volatile std::uint32_t* const kSysTick = reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
constexpr std::uint32_t kSysTickMask = 0x00FFFFFFu;

void start_systick() {
  kSysTick[1] = kSysTickMask;  // reload
  kSysTick[2] = 0u;            // clear the current value
  kSysTick[0] = 5u;            // enable, processor clock, no interrupt
}

std::uint32_t systick_now() { return kSysTick[2]; }

using Kernel = void (*)(const Input&);
volatile float g_sink = 0.0f;
volatile std::int64_t g_acc_sink = 0;  // the output accumulator, unconverted
std::uint32_t g_saturations = 0;

__attribute__((noinline)) void infer_none(const Input& x) { g_sink = x[0]; }
__attribute__((noinline)) void infer_nops(const Input& x) {
  asm volatile(".rept 1000\n nop\n .endr" ::: "memory");
  g_sink = x[0];
}
__attribute__((noinline)) void infer_float(const Input& x) {
  g_sink = nn::kBundledRegenFloat.predict(x)[nn::kRegenPowerOutput];
}
__attribute__((noinline)) void infer_int16(const Input& x) {
  g_sink = nn::kBundledRegenInt16.predict(x, g_saturations)[nn::kRegenPowerOutput];
}
__attribute__((noinline)) void infer_int8(const Input& x) {
  g_sink = nn::kBundledRegenInt8.predict(x, g_saturations)[nn::kRegenPowerOutput];
}
// The network alone: x holds the normalised inputs (float) or, truncated, their integers.
__attribute__((noinline)) void forward_float(const Input& x) {
  g_sink = nn::kBundledRegenFloat.forward_normalised(x)[nn::kRegenPowerOutput];
}
std::array<nn::Activation, nn::BundledRegenShape::kInputs> as_quantised(const Input& x) {
  std::array<nn::Activation, nn::BundledRegenShape::kInputs> q{};
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = static_cast<nn::Activation>(x[i]);
  return q;
}
__attribute__((noinline)) void forward_int16(const Input& x) {
  g_acc_sink = nn::kBundledRegenInt16.forward_quantised(as_quantised(x), g_saturations)[0];
}
__attribute__((noinline)) void forward_int8(const Input& x) {
  g_acc_sink = nn::kBundledRegenInt8.forward_quantised(as_quantised(x), g_saturations)[0];
}

#if defined(BUSRANGE_NN_MEASURE_THESIS)
// The thesis-size network (generated weights, gen_thesis_weights.py): x's first three values.
const nn::Mlp<float, nn::RegenThesisShape> kThesis(nn::MlpParams<float, nn::RegenThesisShape>{
    {kThesisW0, kThesisW1, kThesisW2, kThesisW3, kThesisW4},
    {kThesisB0, kThesisB1, kThesisB2, kThesisB3, kThesisB4},
    0.01f,
    {{0.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 1.0f}, {1.0f}, {0.0f}}});
__attribute__((noinline)) void forward_thesis(const Input& x) {
  g_sink = kThesis.forward_normalised({x[0], x[1], x[2]})[0];
}
#endif

std::uint32_t ticks(Kernel kernel, const Input& x) {
  const std::uint32_t t0 = systick_now();
  kernel(x);
  const std::uint32_t t1 = systick_now();
  return (t0 - t1) & kSysTickMask;
}

// Bytes of stack below this function's frame that one call of `kernel` wrote: the stack
// below is painted first (nothing else runs: no interrupts are enabled).
__attribute__((noinline)) std::uint32_t stack_bytes(Kernel kernel, const Input& x) {
  constexpr std::uint32_t kDepth = 4096;
  constexpr std::uint32_t kPaint = 0xA5A5A5A5u;
  std::uint32_t sp = 0;
  asm volatile("mov %0, sp" : "=r"(sp));
  auto* const low = reinterpret_cast<volatile std::uint32_t*>(sp - kDepth);
  for (std::uint32_t i = 0; i < kDepth / 4 - 4; ++i) low[i] = kPaint;  // stops 16 B below sp
  kernel(x);
  std::uint32_t untouched = 0;
  while (untouched < kDepth / 4 && low[untouched] == kPaint) ++untouched;
  return kDepth - 4 * untouched;
}

struct Count {
  std::uint64_t sum = 0;
  std::uint32_t min = 0xFFFFFFFFu;
  std::uint32_t max = 0;
};

int run() {
  start_systick();
  const Input probe = point_at(0);
  // Calibration: ticks of an empty call (the measuring overhead) and of 1000 nops more.
  std::uint32_t overhead = 0xFFFFFFFFu;
  std::uint32_t nops = 0xFFFFFFFFu;
  for (int i = 0; i < 16; ++i) {
    const std::uint32_t e = ticks(infer_none, probe);
    const std::uint32_t n = ticks(infer_nops, probe);
    overhead = e < overhead ? e : overhead;
    nops = n < nops ? n : nops;
  }
  const std::uint32_t per_1000 = nops - overhead;  // ticks for 1000 instructions
  Line().text("icount: ").decimal(per_1000).text(" ticks per 1000 instructions, call overhead ").decimal(overhead).text(" ticks").write();
  if (per_1000 == 0u) {
    Line().text("SysTick does not count: run under qemu-system-arm -icount shift=10").write();
    return 1;
  }

  struct Measured {
    const char* name;
    Kernel kernel;
    int points;
  };
  const Measured kernels[] = {
      {"float predict", infer_float, kPoints},   {"int16 predict", infer_int16, kPoints},
      {"int8 predict", infer_int8, kPoints},     {"float forward", forward_float, kPoints},
      {"int16 forward", forward_int16, kPoints}, {"int8 forward", forward_int8, kPoints},
#if defined(BUSRANGE_NN_MEASURE_THESIS)
      // 95,400 multiply-adds an inference: a few points (the count does not depend on the
      // input), each inside SysTick's 24 bits at shift 10 (655,000 instructions).
      {"thesis float forward", forward_thesis, 8},
#endif
  };
  for (const Measured& m : kernels) {
    Count c;
    for (int k = 0; k < m.points; ++k) {
      Input x = point_at(k);
      const bool forward_only = m.kernel == forward_float || m.kernel == forward_int16 || m.kernel == forward_int8;
      if (forward_only) {  // the normalised (float) or quantised (integer) inputs
        const auto& n = nn::kBundledRegenFloat.params().normalisation;
        for (std::size_t i = 0; i < x.size(); ++i) x[i] = (x[i] - n.input_offset[i]) * n.input_scale[i];
        if (m.kernel == forward_int16) {
          std::uint32_t s = 0;
          const auto q = nn::kBundledRegenInt16.quantise(x, s);
          for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(q[i]);
        } else if (m.kernel == forward_int8) {
          std::uint32_t s = 0;
          const auto q = nn::kBundledRegenInt8.quantise(x, s);
          for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(q[i]);
        }
      }
      const std::uint32_t t = ticks(m.kernel, x);
      const std::uint32_t net = t > overhead ? t - overhead : 0u;
      const auto instructions = static_cast<std::uint32_t>((std::uint64_t{net} * 1000u + per_1000 / 2u) / per_1000);
      c.sum += instructions;
      c.min = instructions < c.min ? instructions : c.min;
      c.max = instructions > c.max ? instructions : c.max;
    }
    const auto n = static_cast<std::uint64_t>(m.points);
    const auto mean_x10 = static_cast<std::uint32_t>((c.sum * 10u + n / 2) / n);
    Line()
        .text(m.name)
        .text(": instructions mean ")
        .decimal(mean_x10 / 10u)
        .text(".")
        .decimal(mean_x10 % 10u)
        .text(" min ")
        .decimal(c.min)
        .text(" max ")
        .decimal(c.max)
        .text(", stack ")
        .decimal(stack_bytes(m.kernel, probe))
        .text(" B")
        .write();
  }
  return 0;
}

#endif

}  // namespace

#if defined(__arm__)
extern "C" int ecu_main() { return run(); }
#else
int main() { return run(); }
#endif
