// `busrange extract`: the regen network's training set from dyno logs (thesis chapter 3,
// eq. 19-20; docs/nn.md "Training set: busrange extract"). Host-only.
//
// A candump log (as `busrange vbus dyno` writes it) is decoded through the bus DBC
// (the log tool's message table, tools/busrange/log/) into one record per VehicleSpeed
// frame (100 ms), holding the latest valid value of every other signal at that time.
// For each record:
//  - the acceleration at the speed signal's own rate (AccelFilter; never at the 10 ms tick);
//  - theta = [T_diff, omega_diff, eta_EM] (+ SoC, + battery temperature) ONLY through
//    BusModel<double>::regen_inputs() and model::regen_features(), with the vehicle file's
//    parameters: the network learns from exactly what the model passes it at run time;
//  - the target P_EM = I_M V / eta_inv (W, <= 0): the motor inverter's measured DC power
//    is the machine's electric power times eta_inv in regen (eq. 12; the thesis's eq. 19
//    is the traction direction);
//  - kept only in a sustained deceleration (eq. 20: a <= threshold for `count`
//    consecutive speed samples), at speed > 0, with the model in regen and the inverter
//    measured regenerating; every rejection is counted under the first rule it fails.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "firmware/common/status.hpp"
#include "firmware/model/bus_model.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::extract {

// The network's inputs: the thesis's three; those and SoC (the bundled network's); or
// those, SoC and battery temperature (nn::RegenInput's order; regen_features<double, N>).
enum class InputSet : std::uint8_t { kThesis, kSoc, kExtended };
inline constexpr std::size_t kMaxInputs = 5;
constexpr std::size_t input_count(InputSet s) { return s == InputSet::kThesis ? 3 : s == InputSet::kSoc ? 4 : 5; }
const char* to_string(InputSet s);
// The CSV header busrange-train --data reads: the inputs, then p_em_W (no newline).
std::string csv_header(InputSet s);

// Acceleration from the speed samples (their own timestamps, 100 ms apart), a symmetric
// FIR (no lag), chosen by its error against the plant's acceleration (docs/nn.md):
//  - kSlope7 (default): least-squares slope of 7 consecutive samples (t_k-3 .. t_k+3); on a
//    regular grid a_k = sum_j j v_k+j / (28 dt), j = -3..3: the six interval accelerations
//    around k weighted 3 5 6 6 5 3 (/28); noise 0.020 m/s^2 rms on the dyno logs;
//  - kSlope5: the same over 5 samples, intervals weighted 2 3 3 2 (/10); 0.032 m/s^2;
//  - kCentral3: (v_k+1 - v_k-1) / (t_k+1 - t_k-1); 0.071 m/s^2.
// No acceleration (NaN) where the window leaves the log, holds an invalid speed, or
// spans a gap (an interval <= 0 or > kGapCycles x the DBC cycle time).
enum class AccelFilter : std::uint8_t { kSlope7, kSlope5, kCentral3 };
const char* to_string(AccelFilter f);

inline constexpr double kGapCycles = 1.5;       // a speed interval beyond 1.5 cycles is a gap
inline constexpr double kStaleCycles = 5.0;     // a held signal older than 5 of its cycles is stale
inline constexpr double kOcvMaxCurrent_A = 20;  // |I| at or below which the terminal voltage is the OCV
inline constexpr double kMaxChargeHold_s = 10;  // battery current held over at most 10 s (key off)

struct ExtractOptions {
  VehicleParams vehicle = kXcelsiorCharge40;
  InputSet inputs = InputSet::kExtended;
  double decel_threshold_m_s2 = -0.2;  // eq. 20
  std::size_t decel_count = 4;         // consecutive speed samples (eq. 20)
  AccelFilter accel_filter = AccelFilter::kSlope7;
};

// Every speed sample is either kept or rejected by the first rule it fails, in this order.
struct Counts {
  std::uint64_t speed_samples = 0;
  std::uint64_t kept = 0;
  std::uint64_t no_accel = 0;           // no acceleration: log edges, speed gaps, an invalid speed
  std::uint64_t not_decelerating = 0;   // a > threshold
  std::uint64_t not_sustained = 0;      // a <= threshold, but in a run shorter than decel_count
  std::uint64_t standstill = 0;         // speed 0
  std::uint64_t no_signal = 0;          // motor current, DC voltage, temperature or SoC missing or stale
  std::uint64_t not_in_regen = 0;       // the model does not brake with the motor here
  std::uint64_t measured_traction = 0;  // the inverter's measured DC power is > 0
  std::uint64_t non_finite = 0;         // theta, P_EM or the table's P_EM not finite
  std::uint64_t rejected() const {
    return no_accel + not_decelerating + not_sustained + standstill + no_signal + not_in_regen +
           measured_traction + non_finite;
  }
  void add(const Counts& o);
};

// One VehicleSpeed frame and the other signals' latest valid values at its time (NaN:
// none yet, invalid, or stale).
struct SpeedRecord {
  std::int64_t time_us = 0;
  double speed_m_s = 0;        // NaN: the frame's value was not valid (NA, ERR, out of range)
  double motor_current_A = 0;  // TractionInverter_Current.MotorInverterCurrent_A (DC side)
  double dc_voltage_V = 0;     // DcDc_Voltage.DcDcVoltage_V: the HV DC link
  double aux_current_A = 0;    // AuxInverter_Current.AuxInverterCurrent_A
  double battery_temp_C = 0;   // BMS_Temperature.BattTemp_degC (the mean)
  std::int64_t charge_uAs = 0; // discharge since the log's first BMS_BattCurrent (eq. 18, integer)
};

