// libFuzzer: the drive-cycle CSV reader (sim/cycles/drive_cycle) takes any text without a crash
// or a hang: either an error that names the source, or a cycle that holds what the header
// promises (at least 2 samples, time strictly increasing within a day, speed within 0..60 m/s,
// grade within +-0.35, all finite) and interpolates to finite values anywhere.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "sim/cycles/drive_cycle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace busrange::sim;
  const std::string text(reinterpret_cast<const char*>(data), size);
  DriveCycle cycle;
  std::string error;
  if (!parse_drive_cycle(text, "cyc.csv", cycle, error)) {
    if (error.rfind("cyc.csv", 0) != 0 || !cycle.empty()) std::abort();
    return 0;
  }
  const auto& s = cycle.samples();
  if (s.size() < 2) std::abort();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s[i].time_s) || !(s[i].speed_m_s >= 0.0 && s[i].speed_m_s <= kMaxSpeed_m_s) ||
        !(std::fabs(s[i].grade) <= kMaxGrade)) {
      std::abort();
    }
    if (i > 0 && !(s[i].time_s > s[i - 1].time_s)) std::abort();
  }
  if (!(cycle.duration_s() > 0.0 && cycle.duration_s() <= kMaxCycleDuration_s)) std::abort();
  if (!std::isfinite(cycle.distance_m()) || cycle.distance_m() < 0.0) std::abort();
  const double probes[] = {cycle.start_time_s() - 1.0, cycle.start_time_s(), 0.5 * (cycle.start_time_s() + cycle.end_time_s()),
                           cycle.end_time_s(), cycle.end_time_s() + 1.0, std::nan("")};
  for (double t : probes) {
    const CycleSample at = cycle.at(t);
    if (!std::isfinite(at.speed_m_s) || !std::isfinite(at.grade) || !(at.speed_m_s >= 0.0)) std::abort();
  }
  return 0;
}
