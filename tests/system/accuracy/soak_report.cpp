// soak_report: service days of the virtual bus through the firmware app, in virtual time
// (issue 16, the soak). Streamed (sim::run_service into run_service_streamed, service_harness.hpp):
// no log on disk, a week in constant memory.
//
//   soak_report [--days N] [--seed S] [--laps L] [--check]
//
// The bus is the matrix's draw of seed S (plant_draw.hpp; 1 by default: an unseen bus, the
// estimator at its defaults with the nominal vehicle file). N service days (default 7), each
// L laps of CYC_OCC (default 8) with layovers, key-off, the depot rest and charge with the ECU
// awake (KeyState 4), the night; then one lap on the morning after the last night, so that the
// last NV record is restored too. At every power-up a new EcuApp restores the NV record that
// the previous one saved at key-off / shut_down (a real ECU's RAM is gone).
//
// What it checks (--check: exit 1 unless all hold):
//  - charge: the capacity learner's integer charge counter (CapacityLearner, uAs since its
//    last OCV point; in the NV record across key-offs) equals, at every tick, the exact
//    integer sum of what the app received: the last BMS_BattCurrent raw value x the tick's
//    dt, (raw - 32000) x dt_us / 20 uAs (0.05 A a bit, offset -1600 A), summed since the
//    window's OCV point. So no tick is lost, doubled or rounded off in the sum (before
//    CoulombCounter::measured_counts the float count was 1 uAs high in a quarter of the ticks:
//    +0.9 As a day), and the NV round trip is exact: after each power-up the restored counter
//    equals the sum at the previous shut-down. A window starts at an OCV point (the counter
//    is then 0); the sum is taken from the first one on (the first morning's SoC comes from
//    the first voltage). Ticks on which the app counted no battery current (its sender
//    silent: 50 ms after each power-up, and after key-off, when only Body_Status is sent)
//    count the estimator's fallback current; they are reported apart, and one with the
//    sender not silent fails.
//  - memory: no heap allocation inside any EcuApp::tick (tests/support/allocation_counter);
//    the process's peak RSS (getrusage) and the heap malloc holds (mallinfo2) at the end of
//    the last day equal their values at the end of the first day (with N >= 2) or, with
//    N = 1, after the first hour of ticks.
//  - faults: the run is clean, so no fault bit in any tick's outputs and no fault counter
//    (range, jump, time backwards or gap, overrun, non-finite, dropped or erroneous frames,
//    NV errors) other than what the input justifies: a
//    stale signal whose sender has been silent for 3 cycle times (less a tick), the current
//    fallback with the battery current so, a speed gap with the speed so. Senders fall silent
//    in a clean service day: with the key off only Body_Status is sent (the ECU runs 0.3 s
//    on), on the charger only the BMS and the pack meter, and after each power-up the first
//    frames come 50 ms later (the harness's ECU hears the bus from its power-up on; the
//    sensors' reorder horizon). The bus is the virtual bus's clean one (LogMode::kDyno: no
//    drops, gaps or jitter).
//  - SoC and SoH on every day, over the samples the bus shows: max |SoC - true| <= 1 pp (the
//    matrix's bound, matrix_report.cpp, for one draw) and <= the estimator's stated
//    uncertainty (soc_uncertainty) at every sample; |SoH - true SoH| <= 0.02 (the matrix's),
//    on day 1 (nothing learnt before its depot charge) <= 0.10 (capacity.prior_sigma).
//
// CI runs one day (ctest soak_one_day, label soak); the week: 
//   build/host-release/tests/system/accuracy/soak_report --days 7 --check
// Figures: docs/figures.md (The soak). Exit codes: 0 ok, 1 a check failed (--check), 2 usage,
// 3/4 a setup file malformed/missing.
#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <malloc.h>
#include <sys/resource.h>

#include "dbc/busrange_dbc_bus.hpp"
#include "tests/support/allocation_counter.hpp"
#include "tests/system/accuracy/plant_draw.hpp"
#include "tests/system/accuracy/service_harness.hpp"
#include "tools/common/exit_code.hpp"

using namespace busrange;
using namespace busrange::accuracy;

