// The runs of the accuracy tests (issue 5), shared by test_accuracy and accuracy_report.
#pragma once

#include <string>
#include <vector>

#include "tests/system/accuracy/accuracy_harness.hpp"

namespace busrange::accuracy {

// Which of issue 5's bounds a run is held to. Every run is held to the SoC bound; the
// range bounds are asserted where they are met today. The others are known gaps, with
// their measured figures in docs/firmware.md (Accuracy) and printed by every run.
struct RangeRun {
  RangeRunSpec spec;
  bool assert_range_error;  // |range - true| <= 5 % of the total from 10 % on
  bool assert_coverage;     // true remaining inside the band at >= 80 % of the points
};

// Range runs: CYC_OCC laps with 300 s layovers from SoC 0.95 to the reserve.
inline std::vector<RangeRun> range_runs() {
  return {
      {{"range_default_seed1", "", "CYC_OCC", 300, 1, 0.95}, true, true},
      {{"range_default_seed2", "", "CYC_OCC", 300, 2, 0.95}, true, true},
      {{"range_summer_seed2", "mild_summer.toml", "CYC_OCC", 300, 2, 0.95}, true, true},
      {{"range_full_load_seed2", "full_load.toml", "CYC_OCC", 300, 2, 0.95}, true, true},
      {{"range_winter_seed1", "winter.toml", "CYC_OCC", 300, 1, 0.95}, true, true},
  };
}

struct LogSpec {
  std::string name, log, truth, plant_file;
};

// The bundled demo logs (tools/make-demo-logs.sh) and the plant that made them.
inline std::vector<LogSpec> bundled_logs() {
  const std::string d = std::string(BUSRANGE_DATA_DIR) + "/logs/";
  return {
      {"drive_cbd_seed1", d + "drive_cbd_seed1.log.gz", d + "drive_cbd_seed1_truth.csv", "mild_summer.toml"},
      {"dyno_seed1", d + "dyno_seed1.log.gz", d + "dyno_seed1_truth.csv", ""},
  };
}

}  // namespace busrange::accuracy
