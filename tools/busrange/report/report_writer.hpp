// `busrange report`: a self-contained folder with the evaluation's tables and figures
// (docs/report.md): index.html and report.md, one PNG per figure made by gnuplot (Debian's
// gnuplot-nox), and beside each figure the data file and the generated script that drew it,
// so that any figure can be redrawn or restyled by hand (`gnuplot NAME.gp` in the folder).
//
// The tables are printed from the same scores as `busrange evaluate --json`, which the folder
// also holds (evaluate.json): the report's numbers are evaluate's.
//
// Host only.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "firmware/common/status.hpp"
#include "tools/busrange/evaluate/log_evaluation.hpp"
#include "tools/busrange/evaluate/log_scores.hpp"

namespace busrange::cli {

// One log (or a run streamed in process): its scores and both replays' ticks.
struct ReportLog {
  std::string name;  // file-name stem of its figures: letters, digits, '_' and '-'
  LogScores scores;
  LogEvaluation pbm, piml;
};

// The network against the data (Figures 13-14): per kept regen sample of the training-set
// extraction, the measured P_EM and what the network and the table give at the same theta.
struct NetworkFit {
  std::string source;  // which logs, in words
  std::vector<double> measured_kW, piml_kW, pbm_kW;
};

struct ReportInput {
  std::string title = "busrange evaluation";
  std::vector<std::string> setup_lines;  // vehicle, configuration, network, route: one line each
  std::vector<ReportLog> logs;
  NetworkFit fit;            // empty: no network figures
  std::string evaluate_json;  // busrange evaluate --json of the same logs
};

// The figure size in pixels (the report's tests check it).
inline constexpr int kFigureWidth_px = 960;
inline constexpr int kFigureHeight_px = 540;

// Whether `dir` may take a report (before any work): gnuplot is there, and the folder is new,
// empty or an earlier report's, its marker a regular file. Returns: kOk; kNotFound (no
// gnuplot); kInvalidArgument (`error` says why).
Status check_report_folder(const std::string& dir, std::string& error);

// Writes the folder `dir` (created if missing; an existing one must be empty or hold an
// earlier report: its marker file .busrange-report). `progress` gets one line per stage.
// Returns: kOk; kInvalidArgument (`dir` holds other files: nothing written); kIoError,
// kNotFound (a file cannot be written, gnuplot is missing or failed: `error` says which).
Status write_report(const ReportInput& in, const std::string& dir, std::string& error,
                    const std::function<void(const std::string&)>& progress = {});

// The network fit of logs: the kept regen samples of `busrange extract` (inputs as the
// network's input count), the network through the firmware's regen block.
Status network_fit(const std::vector<std::string>& logs, const std::vector<std::string>& truths,
                   const VehicleParams& vehicle, const model::RegenNetworkRef<app::Scalar>& network,
                   std::size_t network_inputs, NetworkFit& out, std::string& error);

}  // namespace busrange::cli