namespace {

constexpr double kSocBound_pp = 1.0;     // matrix_report: day-2 SoC error p90 <= 1 pp
constexpr double kSohBound = 0.02;       // matrix_report: |SoH - true| p90 <= 0.02
constexpr double kSohPriorBound = 0.10;  // day 1, nothing learnt yet: capacity.prior_sigma
constexpr std::int32_t kRawOffset = 32000;  // BattCurrent_A: -1600 A / 0.05 A

struct Args {
  int days = 7;
  std::uint64_t seed = 1;
  int laps = 8;
  bool check = false;
};

int usage(const char* msg) {
  std::fprintf(stderr, "soak_report: %s\nusage: soak_report [--days N] [--seed S] [--laps L] [--check]\n", msg);
  return 2;
}

// Peak RSS (getrusage, kB) and the heap malloc holds from the system (mallinfo2: the main
// arena and the mmapped blocks, bytes): the heap's figure is exact, RSS counts pages as the
// kernel syncs its counters (a few pages either way between two reads).
long peak_rss_kB() {
  rusage u{};
  return getrusage(RUSAGE_SELF, &u) == 0 ? u.ru_maxrss : 0;
}
long heap_bytes() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<long>(m.arena + m.hblkhd);
}

// kB of a /proc/self/status field (VmHWM, VmRSS); 0 if absent.
long status_kB(const char* field) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return 0;
  char line[256];
  long v = 0;
  const std::size_t n = std::strlen(field);
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, field, n) == 0 && line[n] == ':') v = std::strtol(line + n + 1, nullptr, 10);
  }
  std::fclose(f);
  return v;
}

// The exact charge of one tick in uAs: (raw - 32000) x 0.05 A x dt_us, rounded half away
// from zero (as numerics::CoulombCounter::measured_counts rounds; written out here, not called).
std::int64_t exact_uAs(std::int32_t raw, std::int64_t dt_us) {
  const std::int64_t n = static_cast<std::int64_t>(raw - kRawOffset) * dt_us;  // x 1/20 uAs
  return n >= 0 ? (n + 10) / 20 : -((-n + 10) / 20);
}

// Each input signal's message (the one source of its frames) and cycle time.
struct Source {
  estimator::Signal signal;
  std::uint32_t id;
  std::int64_t cycle_us;
};
template <typename M>
constexpr Source source(estimator::Signal s) {
  return {s, M::kId, static_cast<std::int64_t>(M::kCycleTime_ms) * 1000};
}
namespace b = dbc::bus;
using estimator::Signal;
constexpr Source kSources[] = {
    source<b::VehicleSpeed>(Signal::kVehicleSpeed),
    source<b::BMS_BattCurrent>(Signal::kBatteryCurrent),
    source<b::DcDc_Voltage>(Signal::kBatteryVoltage),
    source<b::BMS_Temperature>(Signal::kBatteryTemperature),
    source<b::TractionInverter_Current>(Signal::kMotorInverterCurrent),
    source<b::AuxInverter_Current>(Signal::kAuxInverterCurrent),
    source<b::Route_Command>(Signal::kRouteDistanceToGo),
    source<b::PackMeter_Measure>(Signal::kPackVoltage),
};
static_assert(sizeof kSources / sizeof kSources[0] == estimator::kSignalCount, "every input signal");
constexpr std::int64_t kStaleCycles = 3;  // signals.hpp

struct DayFigures {
  double wall_s = 0;
  long hwm_kB = 0, rss_kB = 0, maxrss_kB = 0, heap = 0;  // at the day's end (its last tick)
  std::uint64_t ticks = 0;
};

void memory_figures(DayFigures& d) {
  d.hwm_kB = status_kB("VmHWM");
  d.rss_kB = status_kB("VmRSS");
  d.maxrss_kB = peak_rss_kB();
  d.heap = heap_bytes();
}

