// ecu_app_m4f: the whole firmware on the emulated Cortex-M4F (QEMU mps2-an386): app::EcuApp
// with the float estimator, the bus model with the bundled regen network (PIML), the generated
// DBC code and the build's constant table of settings, on SemihostReplayBus. The loop is
// busrange-ecu --replay's, so with the same log, route and `--regen piml` the output frames
// are the same bit for bit.
// ecu_app_m3 (BUSRANGE_APP_FIXED, the arm-m3 preset: a Cortex-M3 without an FPU on mps2-an385)
// is the same program with app::FixedEcuApp: the estimator in fixed point with the network's
// integer kernel, the same as busrange-ecu --regen piml --arithmetic fixed, bit for bit:
//
//   qemu-system-arm -M mps2-an386 ... -semihosting-config enable=on,target=native,chardev=sh0,
//     arg=ecu_app_m4f,arg=--replay,arg=LOG,arg=--out,arg=OUT[,arg=--route,arg=IMAGE] -kernel ecu_app_m4f.elf
//
// LOG is a plain candump log (no gzip); IMAGE a route image (`busrange route --from CSV --image
// -o IMAGE`: the same route as busrange-ecu --route CSV). Exit codes as busrange-ecu's: 0 ok, 2 usage, 3 bad
// route, 4 I/O. At the end it prints the instructions per tick (under -icount: SysTick counts
// executed instructions; each tick's count goes to TICKS if given: --ticks TICKS, uint32 LE)
// and the stack's high-water mark (stack painting, firmware/target/startup_m4.cpp).
#include <cstdint>
#include <cstring>

#include "config/ecu_config.hpp"
#include "firmware/app/ecu_app.hpp"
#include "firmware/app/ecu_table.hpp"
#include "firmware/estimator/route_image.hpp"
#include "firmware/nn/bundled_regen.hpp"
#include "firmware/target/command_line.hpp"
#include "firmware/target/semihost_replay_bus.hpp"
#include "firmware/target/semihosting.hpp"
#include "firmware/target/stack_paint.hpp"
#include "firmware/target/text_line.hpp"
#include "firmware/target/unkept_nv_area.hpp"

