// Power cycle on a replayed log: `busrange vbus charge --charge-s 600` (made by the ctest
// fixture replay_charge_log) has 60 s key on, key off, 600 s on a depot charger with the
// key off, unplug, key off, key on. The ECU runs twice with one NvStorage, as a real ECU
// that is off while the key is: up to the key-off (which writes the SoC record), then
// from the key-on. The charge happened while it was off, so only the OCV correction at
// power-up (off longer than rest_time_s) can find the new SoC; an off time shorter than
// rest_time_s keeps the stored SoC.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "firmware/estimator/nv_record.hpp"
#include "tests/system/replay/replay_harness.hpp"

namespace busrange::replaytest {
namespace {

const std::string kLog = std::string(BUSRANGE_REPLAY_WORK) + "/charge.log.gz";
const std::string kTruth = std::string(BUSRANGE_REPLAY_WORK) + "/charge_truth.csv";

struct Session {
  Log log;
  Truth truth;
  std::int64_t key_off_us = -1;  // first truth row with the key off
  std::int64_t key_on_us = -1;   // first truth row with the key on again
};

const Session& session() {
  static const Session s = [] {
    Session x;
    x.log = load_log(kLog);
    x.truth = load_truth(kTruth);
    for (std::size_t i = 1; i < x.truth.t.size(); ++i) {
      const auto t_us = Truth::kEpoch_us + static_cast<std::int64_t>(std::llround(x.truth.t[i] * 1e6));
      if (x.key_off_us < 0 && x.truth.key_on[i] == 0 && x.truth.key_on[i - 1] != 0) x.key_off_us = t_us;
      if (x.key_off_us > 0 && x.truth.key_on[i] != 0 && x.truth.key_on[i - 1] == 0) x.key_on_us = t_us;
    }
    return x;
  }();
  return s;
}

estimator::PersistentState stored(hal::NvStorage& nv) {
  std::array<std::uint8_t, estimator::kNvRecordSize> buf{};
  std::size_t n = 0;
  EXPECT_EQ(nv.read(Span<std::uint8_t>(buf.data(), buf.size()), n), Status::kOk);
  const auto r = estimator::decode_nv_record(Span<const std::uint8_t>(buf.data(), n));
  EXPECT_TRUE(r.ok());
  return r.ok() ? r.value() : estimator::PersistentState{};
}

// SocMeasured_pct of the first Est_Soc 1 s or more after the run's start: the first tick
// sends before the first current and voltage frames have arrived (it shows the stored
// SoC, or 50 % without a record).
double first_soc_pct(const Replay& r) {
  const auto soc = decoded<bus::Est_Soc>(r);
  for (const auto& [t, m] : soc) {
    if (t >= soc.front().first + 1'000'000) return static_cast<double>(m.SocMeasured_pct);
  }
  return NAN;
}

TEST(ReplayPowerCycle, KeyOffSavesAndKeyOnAfterARestCorrectsByOcv) {
  const Session& s = session();
  ASSERT_FALSE(s.log.frames.empty()) << kLog;
  ASSERT_GT(s.key_off_us, 0);
  ASSERT_GT(s.key_on_us, s.key_off_us);
  const double off_s = static_cast<double>(s.key_on_us - s.key_off_us) * 1e-6;
  ASSERT_GT(off_s, 600.0);  // longer than rest_time_s

  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  RunOptions before;
  before.nv = &nv;
  before.save_at_end = false;  // the record must come from the key-off
  const Replay r1 = run(slice(s.log, s.log.t0_us, s.key_off_us + 2'000'000), before);
  const estimator::PersistentState rec = stored(nv);
  const double truth_off = s.truth.soc_at(s.key_off_us);
  EXPECT_NEAR(rec.soc, truth_off, 0.01);
  EXPECT_NEAR(static_cast<double>(rec.saved_at_us - s.key_off_us) * 1e-6, 0.0, 0.5);  // at the key-off (100 ms frames, late)

  RunOptions after;
  after.nv = &nv;
  const Replay r2 = run(slice(s.log, s.key_on_us, s.log.frames.back().timestamp_us + 1), after);
  const double truth_on = s.truth.soc_at(s.key_on_us);
  const double restored = first_soc_pct(r2);
  std::printf("[power cycle] off %.0f s (charged while off): stored %.2f %%, truth at key-off %.2f %%, at key-on "
              "%.2f %%, first Est_Soc after key-on %.2f %% (error %+.2f pp), at the end %+.2f pp\n",
              off_s, rec.soc * 100, truth_off * 100, truth_on * 100, restored, restored - truth_on * 100,
              static_cast<double>(decoded<bus::Est_Soc>(r2).back().second.SocMeasured_pct) -
                  100 * s.truth.soc_at(decoded<bus::Est_Soc>(r2).back().first));
  EXPECT_GT(truth_on - rec.soc, 0.03);               // the charge moved the SoC...
  EXPECT_NEAR(restored, truth_on * 100, 1.0);        // ...and the OCV correction finds it
  for (const auto& [t, m] : decoded<bus::Est_Soc>(r2)) {
    if (t < s.key_on_us + 1'000'000) continue;
    EXPECT_NEAR(static_cast<double>(m.SocMeasured_pct), 100 * s.truth.soc_at(t), 1.5) << t;
  }
  (void)r1;
}

TEST(ReplayPowerCycle, KeyOnBeforeTheRestTimeKeepsTheStoredSoc) {
  const Session& s = session();
  ASSERT_FALSE(s.log.frames.empty()) << kLog;
  hal::MemoryNvStorage<estimator::kNvStorageSize> nv;
  RunOptions before;
  before.nv = &nv;
  before.save_at_end = false;
  (void)run(slice(s.log, s.log.t0_us, s.key_off_us + 2'000'000), before);
  const estimator::PersistentState rec = stored(nv);
  // The same key-on, but only 300 s after the key-off: not rested, the record stands.
  Log later = slice(s.log, s.key_on_us, s.log.frames.back().timestamp_us + 1);
  const double off_s = static_cast<double>(s.key_on_us - s.key_off_us) * 1e-6;
  time_back(later, 0.0, off_s - 300.0);
  RunOptions after;
  after.nv = &nv;
  const Replay r2 = run(later, after);
  EXPECT_NEAR(first_soc_pct(r2), rec.soc * 100, 0.01);
}

TEST(ReplayPowerCycle, NoRecordTakesTheSocFromTheFirstVoltage) {
  const Session& s = session();
  ASSERT_FALSE(s.log.frames.empty()) << kLog;
  const Replay r = run(slice(s.log, s.key_on_us, s.log.frames.back().timestamp_us + 1));
  EXPECT_NEAR(first_soc_pct(r), 100 * s.truth.soc_at(s.key_on_us), 1.5);
}

}  // namespace
}  // namespace busrange::replaytest
