// A drive cycle: a speed (and grade) trace over time, loaded from a CSV file.
//
// Two formats, told apart by the header line:
//   FASTSim:  cycSecs,cycMps,cycGrade[,cycRoadType]   time s, speed m/s, grade (fraction)
//   ADVISOR:  time_s,speed_mph                         time s, speed mph, grade 0
//             (the conversion of ADVISOR's cyc_mph matrices in data/cycles/advisor)
// Both are stored in SI: time s, speed m/s, grade rise/run. A UTF-8 BOM, CRLF line ends
// and blank lines are accepted; every other deviation is an error naming file and line.
//
// Host only. speed_at() and friends are O(1) for the usual non-decreasing t (a cursor
// remembers the last segment) and O(log n) for a jump, so a DriveCycle is not safe to
// share between threads: give each thread its own copy.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "firmware/common/status.hpp"

namespace busrange::sim {

// What a cycle file may hold (each row is checked; the message names the line):
inline constexpr double kMaxSpeed_m_s = 60.0;           // 216 km/h: above any road cycle (US06: 36 m/s)
inline constexpr double kMaxGrade = 0.35;               // rise over run: the steepest public streets
inline constexpr double kMaxCycleDuration_s = 86400.0;  // one day; at 10 ms steps, 8.6 M steps
inline constexpr std::size_t kMaxCycleFileBytes = std::size_t{64} << 20;  // 64 MiB: a day at 10 Hz is ~30 MB

struct CycleSample {
  double time_s = 0.0;
  double speed_m_s = 0.0;
  double grade = 0.0;  // rise over run; positive uphill
};

class DriveCycle {
 public:
  DriveCycle() = default;  // empty: only assign a loaded cycle to it
  // samples: at least 2, time strictly increasing, speed >= 0, all finite (the loader
  // checks this; the constructor only asserts it).
  DriveCycle(std::string name, std::vector<CycleSample> samples);

  const std::string& name() const { return name_; }
  const std::vector<CycleSample>& samples() const { return samples_; }
  bool empty() const { return samples_.empty(); }

  double start_time_s() const { return samples_.front().time_s; }
  double end_time_s() const { return samples_.back().time_s; }
  double duration_s() const { return end_time_s() - start_time_s(); }
  double distance_m() const { return distance_m_; }  // trapezoidal integral of speed
  double max_speed_m_s() const { return max_speed_m_s_; }

  // Linear interpolation at time t; before the start the first sample, after the end
  // the last one (a NaN t gives the first sample). The result's time_s is t clamped
  // to [start, end].
  CycleSample at(double t) const;
  double speed_at(double t) const { return at(t).speed_m_s; }
  double grade_at(double t) const { return at(t).grade; }

 private:
  std::size_t segment_for(double t) const;  // i such that time[i] <= t < time[i+1]

  std::string name_;
  std::vector<CycleSample> samples_;
  double distance_m_ = 0.0;
  double max_speed_m_s_ = 0.0;
  mutable std::size_t cursor_ = 0;
};

// Loads a cycle file; the name is the file stem ("CYC_MANHATTAN"). Returns: kOk;
// kNotFound or kIoError (the file cannot be read); kParseError (its content, an empty file
// too). On failure leaves `out` unchanged and sets `error` to "path:line: what" (or
// "path: what" for whole-file errors).
Status load_drive_cycle(const std::string& path, DriveCycle& out, std::string& error);

// The same for text already in memory; `source_name` is used in error messages and as
// the cycle name as given (no stem taken).
bool parse_drive_cycle(const std::string& text, const std::string& source_name, DriveCycle& out,
                       std::string& error);

}  // namespace busrange::sim
