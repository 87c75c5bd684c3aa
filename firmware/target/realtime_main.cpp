// ecu_realtime_m4f: the real-time configuration of the firmware on the emulated Cortex-M4F. The
// same EcuApp as ecu_app_m4f, but the 10 ms tick is driven by SysTick instead of by the log's
// clock:
//
//   - SysTick interrupts every 10 ms of the core clock (25 MHz on mps2-an386). The handler only
//     counts the period; the tick runs in the main loop (an ISR that ran the estimator would
//     block every other interrupt for the whole tick).
//   - Between ticks the core sleeps (WFE, woken by the handler's SEV).
//   - A tick during which the next SysTick came is an overrun: counted, and EcuApp::note_overrun
//     (kFaultOverrun, Est_Status TickOverrunCount). Periods that passed with no tick at all are
//     counted as missed.
//
// The CAN backend: the emulated board has no CAN controller, so SemihostReplayBus stands for it,
// paced by SysTick: before the tick at period k it queues the log's frames due by
// t0 + k x 10 ms (t0: the log's first frame), as a controller's RX FIFO would hold them; the
// frames sent go back to a host file. Under `qemu -icount` the semihosting calls take no emulated
// time, so a tick's time is the parsing of the log text and the tick itself.
//
//   qemu-system-arm -M mps2-an386 -icount shift=6,sleep=off ... -semihosting-config
//     enable=on,target=native,chardev=sh0,arg=ecu_realtime_m4f,arg=--replay,arg=LOG[,arg=--out,arg=OUT]
//     [,arg=--seconds,arg=S][,arg=--load-us,arg=N] -kernel ecu_realtime_m4f.elf
//
// --seconds: how long to run (default 3, or until the log ends); --load-us N: N us of busy work
// added to every tick, to show the overrun detection. At the end it prints the loop's figures
// (ticks, SysTick periods, overruns, missed periods, the FPGA's 100 Hz counter as an independent
// clock, the longest tick in core cycles) and the stack's high-water mark.
// Exit codes: 0 ok, 2 usage, 4 I/O.
#include <cstdint>

#include "config/ecu_config.hpp"
#include "firmware/app/ecu_app.hpp"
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

constexpr int kExitOk = 0, kExitUsage = 2, kExitIo = 4;

// SysTick (ARMv7-M): CSR, RVR, CVR. The core clock of the mps2-an386 (its SYSCLK).
volatile std::uint32_t* const kSysTick = reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
constexpr std::uint32_t kCoreClock_Hz = 25'000'000;
constexpr std::uint32_t kCyclesPerTick = kCoreClock_Hz / 1'000'000u * static_cast<std::uint32_t>(app::kTickPeriod_us);
static_assert(kCyclesPerTick - 1u <= 0x00FFFFFFu, "SysTick's reload is 24 bits");
constexpr std::uint32_t kCsrEnable = 1u, kCsrTickInt = 2u, kCsrCoreClock = 4u;
// The MPS2 FPGA's 100 Hz counter (FPGAIO CLK100HZ): a second clock to check SysTick against.
volatile std::uint32_t* const kClk100Hz = reinterpret_cast<volatile std::uint32_t*>(0x40028014u);

volatile std::uint32_t g_periods = 0;  // SysTick interrupts since the loop started

// Core cycles since the start of the current period (SysTick counts down from the reload).
std::uint32_t cycles_into_period() { return kCyclesPerTick - 1u - kSysTick[2]; }

// Busy work of `us` microseconds of core time from now (--load-us).
void busy_for_us(std::uint32_t us) {
  const std::uint64_t cycles = std::uint64_t{us} * (kCoreClock_Hz / 1'000'000u);
  const auto now = [] {
    std::uint32_t p = 0, c = 0;
    do {  // a period's wrap between the two reads: read again
      p = g_periods;
      c = cycles_into_period();
    } while (p != g_periods);
    return std::uint64_t{p} * kCyclesPerTick + c;
  };
  for (const std::uint64_t end = now() + cycles; now() < end;) {
  }
}

struct Args {
  const char* replay = nullptr;
  const char* out = "";
  std::uint32_t seconds = 3;
  std::uint32_t load_us = 0;
};

char g_command_line[256];

bool parse_number(const char* s, std::uint32_t& v) {
  v = 0;
  if (*s == '\0') return false;
  for (; *s != '\0'; ++s) {
    if (*s < '0' || *s > '9' || v > 100'000'000u) return false;
    v = v * 10u + static_cast<std::uint32_t>(*s - '0');
  }
  return true;
}

// "prog --replay LOG [--out OUT] [--seconds S] [--load-us N]" split in place at blanks.
bool parse_args(Args& a) {
  if (!target::semihost_command_line(g_command_line, sizeof g_command_line)) return false;
  const char* words[12] = {};
  const int n = target::split_words(g_command_line, words, 12);
  const auto is = target::same_text;
  for (int i = 1; i < n; i += 2) {
    if (i + 1 == n) return false;
    if (is(words[i], "--replay")) a.replay = words[i + 1];
    else if (is(words[i], "--out")) a.out = words[i + 1];
    else if (is(words[i], "--seconds")) { if (!parse_number(words[i + 1], a.seconds)) return false; }
    else if (is(words[i], "--load-us")) { if (!parse_number(words[i + 1], a.load_us)) return false; }
    else return false;
  }
  return a.replay != nullptr && a.seconds > 0u;
}

