// The runs of the accuracy tests (issues 5 and 9), shared by test_accuracy and accuracy_report.
// Every run builds the estimator from the nominal vehicle file and the default configuration
// (RangeRunSpec::estimator), never from the plant it is scored against.
#pragma once

#include <string>
#include <vector>

#include "tests/system/accuracy/accuracy_harness.hpp"

namespace busrange::accuracy {

// Which bounds a run is held to; the others are known gaps, with their measured figures
// in docs/firmware.md (Accuracy), printed by every run.
struct RangeRun {
  RangeRunSpec spec;
  bool assert_soc_bound;    // |SoC - true| <= 0.5 pp + sensor drift, at every point
  bool assert_range_error;  // |range - true| <= 5 % of the total from 10 % on
  bool assert_coverage;     // true remaining inside the band at >= 80 % of the points
};

inline RangeRunSpec range_spec(const std::string& name, const std::string& plant, std::uint64_t seed) {
  RangeRunSpec s;
  s.name = name;
  s.plant_file = plant;
  s.seed = seed;
  return s;
}

inline std::string fixture_plant(const std::string& file) { return std::string(BUSRANGE_FIXTURE_DIR) + "/plant/" + file; }

// The fixed runs: CYC_OCC laps with 300 s layovers from SoC 0.95 to the reserve.
inline std::vector<RangeRun> range_runs() {
  return {
      // With the distance over speed gaps bridged (it was 3.4 % short, which made the
      // consumption per km 3.4 % high), the first laps' range is 5.7-6.8 % high (t ~5600 s): the
      // regen-clip correction expects back more regen than the bus makes unclipped, and the
      // speed sensor reads 1 % high. Part 2 (docs/firmware.md, Accuracy).
      {range_spec("range_default_seed1", "", 1), true, false, true},
      {range_spec("range_default_seed2", "", 2), true, false, true},
      {range_spec("range_summer_seed2", "mild_summer.toml", 2), true, false, true},
      {range_spec("range_full_load_seed2", "full_load.toml", 2), true, true, true},
      // The range bound in winter held with the plant's own heater settings (6 kW, 5/10 degC:
      // 4.3 %), not with the datasheet defaults (10 kW, 3/8 degC: 12.6 %; 14.9 % with the distance
      // bridged). Part 2 observes the heater's power from the aux current (docs/firmware.md).
      {range_spec("range_winter_seed1", "winter.toml", 1), true, false, true},
  };
}

// Issue 9's plant variants (tests/fixtures/plant/): the plant changed, the estimator left
// at the nominal vehicle and the default configuration, as a new user would run it. What
// is asserted is what part 1 (configuration, no learning in service) can hold; the rest
// is printed as a known gap (docs/firmware.md, Accuracy: what part 2 must fix).
inline std::vector<RangeRun> variant_runs() {
  RangeRunSpec route_change = range_spec("variant_route_change_seed1", "", 1);
  route_change.then_cycle = "CYC_NewYorkBus";
  route_change.then_after_laps = 4;
  return {
      {range_spec("variant_pack_92pct_seed1", fixture_plant("pack_92pct.toml"), 1), false, false, false},
      {range_spec("variant_pack_85pct_r150_seed1", fixture_plant("pack_85pct_r150.toml"), 1), false, false, false},
      {range_spec("variant_hot_day_seed1", fixture_plant("hot_day.toml"), 1), true, true, true},
      {range_spec("variant_winter_heater_4kw_seed1", fixture_plant("winter_heater_4kw.toml"), 1), true, false, true},
      {range_spec("variant_winter_heater_3_8_seed1", fixture_plant("winter_heater_3_8.toml"), 1), true, false, true},
      {range_spec("variant_winter_heat_capacity_1_8_seed1", fixture_plant("winter_heat_capacity_1_8.toml"), 1), true,
       false, true},
      {route_change, true, false, false},
      {range_spec("variant_heavy_bus_seed1", fixture_plant("heavy_bus.toml"), 1), true, true, true},
      {range_spec("variant_bms_taper_80_seed1", fixture_plant("bms_taper_80.toml"), 1), true, true, true},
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