namespace {

using busrange::Status;
namespace target = busrange::target;
namespace app = busrange::app;

constexpr int kExitOk = 0, kExitUsage = 2, kExitBadInput = 3, kExitIo = 4;

// The ECU's estimator with the bundled network (float; in fixed point its integer kernel),
// made by the compiler from the generated table: no double conversion runs on the ECU. EcuApp
// copies it into place. Its type has mutable members (diagnostic counters), so the compiler
// would put it in .data: 8 KB of RAM for a value only ever read. It is never written: its own
// section (.flash_const, ecu_app_m4f.ld) puts it in flash.
#if BUSRANGE_APP_FIXED
using App = app::FixedEcuApp;
constexpr const char* kName = "ecu_app_m3";
__attribute__((section(".flash_const.ecu_estimator"))) constexpr App::AppEstimator kEcuEstimator =
    app::fixed_piml_table_estimator();
#else
using App = app::EcuApp;
constexpr const char* kName = "ecu_app_m4f";
__attribute__((section(".flash_const.ecu_estimator"))) constexpr App::AppEstimator kEcuEstimator =
    app::table_estimator(busrange::model::regen_network_ref<app::Scalar>(busrange::nn::kBundledRegenFloat));
#endif
using Scalar = App::ScalarType;

struct Args {
  const char* replay = nullptr;
  const char* out = "";
  const char* route = nullptr;
  const char* ticks = nullptr;
  bool count = false;
};

char g_command_line[384];

// "prog --replay LOG --out OUT ..." split in place at blanks.
bool parse_args(Args& a) {
  if (!target::semihost_command_line(g_command_line, sizeof g_command_line)) return false;
  const char* words[16] = {};
  const int n = target::split_words(g_command_line, words, 16);
  const auto is = target::same_text;
  for (int i = 1; i < n; i += 2) {
    if (is(words[i], "--count")) {
      a.count = true;
      --i;
      continue;
    }
    if (i + 1 == n) return false;
    if (is(words[i], "--replay")) a.replay = words[i + 1];
    else if (is(words[i], "--out")) a.out = words[i + 1];
    else if (is(words[i], "--route")) a.route = words[i + 1];
    else if (is(words[i], "--ticks")) a.ticks = words[i + 1];
    else return false;
  }
  return a.replay != nullptr;
}

// The route image (firmware/estimator/route_image.hpp; `busrange route --image` writes it from
// the route CSV) straight into the estimator's profile, 128 bytes at a time: no text to parse,
// no double, no second copy of the route (in fixed point each binary32 sample is converted
// through its bits: estimator::route_sample_in).
int load_route(const char* path, App::AppEstimator& estimator) {
  const int h = target::semihost_open(path, target::kOpenReadBinary);
  if (h < 0) {
    target::Line().text(kName).text(": ").text(path).text(": cannot open").write();
    return kExitIo;
  }
  std::uint8_t buffer[128];
  busrange::estimator::RouteImageReader reader;
  estimator.begin_route();
  const auto add = [&estimator](const busrange::estimator::RouteSample<float>& s) {
    return estimator.add_route_sample(busrange::estimator::route_sample_in<Scalar>(s));
  };
  int rc = kExitOk;
  for (;;) {
    const int got = target::semihost_read(h, buffer, sizeof buffer);
    if (got < 0) rc = kExitIo;
    if (got <= 0 || !reader.feed(buffer, static_cast<std::size_t>(got), add)) break;
  }
  static_cast<void>(target::semihost_close(h));
  if (rc == kExitOk && !reader.finish()) {
    target::Line l;
    l.text(path).text(": byte ").decimal(static_cast<std::uint32_t>(reader.offset())).text(": ").text(busrange::estimator::to_string(reader.error()));
    if (reader.offset() >= busrange::estimator::kRouteImageHeaderSize && reader.point_index() < reader.points() &&
        reader.error() != busrange::estimator::RouteImageError::kCrc) {
      l.text(" (point ").decimal(static_cast<std::uint32_t>(reader.point_index())).text(")");
    }
    l.write();
    rc = kExitBadInput;
  }
  if (rc == kExitIo) target::Line().text(kName).text(": ").text(path).text(": read error").write();
  return rc;
}

// The route image into the estimator; a bad image leaves no route.
__attribute__((noinline)) int set_route(const char* path, App& ecu) {
  if (const int rc = load_route(path, ecu.estimator()); rc != kExitOk) {
    ecu.estimator().clear_route();
    return rc;
  }
  return kExitOk;
}

// Per-tick instruction counts through SysTick under -icount (0 without it).
volatile std::uint32_t* const kSysTick = reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
constexpr std::uint32_t kSysTickMask = 0x00FFFFFFu;
std::uint32_t systick_now() { return kSysTick[2]; }

__attribute__((noinline)) void empty_call() { asm volatile("" ::: "memory"); }
// 250 instructions (not 1,000: 1.5 KB of flash), called 4 times in a row to time 1,000 (the
// SysTick count of one call's 6,400 ticks can come out 1 short).
__attribute__((noinline)) void nops_call() { asm volatile(".rept 250\n nop\n .endr" ::: "memory"); }

struct TickCounter {
  std::uint32_t overhead = 0;
  std::uint32_t per_1000 = 0;  // SysTick ticks per 1000 instructions; 0: not under -icount
  std::uint64_t sum = 0;
  std::uint32_t max = 0;
  std::uint32_t count = 0;
  int file = -1;
  std::uint32_t buffer[32] = {};
  std::uint32_t buffered = 0;