struct LoopFigures {
  std::uint32_t ticks = 0;
  std::uint32_t overruns = 0;
  std::uint32_t missed = 0;            // periods with no tick of their own
  std::uint32_t longest_cycles = 0;    // of a tick that kept to its period
};

int run() {
  Args args;
  if (!parse_args(args)) {
    target::Line().text("usage: ecu_realtime_m4f --replay LOG [--out OUT] [--seconds S] [--load-us N]").write();
    return kExitUsage;
  }
  target::UnkeptNvArea nv_area;
  busrange::hal::DualSlotNvStorage nv(nv_area, busrange::estimator::kNvRecordSize);
  target::SemihostReplayBus bus;
  if (const Status s = bus.open(args.replay, args.out); s != Status::kOk) {
    target::Line().text("ecu_realtime_m4f: ").text(args.replay).text(": ").text(busrange::to_string(s)).write();
    return kExitIo;
  }
  app::EcuApp ecu(busrange::generated::kEcuVehicle, busrange::generated::kEcuConfig, bus, nv,
                  app::ConfigSource::kGeneratedTable,
                  busrange::model::regen_network_ref<app::Scalar>(busrange::nn::kBundledRegenFloat));
  const std::int64_t t0 = bus.now_us();
  static_cast<void>(ecu.power_up(t0));  // kNotFound: a blank NV area, a first start
  const target::StackReport start_up = target::stack_report();
  target::stack_repaint();

  const std::uint32_t clk0 = *kClk100Hz;
  kSysTick[1] = kCyclesPerTick - 1u;
  kSysTick[2] = 0u;
  kSysTick[0] = kCsrEnable | kCsrTickInt | kCsrCoreClock;
  const std::uint32_t periods_to_run = args.seconds * static_cast<std::uint32_t>(1'000'000 / app::kTickPeriod_us);
  LoopFigures f;
  std::uint32_t handled = 0;
  Status s = Status::kOk;
  while (handled < periods_to_run && s != Status::kEndOfStream) {
    // Sleep until the next period: WFE, and the handler's SEV. An interrupt that comes between
    // the check and WFE sets the event register, so WFE returns at once and no period is slept
    // through. (WFI with interrupts masked around the check is the other race-free form; QEMU 7.2
    // does not wake a WFI on a masked pending interrupt.)
    while (g_periods == handled) asm volatile("wfe" ::: "memory");
    const std::uint32_t period = g_periods;
    f.missed += period - handled - 1u;
    handled = period;
    const std::int64_t t = t0 + std::int64_t{period} * app::kTickPeriod_us;
    bus.advance_to(t);
    bus.prefetch(t);  // the frames due by now into the RX queue, as a controller's FIFO holds them
    s = ecu.tick(t);
    if (args.load_us != 0u) busy_for_us(args.load_us);
    if (bus.flush() != Status::kOk) {
      target::Line().text("ecu_realtime_m4f: cannot write ").text(args.out).write();
      return kExitIo;
    }
    ++f.ticks;
    const std::uint32_t cycles = cycles_into_period();
    if (g_periods != handled) {  // the next SysTick came during this tick
      ++f.overruns;
      ecu.note_overrun();
    } else if (cycles > f.longest_cycles) {
      f.longest_cycles = cycles;
    }
  }
  kSysTick[0] = 0u;
  const std::uint32_t clk = *kClk100Hz - clk0;
  static_cast<void>(ecu.save(t0 + std::int64_t{handled} * app::kTickPeriod_us));
  const Status closed = bus.close();

  target::Line()
      .text("realtime: ticks ").decimal(f.ticks).text(" periods ").decimal(handled)
      .text(" overruns ").decimal(f.overruns).text(" missed ").decimal(f.missed)
      .text(" estimator_overruns ").decimal(ecu.estimator().counters().overrun)
      .text(" clk100hz ").decimal(clk).write();
  target::Line()
      .text("realtime: period ").decimal(kCyclesPerTick).text(" cycles, longest tick ").decimal(f.longest_cycles)
      .text(" cycles; frames ").decimal(bus.counters().frames).text(" sent ").decimal(bus.counters().sent).write();
  const target::StackReport st = target::stack_report();
  target::Line()
      .text("stack high-water ").decimal(st.used_bytes > start_up.used_bytes ? st.used_bytes : start_up.used_bytes)
      .text(" of ").decimal(st.size_bytes).text(" B; static RAM ").decimal(st.static_ram_bytes).text(" B")
      .text(st.overflowed || start_up.overflowed ? " OVERFLOW" : "").write();
  if (bus.read_failed()) return kExitIo;
  return closed == Status::kOk ? kExitOk : kExitIo;
}

}  // namespace

// The SysTick interrupt: only the period's count (the startup's vector table names it).
extern "C" void SysTick_Handler() {
  g_periods = g_periods + 1u;
  asm volatile("sev" ::: "memory");  // wakes the main loop's WFE, also one about to be entered
}

extern "C" int ecu_main() { return run(); }