struct Soak {
  // Charge counter.
  bool counting = false;          // from the first OCV point on
  std::int64_t expected = 0;      // the exact sum since the window's OCV point
  std::int64_t at_shut_down = 0;
  std::int32_t batt_raw = -1;     // the last BMS_BattCurrent raw since power-up (-1: none)
  std::int64_t prev_tick_us = -1;
  float anchor_soc = -2, anchor_sigma = -2;
  std::uint32_t anchor_events = 0;
  std::uint64_t windows = 0, checked_ticks = 0, unsensed_ticks = 0, mismatches = 0, restore_mismatches = 0;
  std::uint64_t unsensed_not_silent = 0;  // without the battery current while its sender was not silent
  std::int64_t unsensed_uAs = 0, max_abs_diff = 0, first_mismatch_us = -1;
  long double sum_abs_As = 0;     // |charge| checked, for the report
  // Memory.
  long allocs_before = 0;
  std::uint64_t alloc_ticks = 0;
  long alloc_count = 0;
  long hwm_first_hour_kB = 0, maxrss_first_hour_kB = 0, heap_first_hour = 0;
  std::int64_t first_tick_us = -1;
  // Faults.
  std::int64_t last_frame_us[estimator::kSignalCount] = {};  // of each signal since power-up (-1: none)
  std::int64_t power_up_us = 0;
  std::uint64_t justified_fault_ticks = 0, fault_ticks = 0;
  std::uint32_t fault_bits = 0, justified_bits = 0;
  std::int64_t first_fault_us = -1;
  std::uint64_t counter_faults = 0;
  std::string counter_detail;
  // Days.
  std::vector<DayFigures> days;
  int day = 0;
  std::chrono::steady_clock::time_point day_wall0 = std::chrono::steady_clock::now();
  std::uint64_t ticks = 0, power_ups = 0;
};

std::uint32_t anchor_events(const app::AppEstimator& e) {
  return e.capacity().updates() + e.capacity().rejected();
}