  void calibrate() {
    kSysTick[1] = kSysTickMask;
    kSysTick[2] = 0u;
    kSysTick[0] = 5u;  // enable, processor clock, no interrupt
    std::uint32_t e_min = 0xFFFFFFFFu, e4_min = 0xFFFFFFFFu, n4_min = 0xFFFFFFFFu;
    for (int i = 0; i < 16; ++i) {
      std::uint32_t t0 = systick_now();
      empty_call();
      const std::uint32_t e = (t0 - systick_now()) & kSysTickMask;
      t0 = systick_now();
      empty_call();
      empty_call();
      empty_call();
      empty_call();
      const std::uint32_t e4 = (t0 - systick_now()) & kSysTickMask;
      t0 = systick_now();
      nops_call();
      nops_call();
      nops_call();
      nops_call();
      const std::uint32_t n4 = (t0 - systick_now()) & kSysTickMask;
      e_min = e < e_min ? e : e_min;
      e4_min = e4 < e4_min ? e4 : e4_min;
      n4_min = n4 < n4_min ? n4 : n4_min;
    }
    overhead = e_min;
    per_1000 = n4_min - e4_min;
  }
  void add(std::uint32_t ticks) {
    if (per_1000 == 0u) return;
    const std::uint32_t net = ticks > overhead ? ticks - overhead : 0u;
    // (net x 1000 + per_1000 / 2) / per_1000 in 32-bit divisions (no 64-bit divide on the M3).
    std::uint64_t rest = 0;
    const std::uint32_t instructions =
        busrange::numerics::fixed_detail::udiv64_32(std::uint64_t{net} * 1000u + per_1000 / 2u, per_1000, rest);
    sum += instructions;
    max = instructions > max ? instructions : max;
    ++count;
    if (file >= 0) {
      buffer[buffered++] = instructions;
      if (buffered == 32u) flush();
    }
  }
  void flush() {
    if (file >= 0 && buffered > 0u) static_cast<void>(target::semihost_write_file(file, buffer, 4u * buffered));
    buffered = 0;
  }
};

TickCounter g_counter;

int run() {
  Args args;
  if (!parse_args(args)) {
    target::Line().text("usage: ").text(kName).text(" --replay LOG [--out OUT] [--route IMAGE] [--count [--ticks FILE]]").write();
    return kExitUsage;
  }
  // The objects live in this frame (no static destructors to register): their size is in the
  // stack's high-water mark.
  target::UnkeptNvArea nv_area;
  busrange::hal::DualSlotNvStorage nv(nv_area, busrange::estimator::kNvRecordSize);
  target::SemihostReplayBus bus;
  if (args.count) {
    g_counter.calibrate();
    // -icount shift=10: 25.6 SysTick ticks an instruction. Without -icount SysTick follows
    // the host's clock and counts nothing useful.
    if (g_counter.per_1000 < 10000u) {
      target::Line().text("--count: SysTick does not count instructions; run under qemu -icount shift=10").write();
      return 1;
    }
    if (args.ticks != nullptr) g_counter.file = target::semihost_open(args.ticks, target::kOpenWriteBinary);
  }

  if (const Status s = bus.open(args.replay, args.out); s != Status::kOk) {
    target::Line().text(kName).text(": ").text(args.replay).text(": ").text(busrange::to_string(s)).write();
    return kExitIo;
  }
  // The bundled network, as busrange-ecu --regen piml (the generated table's settings); the
  // estimator was built by the compiler (kEcuEstimator), this copies it into place.
  App ecu(kEcuEstimator, app::kTableParamHash, app::ConfigSource::kGeneratedTable, bus, nv);
  std::int64_t t = bus.now_us();
  static_cast<void>(ecu.power_up(t));  // kNotFound: a blank NV area, a first start
  if (args.route != nullptr) {
    if (const int rc = set_route(args.route, ecu); rc != kExitOk) return rc;
  }
  const target::StackReport start_up = target::stack_report();
  target::stack_repaint();
  for (;;) {
    bus.advance_to(t);
    bus.prefetch(t);  // the log's text into the RX queue: not the ECU's work
    const std::uint32_t t0 = systick_now();
    const Status s = ecu.tick(t);
    const std::uint32_t t1 = systick_now();
    if (args.count) g_counter.add((t0 - t1) & kSysTickMask);
    if (bus.flush() != Status::kOk) {
      target::Line().text(kName).text(": cannot write ").text(args.out).write();
      return kExitIo;
    }
    if (s == Status::kEndOfStream) break;
    t = bus.next_tick_us(t + app::kTickPeriod_us);
  }
  static_cast<void>(ecu.save(t));
  g_counter.flush();
  if (g_counter.file >= 0) static_cast<void>(target::semihost_close(g_counter.file));
  const Status closed = bus.close();

  const auto& c = bus.counters();
  target::Line()
      .text("ticks ").decimal(static_cast<std::uint32_t>(ecu.counters().ticks))
      .text(" frames ").decimal(c.frames).text(" malformed ").decimal(c.malformed)
      .text(" sent ").decimal(c.sent).text(" inline_parses ").decimal(c.inline_parses)
      .text(" inline_flushes ").decimal(c.inline_flushes).write();
  if (args.count && g_counter.count != 0u) {
    std::uint32_t remainder = 0;
    const std::uint64_t mean_instructions = busrange::numerics::fixed_detail::udiv64_by_32(g_counter.sum, g_counter.count, remainder);
    target::Line()
        .text("instructions per tick: mean ").decimal(static_cast<std::uint32_t>(mean_instructions))
        .text(" max ").decimal(g_counter.max)
        .text(" (icount ").decimal(g_counter.per_1000).text(" ticks per 1000 instructions)").write();
  }
  const target::StackReport st = target::stack_report();
  target::Line()
      .text("stack high-water ").decimal(st.used_bytes > start_up.used_bytes ? st.used_bytes : start_up.used_bytes)
      .text(" of ").decimal(st.size_bytes)
      .text(" B (start-up ").decimal(start_up.used_bytes).text(", ticks ").decimal(st.used_bytes)
      .text("); static RAM ").decimal(st.static_ram_bytes).text(" B")
      .text(st.overflowed || start_up.overflowed ? " OVERFLOW" : "").write();
  if (bus.read_failed()) return kExitIo;
  return closed == Status::kOk ? kExitOk : kExitIo;
}

}  // namespace

extern "C" int ecu_main() { return run(); }
