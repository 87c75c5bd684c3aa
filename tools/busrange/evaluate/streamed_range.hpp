// A range run of the virtual bus (busrange vbus range) streamed straight into two apps, one
// with the PBM table and one with the PIML network, recorded as busrange evaluate records a
// log: no log on disk (a range run is hours of frames).
//
// Host only.
#pragma once

#include <string>

#include "sim/cycles/drive_cycle.hpp"
#include "sim/vbus/plant/plant_params.hpp"
#include "tools/busrange/evaluate/log_evaluation.hpp"

namespace busrange::cli {

struct StreamedRangeSpec {
  sim::PlantParams plant{};  // the world; the apps see only its frames
  sim::DriveCycle cycle;
  std::uint64_t seed = 1;
  double initial_soc = 0.35;
  double layover_s = 300;
};

struct StreamedRange {
  LogEvaluation pbm, piml;
  double true_range_km = 0;
  double duration_s = 0;
  std::uint64_t frames = 0;
};

// Runs it. `setup.network` is ignored: PBM gets none, PIML gets `network`. The apps start
// with empty NV storage (the SoC from the first voltage), as evaluate's.
Status stream_range_run(const StreamedRangeSpec& spec, const EvaluationSetup& setup,
                        const model::RegenNetworkRef<app::Scalar>& network, StreamedRange& out, std::string& error);

}  // namespace busrange::cli
