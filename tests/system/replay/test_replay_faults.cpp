// Fault injection on a replayed log: each fault (stale/missing signal, a raw outside its
// DBC range, a value outside the plausibility range, an implausible jump, the clock going
// back) put into the dyno demo log is flagged by the estimator within 4 cycle times of
// the signal's last good frame, shows in Est_Status by the next status frame and in
// Est_FaultCounters by the next counters frame, and the outputs stay finite and inside
// their DBC ranges. Current fallback: without BMS_BattCurrent the eq. 17 sum, without
// the inverter currents too the model; the SoC keeps tracking the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "tests/system/replay/replay_harness.hpp"

namespace busrange::replaytest {
namespace {

using estimator::Signal;
using estimator::SignalFault;

const std::string kDyno = std::string(BUSRANGE_DATA_DIR) + "/logs/dyno_seed1.log.gz";
const std::string kDynoTruth = std::string(BUSRANGE_DATA_DIR) + "/logs/dyno_seed1_truth.csv";
constexpr double kInjectAt_s = 150.0;   // the dyno is coasting down around here
constexpr double kLogLength_s = 200.0;  // the part of the log the fault tests replay

const Log& dyno() {
  static const Log log = load_log(kDyno, kLogLength_s);
  return log;
}

struct Input {
  const char* name;
  std::uint32_t id;
  Signal signal;
  std::uint8_t mask;
  double cycle_s;
};
const Input kInputs[] = {
    {"BattCurrent", bus::BMS_BattCurrent::kId, Signal::kBatteryCurrent, 1u << 0, 0.01},
    {"MotorInverterCurrent", bus::TractionInverter_Current::kId, Signal::kMotorInverterCurrent, 1u << 1, 0.01},
    {"AuxInverterCurrent", bus::AuxInverter_Current::kId, Signal::kAuxInverterCurrent, 1u << 2, 0.01},
    {"DcDcVoltage", bus::DcDc_Voltage::kId, Signal::kBatteryVoltage, 1u << 3, 0.01},
    {"VehicleSpeed", bus::VehicleSpeed::kId, Signal::kVehicleSpeed, 1u << 6, 0.1},
    {"BattTemp", bus::BMS_Temperature::kId, Signal::kBatteryTemperature, 1u << 7, 1.0},
};

// First tick at or after `after_us` whose estimator faults have `bit`; -1 if none.
std::int64_t first_tick_with(const Replay& r, std::uint32_t bit, std::int64_t after_us) {
  for (const auto& t : r.ticks) {
    if (t.t_us >= after_us && (t.faults & bit) != 0) return t.t_us;
  }
  return -1;
}

template <typename Pred>
std::int64_t first_status(const Replay& r, std::int64_t after_us, Pred pred) {
  for (const auto& [t, m] : decoded<bus::Est_Status>(r)) {
    if (t >= after_us && pred(m)) return t;
  }
  return -1;
}

// First Est_FaultCounters frame at or after `after_us` whose count exceeds the clean
// log's at the same frame (the dyno's RouteId 0 counts a range fault every second).
template <typename Get>
std::int64_t first_counter_rise(const Replay& r, std::int64_t after_us, Get get) {
  static const Replay clean = run(dyno());
  const auto a = decoded<bus::Est_FaultCounters>(r);
  const auto b = decoded<bus::Est_FaultCounters>(clean);
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    if (a[i].first >= after_us && get(a[i].second) > get(b[i].second)) return a[i].first;
  }
  return -1;
}

// Finite and inside the DBC ranges of the Est_* signals, every tick; every Est_Soc,
// Est_Energy, Est_Consumption and Est_Range frame decodes with every signal valid, except
// Est_Soc and Est_Range before the first voltage has given the SoC (NotAvailable then, in
// the log's first tick), never after.
void expect_bounded(const Replay& r) {
  int bad = 0;
  for (const auto& t : r.ticks) {
    const bool ok = std::isfinite(t.soc) && t.soc >= 0 && t.soc <= 1 && std::isfinite(t.soc_model) &&
                    t.soc_model >= 0 && t.soc_model <= 1 && std::isfinite(t.model_current_A) &&
                    std::fabs(t.model_current_A) <= 1600 && t.consumed_kWh >= 0 && t.consumed_kWh <= 3212.75f &&
                    t.regenerated_kWh >= 0 && t.regenerated_kWh <= 3212.75f && t.range_low_km >= 0 &&
                    t.range_low_km <= t.range_km && t.range_km <= t.range_high_km && t.range_high_km <= 6425.5f;
    if (!ok && ++bad < 5) ADD_FAILURE() << "outputs out of bounds at tick " << t.t_us << ": soc " << t.soc;
  }
  using V = dbc::Validity;
  bool soc_known = false;
  for (const auto& f : r.out) {
    const Span<const std::uint8_t> d(f.data.data(), f.length);
    bool ok = true;
    if (f.id == bus::Est_Soc::kId) {
      bus::Est_Soc m{};
      bus::Est_Soc::Validity v{};
      (void)bus::decode(d, m, &v);
      ok = v.SocMeasured_pct == V::kValid && v.SocModel_pct == V::kValid && v.PredictedBattCurrent_A == V::kValid;
    } else if (f.id == bus::Est_Energy::kId) {
      bus::Est_Energy m{};
      bus::Est_Energy::Validity v{};
      (void)bus::decode(d, m, &v);
      ok = v.EnergyConsumed_kWh == V::kValid && v.EnergyRegenerated_kWh == V::kValid && v.TripDistance_km == V::kValid;
    } else if (f.id == bus::Est_Consumption::kId) {
      bus::Est_Consumption m{};
      bus::Est_Consumption::Validity v{};
      (void)bus::decode(d, m, &v);
      ok = v.ConsumptionTrip_kWhPerKm == V::kValid && v.ConsumptionRolling_kWhPerKm == V::kValid;
    } else if (f.id == bus::Est_Range::kId) {
      bus::Est_Range m{};
      bus::Est_Range::Validity v{};
      (void)bus::decode(d, m, &v);
      ok = v.RangeRemaining_km == V::kValid && v.RangeLow_km == V::kValid && v.RangeHigh_km == V::kValid;
    }
    if (f.id == bus::Est_Soc::kId && ok) soc_known = true;
    const bool before_soc = !soc_known && (f.id == bus::Est_Soc::kId || f.id == bus::Est_Range::kId) &&
                            f.timestamp_us - r.out.front().timestamp_us <= 20000;
    if (!ok && !before_soc && ++bad < 10) {
      ADD_FAILURE() << "frame " << std::hex << f.id << " at " << std::dec << f.timestamp_us << " not valid";
    }
  }
}

struct Latency {
  double estimator_cycles;  // first estimator flag - last good frame, in the signal's cycle times
  double status_cycles;     // first Est_Status with the flag - last good frame, same unit
  double counter_s;         // first Est_FaultCounters rise - the estimator flag, seconds
};

void print(const char* fault, const Input& in, const Latency& l) {
  if (in.mask == 0x80u) {
    std::printf("[latency] %-14s %-21s estimator %.1f cycles, Est_Status n/a (bit 7), Est_FaultCounters +%.2f s\n",
                fault, in.name, l.estimator_cycles, l.counter_s);
    return;
  }
  std::printf("[latency] %-14s %-21s estimator %.1f cycles, Est_Status %.1f cycles, Est_FaultCounters +%.2f s\n",
              fault, in.name, l.estimator_cycles, l.status_cycles, l.counter_s);
}

// The flag in the estimator within 4 cycle times of the last good frame's own timestamp
// (the app carries the frame's age into the sample, so the up to 10 ms the frame waits
// for its tick is not added); in Est_Status by the next
// status frame (100 ms); in Est_FaultCounters by the next counters frame (1 s).
// Mask bit 7 ("any other input") is set all along in the dyno log by the route input
// (RouteId 0), so for the temperature only the estimator and the counters can tell.
void expect_latency(const Latency& l, const Input& in) {
  EXPECT_GE(l.estimator_cycles, 0.0);
  EXPECT_LE(l.estimator_cycles, 4.0 + 1e-6);
  if (in.mask != 0x80u) {
    EXPECT_LE(l.status_cycles - l.estimator_cycles, 0.1 / in.cycle_s + 1e-6);
  }
  EXPECT_GE(l.counter_s, 0.0);
  EXPECT_LE(l.counter_s, 1.0 + 1e-6);
}

// Timestamp (relative) of the first frame of `id` at or after `t_s`.
double first_at_or_after(const Log& log, std::uint32_t id, double t_s) {
  for (const auto& f : log.frames) {
    if (f.id == id && log.rel_s(f.timestamp_us) >= t_s) return log.rel_s(f.timestamp_us);
  }
  return kInf;
}

double cycles(std::int64_t t_us, double good_s, const Log& log, double cycle_s) {
  return t_us < 0 ? 1e9 : (log.rel_s(t_us) - good_s) / cycle_s;
}

// Measures how late a fault of `kind` on input `in`, injected after the frame at `good_s`,
// shows in the estimator, in Est_Status (its flag and signal mask) and in Est_FaultCounters,
// and checks the latencies and the outputs (expect_latency, expect_bounded).
void expect_fault_seen(const Replay& r, const Log& log, const Input& in, double good_s, SignalFault kind,
                       const char* label) {
  const std::int64_t after_us = log.abs_us(good_s);
  const std::int64_t t_est = first_tick_with(r, estimator::fault_bit(in.signal, kind), after_us);
  const std::int64_t t_bus = first_status(r, after_us, [&](const bus::Est_Status& m) {
    switch (kind) {
      case SignalFault::kStale: return m.FaultStale == 1 && (m.StaleSignalMask & in.mask) != 0;
      case SignalFault::kRange: return m.FaultOutOfRange == 1 && (m.OutOfRangeSignalMask & in.mask) != 0;
      case SignalFault::kJump: return m.FaultImplausibleJump == 1 && (m.JumpSignalMask & in.mask) != 0;
      case SignalFault::kCount: break;
    }
    return false;
  });
  const std::int64_t t_cnt = first_counter_rise(r, after_us, [&](const bus::Est_FaultCounters& m) {
    switch (kind) {
      case SignalFault::kStale: return int{m.StaleCount};
      case SignalFault::kRange: return int{m.OutOfRangeCount};
      case SignalFault::kJump: return int{m.ImplausibleJumpCount};
      case SignalFault::kCount: break;
    }
    return 0;
  });
  SCOPED_TRACE(std::string(in.name) + " " + label);
  ASSERT_GT(t_est, 0) << "the estimator never flagged it";
  const Latency l{cycles(t_est, good_s, log, in.cycle_s), cycles(t_bus, good_s, log, in.cycle_s),
                  static_cast<double>(t_cnt - t_est) * 1e-6};
  print(label, in, l);
  expect_latency(l, in);
  expect_bounded(r);
}

TEST(ReplayFaults, TheCleanLogHasNoCoreFaults) {
  const Replay r = run(dyno());
  expect_bounded(r);
  const std::int64_t after = dyno().abs_us(5.0);
  EXPECT_EQ(first_status(r, after, [](const bus::Est_Status& m) {
              return ((m.StaleSignalMask | m.OutOfRangeSignalMask | m.JumpSignalMask) & 0x7Fu) != 0 ||
                     m.FaultTimeBackwards != 0 || m.CurrentSource != 0;
            }),
            -1);
}

TEST(ReplayFaults, MissingSignalIsStale) {
  for (const Input& in : kInputs) {
    Log log = dyno();
    drop(log, in.id, kInjectAt_s);
    const double good = last_before(log, in.id, kInjectAt_s);
    const Replay r = run(log);
    expect_fault_seen(r, log, in, good, SignalFault::kStale, "stale");
  }
}

// raw: the raw put into one frame (transient) or into all frames for 2 s (lasting).
void out_of_range(const Input& in, std::uint16_t raw, bool lasting, const char* label) {
  Log log = dyno();
  const double bad = first_at_or_after(log, in.id, kInjectAt_s);
  const double good = last_before(log, in.id, bad);
  set_raw16(log, in.id, 0, raw, bad, lasting ? bad + 2.0 : bad + 1e-6);
  const Replay r = run(log);
  expect_fault_seen(r, log, in, good, SignalFault::kRange, label);
}

TEST(ReplayFaults, RawAboveTheDbcRangeIsOutOfRange) {
  // 0xFB00: above every 16-bit signal's DBC maximum, below the J1939 error range.
  for (const Input& in : kInputs) {
    out_of_range(in, 0xFB00, false, "dbc-range x1");
    out_of_range(in, 0xFB00, true, "dbc-range 2s");
  }
}

TEST(ReplayFaults, ErrorAndNotAvailableRawsAreOutOfRange) {
  out_of_range(kInputs[0], 0xFE00, false, "error x1");
  out_of_range(kInputs[3], 0xFF00, true, "n/a 2s");
}

TEST(ReplayFaults, ImplausibleValueInsideTheDbcRangeIsOutOfRange) {
  out_of_range(kInputs[0], 56000, false, "1200 A x1");  // (1200 + 1600) / 0.05: DBC ok, > 1000 A
  out_of_range(kInputs[3], 45000, true, "900 V 2s");    // 900 V / 0.02: > 800 V
  out_of_range(kInputs[4], 45 * 256 * 36 / 10, true, "162 km/h 2s");  // 45 m/s > 40 m/s
}

void jump(const Input& in, int delta_raw, bool lasting, const char* label) {
  Log log = dyno();
  const double bad = first_at_or_after(log, in.id, kInjectAt_s);
  const double good = last_before(log, in.id, bad);
  add_step16(log, in.id, 0, delta_raw, bad, lasting ? kInf : bad + 1e-6);
  const Replay r = run(log);
  expect_fault_seen(r, log, in, good, SignalFault::kJump, label);
  if (lasting) {
    // A lasting step is a new level: taken after 3 samples in a row, the fault clears.
    const auto& last = r.ticks.back();
    EXPECT_EQ(last.faults & estimator::fault_bit(in.signal, SignalFault::kJump), 0u);
  }
}

TEST(ReplayFaults, ImplausibleJumpIsFlagged) {
  jump(kInputs[0], 500 * 20, false, "jump +500A x1");
  jump(kInputs[0], 500 * 20, true, "step +500A");
  jump(kInputs[3], 100 * 50, false, "jump +100V x1");
  jump(kInputs[3], 100 * 50, true, "step +100V");
  jump(kInputs[4], 36 * 256, true, "step +10m/s");
  jump(kInputs[5], 10 * 32, true, "step +10degC");
}

TEST(ReplayFaults, ClockSteppingBackIsFlagged) {
  Log log = dyno();
  time_back(log, kInjectAt_s, 5.0);
  RunOptions opt;
  opt.follow_log_clock = true;
  const Replay r = run(log, opt);
  // The first tick after the step is the first at a time before the previous tick.
  std::int64_t t_back = -1;
  for (std::size_t i = 1; i < r.ticks.size(); ++i) {
    if (r.ticks[i].t_us < r.ticks[i - 1].t_us) {
      t_back = r.ticks[i].t_us;
      EXPECT_NE(r.ticks[i].faults & estimator::kFaultTimeBackwards, 0u);
      EXPECT_EQ(r.ticks[i - 1].faults & estimator::kFaultTimeBackwards, 0u);
      break;
    }
  }
  ASSERT_GT(t_back, 0);
  // Est_Status flags it at once (the schedule resynchronises), the counter by 1 s.
  std::int64_t prev_status = 0;
  std::int64_t t_bus = -1;
  for (const auto& [t, m] : decoded<bus::Est_Status>(r)) {
    if (prev_status != 0 && t < prev_status) {
      t_bus = t;
      EXPECT_EQ(m.FaultTimeBackwards, 1u);
      break;
    }
    prev_status = t;
  }
  EXPECT_EQ(t_bus, t_back);
  int count_after = 0;
  std::int64_t t_cnt = -1;
  for (const auto& [t, m] : decoded<bus::Est_FaultCounters>(r)) {
    if (m.TimeBackwardsCount > 0 && t_cnt < 0) {
      t_cnt = t;
      count_after = m.TimeBackwardsCount;
    }
  }
  EXPECT_EQ(count_after, 1);
  EXPECT_EQ(t_cnt, t_back);
  std::printf("[latency] time-back 5 s     clock                 estimator 0 ticks, Est_Status 0 ticks, "
              "Est_FaultCounters +%.2f s\n", static_cast<double>(t_cnt - t_back) * 1e-6);
  // Outputs keep coming at their cycle times after the step.
  const auto status = decoded<bus::Est_Status>(r);
  for (std::size_t i = 1; i < status.size(); ++i) {
    if (status[i].first > t_back) {
      EXPECT_EQ(status[i].first - status[i - 1].first, 100000) << i;
    }
  }
  expect_bounded(r);
}

// SoC error against the truth (pp) from `from_s` on; worst.
double worst_soc_error_pp(const Replay& r, const Log& log, const Truth& truth, double from_s) {
  double worst = 0;
  for (const auto& [t, m] : decoded<bus::Est_Soc>(r)) {
    if (log.rel_s(t) < from_s) continue;
    worst = std::fmax(worst, std::fabs(static_cast<double>(m.SocMeasured_pct) - 100.0 * truth.soc_at(t)));
  }
  return worst;
}

TEST(ReplayFallback, CurrentSourceFallsBackAndSocKeepsTracking) {
  static const Log full = load_log(kDyno, 600.0);
  const Truth truth = load_truth(kDynoTruth);
  ASSERT_FALSE(truth.t.empty());
  constexpr double kLoseAt_s = 100.0;
  const Replay measured = run(full);
  const double baseline = worst_soc_error_pp(measured, full, truth, kLoseAt_s);

  Log no_bms = full;
  drop(no_bms, bus::BMS_BattCurrent::kId, kLoseAt_s);
  const Replay eq17 = run(no_bms);
  const double good = last_before(no_bms, bus::BMS_BattCurrent::kId, kLoseAt_s);
  const std::int64_t t_eq17 = first_status(eq17, no_bms.abs_us(good), [](const bus::Est_Status& m) {
    return m.CurrentSource == 1;
  });
  ASSERT_GT(t_eq17, 0);
  EXPECT_EQ(first_status(eq17, t_eq17, [](const bus::Est_Status& m) { return m.CurrentSource != 1; }), -1);
  const double eq17_err = worst_soc_error_pp(eq17, no_bms, truth, kLoseAt_s);

  Log no_currents = no_bms;
  drop(no_currents, bus::TractionInverter_Current::kId, kLoseAt_s);
  drop(no_currents, bus::AuxInverter_Current::kId, kLoseAt_s);
  const Replay model = run(no_currents);
  const std::int64_t t_model = first_status(model, no_currents.abs_us(good), [](const bus::Est_Status& m) {
    return m.CurrentSource == 2;
  });
  ASSERT_GT(t_model, 0);
  EXPECT_EQ(first_status(model, t_model, [](const bus::Est_Status& m) { return m.CurrentSource != 2; }), -1);
  const double model_err = worst_soc_error_pp(model, no_currents, truth, kLoseAt_s);
  const auto fallbacks = decoded<bus::Est_FaultCounters>(model).back().second.FallbackCount;
  const auto end_err = [&](const Replay& r) {
    const auto last = decoded<bus::Est_Soc>(r).back();
    const auto& [t, m] = last;
    return static_cast<double>(m.SocMeasured_pct) - 100.0 * truth.soc_at(t);
  };
  std::printf("[fallback] SoC error at the end: measured %+.2f pp, eq. 17 %+.2f pp, model %+.2f pp\n",
              end_err(measured), end_err(eq17), end_err(model));

  std::printf("[fallback] Eq17Sum after %.0f ms, Model after %.0f ms; worst SoC error after the loss (%.0f s of "
              "dyno): measured %.2f pp, eq. 17 %.2f pp, model %.2f pp; FallbackCount %u\n",
              (no_bms.rel_s(t_eq17) - good) * 1e3, (no_currents.rel_s(t_model) - good) * 1e3,
              full.rel_s(full.frames.back().timestamp_us) - kLoseAt_s, baseline, eq17_err, model_err,
              unsigned{fallbacks});
  EXPECT_LE((no_bms.rel_s(t_eq17) - good), 0.04 + 0.1 + 1e-6);  // 4 cycles + the status period
  EXPECT_LE((no_currents.rel_s(t_model) - good), 0.04 + 0.1 + 1e-6);
  EXPECT_LE(eq17_err, 1.5);
  EXPECT_LE(model_err, 3.0);
  EXPECT_GE(fallbacks, 1u);
  expect_bounded(eq17);
  expect_bounded(model);
}

}  // namespace
}  // namespace busrange::replaytest