// The fault counters a clean run leaves at zero (one app's, since its power-up).
std::uint64_t counter_faults(const app::EcuApp& a, std::string& detail) {
  const app::AppCounters& c = a.counters();
  const estimator::FaultCounters& f = a.estimator().counters();
  std::uint64_t n = 0;
  const auto add = [&](const char* what, std::uint64_t v) {
    if (v == 0) return;
    n += v;
    if (detail.size() < 600) detail += std::string(" ") + what + "=" + std::to_string(v);
  };
  add("frames_dropped", c.frames_dropped);
  add("frames_error", c.frames_error);
  add("frames_remote", c.frames_remote);
  add("decode_errors", c.decode_errors);
  add("send_errors", c.send_errors);
  add("nv_errors", c.nv_errors);
  add("time_backwards", f.time_backwards);
  add("time_gaps", f.time_gaps);
  add("overrun", f.overrun);
  add("non_finite", f.non_finite);
  // Stale, the current fallback and speed gaps: each tick's bits, justified or not (above).
  for (std::size_t s = 0; s < f.signal.size(); ++s) {
    for (std::size_t k = 1; k < f.signal[s].size(); ++k) {  // range, jump
      const std::string what = std::string(estimator::to_string(static_cast<estimator::Signal>(s))) +
                               (k == static_cast<std::size_t>(estimator::SignalFault::kRange) ? "_range" : "_jump");
      add(what.c_str(), f.signal[s][k]);
    }
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--help" || s == "-h") {
      std::printf("soak_report [--days N] [--seed S] [--laps L] [--check]\n"
                  "N service days (default 7) of L laps (default 8) of the matrix's draw S (default 1) through the\n"
                  "firmware app in virtual time: the charge counter, memory, faults, SoC and SoH of every day (see\n"
                  "the comment at the top of tests/system/accuracy/soak_report.cpp). Exit 0 ok, 1 a check failed\n"
                  "(--check), 2 usage, 3/4 setup file malformed/missing.\n");
      return 0;
    }
    if (s == "--days" && i + 1 < argc) {
      a.days = std::atoi(argv[++i]);
      if (a.days < 1 || a.days > 60) return usage("--days takes 1..60");
    } else if (s == "--seed" && i + 1 < argc) {
      const long long v = std::atoll(argv[++i]);
      if (v < 1) return usage("--seed takes a positive integer");
      a.seed = static_cast<std::uint64_t>(v);
    } else if (s == "--laps" && i + 1 < argc) {
      a.laps = std::atoi(argv[++i]);
      if (a.laps < 1 || a.laps > 40) return usage("--laps takes 1..40");
    } else if (s == "--check") {
      a.check = true;
    } else {
      return usage(("unknown option " + s).c_str());
    }
  }

  const PlantDraw draw = draw_plant(a.seed);
  ServiceRunSpec spec;
  spec.name = "soak_" + std::to_string(a.seed);
  spec.plant = draw.plant;
  spec.true_soh = draw.capacity_factor;
  spec.seed = a.seed;
  spec.day_laps.assign(static_cast<std::size_t>(a.days), a.laps);
  spec.day_laps.push_back(1);  // the morning after the last night: the last record restored
  spec.keep_samples = false;
  spec.log_mode = sim::LogMode::kDyno;  // a clean bus: every frame on time

  Soak k;
  k.days.resize(spec.day_laps.size());
  ServiceHooks hooks;
  hooks.delivered = [&](const hal::CanFrame& f) {
    for (std::size_t i = 0; i < estimator::kSignalCount; ++i) {
      if (f.extended && f.id == kSources[i].id) k.last_frame_us[i] = f.timestamp_us;
    }
    using M = dbc::bus::BMS_BattCurrent;
    if (f.extended == M::kExtended && f.id == M::kId && !f.remote && !f.error && f.length == M::kLength) {
      const std::int32_t raw = f.data[0] | (f.data[1] << 8);
      k.batt_raw = raw <= M::Meta::BattCurrent_A::kRawMax ? raw : -1;
    }
  };
  hooks.powered_up = [&](const app::EcuApp& app, std::int64_t now_us, Status) {
    ++k.power_ups;
    k.power_up_us = now_us;
    k.batt_raw = -1;
    k.prev_tick_us = -1;
    for (std::int64_t& t : k.last_frame_us) t = -1;
    const auto& cap = app.estimator().capacity();
    if (k.counting && cap.charge_since_anchor_counts() != k.at_shut_down) ++k.restore_mismatches;
    k.expected = cap.charge_since_anchor_counts();
    k.anchor_soc = cap.anchor().soc;
    k.anchor_sigma = cap.anchor().sigma;
    k.anchor_events = anchor_events(app.estimator());
  };
  // The sender of `sig` silent for kStaleCycles cycle times (less one tick: the frame's age
  // and the tick's phase), or since the power-up.
  const auto silent = [&](Signal sig, std::int64_t t_us) {
    const std::size_t i = estimator::index(sig);
    const std::int64_t since = k.last_frame_us[i] >= 0 ? k.last_frame_us[i] : k.power_up_us;
    return t_us - since >= kStaleCycles * kSources[i].cycle_us - app::kTickPeriod_us;
  };
  const auto battery_silent = [&](std::int64_t t_us) { return silent(Signal::kBatteryCurrent, t_us); };
  hooks.before_tick = [&](std::int64_t) { k.allocs_before = testing::allocations(); };
  hooks.ticked = [&](const app::EcuApp& app, std::int64_t t_us, const sim::MissionContext& m) {
    const long allocs = testing::allocations() - k.allocs_before;  // first: nothing of ours in between
    if (allocs != 0) {
      ++k.alloc_ticks;
      k.alloc_count += allocs;
    }
    ++k.ticks;
    if (k.first_tick_us < 0) k.first_tick_us = t_us;
    const app::AppEstimator& e = app.estimator();
    const auto& out = e.outputs();
    // Charge counter.
    const auto& cap = e.capacity();
    const std::int64_t counts = cap.charge_since_anchor_counts();
    const std::int64_t dt_us = k.prev_tick_us < 0 ? 0 : t_us - k.prev_tick_us;
    k.prev_tick_us = t_us;
    const bool new_window = cap.anchor().soc != k.anchor_soc || cap.anchor().sigma != k.anchor_sigma ||
                            anchor_events(e) != k.anchor_events;
    k.anchor_soc = cap.anchor().soc;
    k.anchor_sigma = cap.anchor().sigma;
    k.anchor_events = anchor_events(e);
    const bool sensed = k.batt_raw >= 0 && out.current_source == estimator::CurrentSource::kBattery;
    if (new_window) {
      // The OCV point comes after this tick's count: the new window starts at 0.
      ++k.windows;
      if (k.counting && counts != 0) {
        ++k.mismatches;
        if (k.first_mismatch_us < 0) k.first_mismatch_us = t_us;
      }
      k.counting = true;
      k.expected = counts;
    } else if (k.counting) {
      if (sensed) {
        const std::int64_t inc = exact_uAs(k.batt_raw, dt_us);
        k.expected += inc;
        k.sum_abs_As += std::fabs(static_cast<long double>(inc)) * 1e-6L;
        ++k.checked_ticks;
      } else {
        const std::int64_t inc = counts - k.expected;  // the fallback's, taken as counted
        k.expected = counts;
        k.unsensed_uAs += inc;
        ++k.unsensed_ticks;
        if (k.batt_raw >= 0 && !battery_silent(t_us)) ++k.unsensed_not_silent;
      }
      if (counts != k.expected) {
        ++k.mismatches;
        k.max_abs_diff = std::max(k.max_abs_diff, counts > k.expected ? counts - k.expected : k.expected - counts);
        if (k.first_mismatch_us < 0) k.first_mismatch_us = t_us;
        k.expected = counts;  // go on from the counter: count further mismatches apart
      }
    }
    // Faults.
    if (out.faults != 0) {
      // A stale signal is justified when its sender has been silent for kStaleCycles cycle
      // times (less one tick: the frame's age and the tick's phase); the current fallback
      // when the battery current is so, or none has come since power-up; a speed gap when
      // the speed is stale. Anything else is not.
      std::uint32_t justified = 0;
      for (std::size_t i = 0; i < estimator::kSignalCount; ++i) {
        if (silent(kSources[i].signal, t_us)) {
          justified |= estimator::fault_bit(kSources[i].signal, estimator::SignalFault::kStale);
        }
      }
      if (k.batt_raw < 0 || battery_silent(t_us)) justified |= estimator::kFaultCurrentFallback;
      if (silent(Signal::kVehicleSpeed, t_us)) justified |= estimator::kFaultSpeedGap;
      if ((out.faults & ~justified) == 0) {
        ++k.justified_fault_ticks;
        k.justified_bits |= out.faults;
      } else {
        ++k.fault_ticks;
        k.fault_bits |= out.faults & ~justified;
        if (k.first_fault_us < 0) k.first_fault_us = t_us;
      }
    }
    // Days and memory (outside the allocation window: reading /proc allocates).
    const int day = std::max(0, std::min(m.day, static_cast<int>(k.days.size()) - 1));
    if (day != k.day) {
      const auto now = std::chrono::steady_clock::now();
      k.days[static_cast<std::size_t>(k.day)].wall_s = std::chrono::duration<double>(now - k.day_wall0).count();
      k.day_wall0 = now;
      k.day = day;
    }
    DayFigures& d = k.days[static_cast<std::size_t>(day)];
    ++d.ticks;
    if (k.hwm_first_hour_kB == 0 && t_us - k.first_tick_us >= 3600000000LL) {
      k.hwm_first_hour_kB = status_kB("VmHWM");
      k.maxrss_first_hour_kB = peak_rss_kB();
      k.heap_first_hour = heap_bytes();
    }
    if (d.ticks % 100000 == 1) memory_figures(d);  // the day's so far (the last one stays)
  };
  hooks.shut_down = [&](const app::EcuApp& app, std::int64_t t_us) {
    k.at_shut_down = app.estimator().capacity().charge_since_anchor_counts();
    std::string detail;
    const std::uint64_t n = counter_faults(app, detail);
    k.counter_faults += n;
    if (n != 0 && k.counter_detail.size() < 600) k.counter_detail += " [at " + std::to_string(t_us) + ":" + detail + "]";
    memory_figures(k.days[static_cast<std::size_t>(k.day)]);
  };
  spec.hooks = &hooks;

  std::printf("soak: %d service days of %d laps of CYC_OCC and a morning lap, %s\n", a.days, a.laps,
              draw.describe().c_str());
  std::fflush(stdout);
  ServiceScore score;
  try {
    score = run_service_streamed(spec);
  } catch (const SetupError& e) {
    std::fprintf(stderr, "soak_report: %s\n", e.what());
    return cli::exit_code_for(e.status);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "soak_report: %s\n", e.what());
    return 4;
  }
  k.days[static_cast<std::size_t>(k.day)].wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - k.day_wall0).count();
  memory_figures(k.days[static_cast<std::size_t>(k.day)]);

  std::printf("day | wall s | ticks | VmHWM kB | VmRSS kB | maxrss kB | heap B | max |SoC err| pp | stated pp | max err/stated | SoH end "
              "| max |SoH err|\n");
  bool soc_ok = true;
  for (std::size_t i = 0; i < k.days.size(); ++i) {
    const DayFigures& d = k.days[i];
    const ServiceDayScore& s = score.days.at(i);
    std::printf("%3zu%s | %6.1f | %9" PRIu64 " | %8ld | %8ld | %8ld | %8ld | %6.3f | %.2f-%.2f | %5.2f | %.4f | %.4f\n", i + 1,
                i + 1 == k.days.size() ? "m" : " ", d.wall_s, d.ticks, d.hwm_kB, d.rss_kB, d.maxrss_kB, d.heap, s.max_soc_error_pp,
                s.samples > 0 ? s.min_stated_pp : 0.0, s.max_stated_pp, s.max_soc_error_over_stated, s.soh_end,
                s.max_soh_error);
    // Day 1 ends before the first capacity window closes (the first depot charge): its SoH is
    // the prior's (nominal), within capacity.prior_sigma of the truth.
    const double soh_bound = i == 0 ? kSohPriorBound : kSohBound;
    if (s.samples == 0 || s.max_soc_error_pp > kSocBound_pp || s.max_soc_error_over_stated > 1.0 ||
        s.max_soh_error > soh_bound) {
      soc_ok = false;
    }
  }
  const DayFigures& last = k.days[static_cast<std::size_t>(a.days) - 1];
  const long rss_first = a.days >= 2 ? k.days.front().maxrss_kB : k.maxrss_first_hour_kB;
  const long heap_first = a.days >= 2 ? k.days.front().heap : k.heap_first_hour;
  const long hwm_first = a.days >= 2 ? k.days.front().hwm_kB : k.hwm_first_hour_kB;
  std::printf("true SoH %.4f, %d power-ups, %" PRIu64 " ticks, %.1f s wall\n", spec.true_soh, score.power_ups, k.ticks,
              score.wall_s);
  std::printf("charge counter: %" PRIu64 " windows, %" PRIu64 " ticks checked (%.0f Ah counted), %" PRIu64
              " mismatches (max |diff| %" PRId64 " uAs, first at %" PRId64 " us), %" PRIu64
              " restores differing; %" PRIu64 " ticks without battery current (its sender silent: after a power-up, after "
              "key-off; the fallback's %" PRId64 " uAs), %" PRIu64 " of them with the sender not silent\n",
              k.windows, k.checked_ticks, static_cast<double>(k.sum_abs_As / 3600), k.mismatches, k.max_abs_diff,
              k.first_mismatch_us, k.restore_mismatches, k.unsensed_ticks, k.unsensed_uAs, k.unsensed_not_silent);
  std::printf("memory: %ld allocations in %" PRIu64 " of %" PRIu64 " ticks; peak RSS (getrusage) %ld kB at the %s, %ld kB "
              "at the end of day %d; heap %ld / %ld B; VmHWM %ld / %ld kB\n",
              k.alloc_count, k.alloc_ticks, k.ticks, rss_first, a.days >= 2 ? "end of day 1" : "first hour",
              last.maxrss_kB, a.days, heap_first, last.heap, hwm_first, last.hwm_kB);
  std::printf("faults: %" PRIu64 " ticks with a fault the input does not justify (bits 0x%08x, first at %" PRId64
              " us); %" PRIu64 " ticks with justified faults (a silent sender: bits 0x%08x); counters not justified: %"
              PRIu64 "%s\n",
              k.fault_ticks, k.fault_bits, k.first_fault_us, k.justified_fault_ticks, k.justified_bits,
              k.counter_faults, k.counter_detail.c_str());
  std::fflush(stdout);
  if (!a.check) return 0;
  bool ok = true;
  const auto bound = [&](bool holds, const char* what) {
    if (!holds) {
      std::fprintf(stderr, "soak_report: check failed: %s\n", what);
      ok = false;
    }
  };
  bound(k.windows > 0 && k.checked_ticks > 0, "the charge counter was checked");
  bound(k.mismatches == 0 && k.restore_mismatches == 0,
        "the charge counter equals the exact integer sum of the received raw current x dt");
  bound(k.unsensed_not_silent == 0, "the battery current counted whenever its sender was not silent");
  bound(k.alloc_count == 0, "no heap allocation in a tick");
  bound(rss_first > 0 && last.maxrss_kB == rss_first && last.heap == heap_first,
        "peak RSS and the heap at the last day's end equal the first's");
  bound(k.fault_ticks == 0 && k.counter_faults == 0, "no fault the input does not justify");
  bound(soc_ok, "SoC error <= 1 pp and <= the stated uncertainty, SoH error <= 0.02 (day 1: 0.10), on every day");
  return ok ? 0 : 1;
}