struct DecodedLog {
  std::string path;
  std::vector<SpeedRecord> speed;
  std::uint64_t frames = 0, malformed_lines = 0;
  std::uint64_t skipped_frames = 0;  // unknown ids, wrong lengths, error and remote frames
  std::int64_t first_us = 0;         // the first frame's time
  // The first terminal voltage at low current (|I| <= kOcvMaxCurrent_A), taken as the OCV:
  // PackMeter_Measure (voltage and |current| in one frame), else DcDc_Voltage with the
  // held BMS_BattCurrent.
  bool have_ocv = false;
  double ocv_V = 0;
  std::int64_t ocv_time_us = 0, ocv_charge_uAs = 0;
  const char* ocv_message = "";
  double speed_period_s = 0.1;  // VehicleSpeed's DBC cycle time
};

// Reads and decodes a log (plain or gzip). Malformed lines go to `diagnostics` as
// "path:line: reason", are counted and skipped.
// Returns: kOk; kNotFound, kIoError (cannot open or read it, a corrupt or truncated gzip:
// `error` names the file and the line reached); kUnknownId (the bus DBC lacks a signal
// this reads: dbc/busrange.dbc changed).
Status decode_log(const std::string& path, DecodedLog& out, std::string& error,
                  const std::function<void(const std::string&)>& diagnostics = {});

// The acceleration at each record (NaN where there is none).
std::vector<double> acceleration_m_s2(const std::vector<SpeedRecord>& speed, AccelFilter filter, double period_s);

// Eq. 20: true at k if a[k] <= threshold and k is in a run of at least `count`
// consecutive samples that all are (a NaN ends a run).
std::vector<bool> sustained_deceleration(const std::vector<double>& accel, double threshold, std::size_t count);

// The truth CSV of `busrange vbus`: columns found by name in its header: time_s (s since
// the run's start) and soc (0..1) are needed, speed_m_s is used to check the pairing.
struct Truth {
  std::string path;
  std::vector<double> time_s, soc, speed_m_s;  // speed_m_s empty if the column is not there
  // A range run's true remaining range (km; NaN in a row that leaves it empty); empty if the
  // column is not there (the dyno and drive scenarios leave it empty in every row).
  std::vector<double> true_remaining_km;
  std::vector<double> distance_m;  // empty if the column is not there
  bool has_true_range() const;  // at least one row with a value
};
// Returns: kOk; kNotFound, kIoError; kParseError ("path:line: what": a missing column, a
// field that is no number, time not increasing, SoC outside [0, 1], no rows).
Status read_truth_csv(const std::string& path, Truth& out, std::string& error);

// Linear interpolation of y(x) at xq for increasing x (a truth column at a time); NaN outside
// [x0 - margin, xn + margin], the end values held within the margin.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq, double margin);

enum class SocSource : std::uint8_t { kTruth, kCoulomb };

// A kept sample: what the model was given, theta as it passed it, and the target.
struct Sample {
  std::int64_t time_us = 0;
  model::ModelInputs<double> model_inputs{};
  double soc = 0;                       // the SoC given with them
  std::array<double, kMaxInputs> theta{};  // the first input_count() are the network's inputs
  double p_em_W = 0;                    // target: I_M V / eta_inv, <= 0
  double pbm_p_em_W = 0;                // the analytical model's (PBM table's) P_EM at theta
  double motor_current_A = 0, dc_voltage_V = 0;
  double soc_in = 0, battery_temp_C = 0;  // theta's SoC and temperature (also for the thesis set)
  model::RegenInputs<double> regen_inputs{};  // what the model passed its regen block (theta before features)
};

struct LogResult {
  std::string log_path, truth_path;
  SocSource soc_source = SocSource::kCoulomb;
  double initial_soc = 0;  // at the log's first frame
  const char* ocv_message = "";  // the Coulomb count's start (kCoulomb)
  Counts counts;
  std::uint64_t frames = 0, malformed_lines = 0, skipped_frames = 0;
  std::vector<Sample> samples;  // the kept ones, in time order
};

// Selects the samples of a decoded log; `truth` may be null (SoC by Coulomb count from the
// OCV). Returns: kOk; kParseError (`error`: no OCV at low current to start the count, or the
// truth's speed does not match the log's: not its truth).
Status select_samples(const DecodedLog& log, const Truth* truth, const ExtractOptions& options, LogResult& out,
                      std::string& error);

// decode_log + read_truth_csv (if `truth_path` is not empty) + select_samples.
Status extract_log(const std::string& log_path, const std::string& truth_path, const ExtractOptions& options,
                   LogResult& out, std::string& error,
                   const std::function<void(const std::string&)>& diagnostics = {});

// Means over the kept samples (NaN without any).
struct Means {
  std::uint64_t samples = 0;
  std::array<double, kMaxInputs> theta{};  // the input set's columns
  double soc = 0, battery_temp_C = 0;
  double p_em_W = 0, pbm_p_em_W = 0;  // measured and analytical
};
Means means_of(const std::vector<LogResult>& logs, InputSet inputs);
Means means_of(const LogResult& log, InputSet inputs);

// The CSV busrange-train --data reads: the header, then one sample per line, %.17g.
// Returns: kOk; kNotFound, kIoError (`error`: the path and why).
Status write_training_csv(const std::string& path, InputSet inputs, const std::vector<LogResult>& logs,
                          std::string& error);

// --json: one object: settings, per-log and total counts, the means.
std::string summary_json(const std::vector<LogResult>& logs, const ExtractOptions& options,
                         const std::string& vehicle, const std::string& output);
// The same in a few lines of text.
void print_summary(const std::vector<LogResult>& logs, const ExtractOptions& options, const std::string& output,
                   std::FILE* out);

}  // namespace busrange::extract
