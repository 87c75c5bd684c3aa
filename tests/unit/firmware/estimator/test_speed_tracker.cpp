// SpeedTracker on its own: acceleration at the signal's rate, and the distance speed
// bridged over a gap up to speed.bridge_max_s, flagged beyond.
#include "firmware/estimator/speed_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace busrange::estimator {
namespace {

constexpr double kDt = 0.01;

// The speed signal at 100 ms through its monitor, present or not.
struct Speed {
  SignalMonitor<double> monitor{SignalLimits{0.1, 0.0, 40.0, 2.0}};
  int tick = 0;
  void step(double v, bool present) {
    monitor.update(SignalSample<double>{v, present && tick % 10 == 0, true, 0.0}, kDt);
    ++tick;
  }
};

// 10 m/s, then the frames stop for `gap_s`, then 10 m/s again: the distance over the whole
// run, and the gap counts.
struct GapRun {
  double distance_m = 0;
  int bridged = 0, flagged = 0, long_gap_ticks = 0;
};
GapRun run_gap(double gap_s, const SpeedConfig& c = {}) {
  SpeedTracker<double> tracker(c);
  Speed s;
  GapRun r;
  const int before = 1000, gap = static_cast<int>(gap_s / kDt + 0.5), after = 1000;
  for (int k = 0; k < before + gap + after; ++k) {
    s.step(10.0, k < before || k >= before + gap);
    const auto g = tracker.update(s.monitor, kDt, 1.0);
    r.distance_m += tracker.distance_speed() * kDt;
    r.bridged += g.bridged_ended;
    r.flagged += g.flagged_now;
    r.long_gap_ticks += g.long_gap;
    if (!s.monitor.usable()) {
      EXPECT_EQ(tracker.model_speed(), 0.0);  // the model gets no speed
    }
  }
  return r;
}

// A 5 s gap (bridge 10 s): all of it is counted at the last speed, once bridged, not flagged.
TEST(SpeedTracker, AShortGapIsBridgedAtTheLastSpeed) {
  const GapRun r = run_gap(5.0);
  EXPECT_NEAR(r.distance_m, 10.0 * (10.0 + 5.0 + 10.0), 0.2);
  EXPECT_EQ(r.bridged, 1);
  EXPECT_EQ(r.flagged, 0);
  EXPECT_EQ(r.long_gap_ticks, 0);
}

// A 30 s gap from t = 10 s: the bridge runs 10 s from the last sample (t = 9.9 s), the rest
// is flagged and not counted.
TEST(SpeedTracker, ALongGapIsFlaggedAndNotCountedBeyondTheBridge) {
  const GapRun r = run_gap(30.0);
  EXPECT_NEAR(r.distance_m, 10.0 * (9.9 + 10.0 + 10.0), 0.2);
  EXPECT_EQ(r.bridged, 0);
  EXPECT_EQ(r.flagged, 1);
  EXPECT_NEAR(r.long_gap_ticks * kDt, (10.0 + 30.0) - (9.9 + 10.0), 0.05);  // to the first frame after
  // No bridge: the last speed is held only until the signal is stale (3 cycles, 0.3 s).
  SpeedConfig none;
  none.bridge_max_s = 0.0;
  EXPECT_NEAR(run_gap(5.0, none).distance_m, 10.0 * (10.0 + 0.21 + 10.0), 0.15);
}

TEST(SpeedTracker, AccelerationAtTheSignalsRateHeldBetweenSamples) {
  SpeedTracker<double> tracker(SpeedConfig{});
  Speed s;
  double prev = 0;
  for (int k = 0; k < 1000; ++k) {
    s.step((k / 10) * 0.1, true);  // 1 m/s^2, sampled every 100 ms
    tracker.update(s.monitor, kDt, 1.0);
    if (k % 10 != 0) {
      EXPECT_EQ(tracker.accel(), prev) << k;
    }
    prev = tracker.accel();
  }
  EXPECT_NEAR(prev, 1.0, 1e-3);
}

// Frames every 100 ms of their own time on a 1 m/s^2 ramp, each taken by a tick 0 to 70 ms
// late (a stalled task, a loaded bus): the samples sit at the frames' times (tick time less
// age), so the slope is the ramp's. At the ticks' times the late frames bent it by up to 50 %.
TEST(SpeedTracker, SamplesAtTheirFramesTimesNotTheTicks) {
  SpeedTracker<double> tracker(SpeedConfig{});
  SignalMonitor<double> monitor{SignalLimits{0.5, 0.0, 40.0, 5.0}};
  const int delays_ticks[] = {0, 3, 7, 1, 0, 5, 2, 6, 0, 4};
  int next = 0;  // the next frame: time 0.1 next, taken at tick 10 next + delay
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const int due = 10 * next + delays_ticks[next % 10];
    const bool fresh = k == due;
    const double frame_t = 0.1 * next;
    monitor.update(SignalSample<double>{1.0 + frame_t, fresh, true, fresh ? (k - 10 * next) * kDt : 0.0}, kDt);
    if (fresh) ++next;
    tracker.update(monitor, kDt, 1.0);
    if (k > 200) worst = std::max(worst, std::abs(tracker.accel() - 1.0));
  }
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
}  // namespace busrange::estimator
