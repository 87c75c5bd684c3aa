// `busrange import tum-i3`: a measured BMW i3 trip of the TU Munich dataset ("Battery and
// Heating Data in Real Driving Cycles", Steinstraeter, Buberger, Trifonov; docs/real-data.md)
// as a candump log on the bus DBC, so that it replays through the same firmware path as the
// virtual bus's logs (busrange-ecu, busrange evaluate), with a truth CSV and a route profile.
//
// The trip: semicolon-separated, latin-1, CRLF, one header row, 10 Hz; columns found by name.
// Every unit and sign convention is converted in one place, to_bus() (tum_i3.cpp):
//  - battery current: the data's is negative in discharge, the bus's positive: I_batt = -I;
//  - aux: the heater's and the A/C's measured electric power (kW) on the aux inverter:
//    I_aux = (P_heat + P_AC) / V, each power at least 0 (the readings' -0.01 kW offset at rest),
//    a reading above 10 kW (TripB02's CAN heating signal reads 20.01 and 40.04) held at the last;
//    the traction side is the rest: I_M = I_batt - I_aux (the data
//    has no inverter current), so the regen target of busrange extract, I_M V / eta_inv, is
//    (-V I - P_heat - P_AC) / eta_inv;
//  - speed km/h as VehicleSpeed; the battery temperature as BMS_Temperature (mean, min and max
//    alike: the data has one value and a max); ambient as Body_Status; SoC [%] (the car's BMS
//    SoC, not the displayed one) into the truth only.
// Timing: each 10 Hz sample is held for its 100 ms and every message is sent at its DBC cycle
// time with the value held (a 10 ms message repeats a sample ten times), 0.25 ms apart within a
// cycle, so nothing goes stale that the data does not justify. BMS_Limits (not in the data) is
// the vehicle file's current limits, constant. Route_Command carries the distance to the trip's
// end (route id 1): the trip is its own route.
//
// Host only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "firmware/common/status.hpp"
#include "firmware/estimator/route_predictor.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::import {

// One 10 Hz row, in the data's own units and signs.
struct TripRow {
  double time_s, speed_kmh, elevation_m, motor_torque_Nm, voltage_V, current_A, battery_temp_C, soc_pct,
      displayed_soc_pct, heating_kW, aircon_kW, ambient_C;
};

struct Trip {
  std::string path;
  std::vector<TripRow> rows;
  std::vector<std::string> dropped;  // "path:line: what": rows with an empty field, not used
};

// Reads a trip. A row with an empty field (the logger's unfinished last row) is dropped and
// listed in `dropped`. Returns: kOk; kNotFound, kIoError (cannot read it); kParseError
// (`error`: "path:line: what": a missing column, a field that is no finite number, time not
// increasing, a gap over 5 s, a value outside its physical range, fewer than 2 rows).
Status read_trip(const std::string& path, Trip& out, std::string& error);

// A row in the bus's conventions (what the log carries).
struct BusSample {
  double time_s;
  double speed_m_s;
  double battery_current_A;  // positive in discharge
  double aux_current_A;      // heater + A/C
  double motor_current_A;    // the traction side: battery - aux
  double voltage_V;
  double battery_temp_C, ambient_C;
  double soc;                // the car's BMS SoC, 0..1 (truth only)
  double displayed_soc;      // 0..1 (truth only)
  double distance_m;         // integral of speed (trapezoid)
  double elevation_m;
  double motor_torque_Nm;    // measured (truth only: the electric-machine check)
};
// held_readings (optional) counts the aux power readings that were no readings (held).
std::vector<BusSample> to_bus(const Trip& trip, std::uint64_t* held_readings = nullptr);

struct ImportOptions {
  VehicleParams vehicle = kXcelsiorCharge40;  // BMS_Limits' currents; the route profile's cap
  double grade_window_m = 200.0;  // elevation smoothed over this distance (centred) for the grade
  bool grade = true;              // false: a level route profile
  double reserve_soc = 0.10;      // the truth's remaining range is to this SoC
  std::int64_t epoch_us = 1700000000000000;  // log time of the trip's t = 0
  std::string interface = "can0";
};

struct ImportResult {
  std::uint64_t rows = 0, frames = 0, saturated = 0;  // saturated: a value beyond its DBC range (clamped)
  std::uint64_t held_readings = 0;                     // aux power readings above 10 kW, held
  double duration_s = 0, distance_km = 0, soc_start = 0, soc_end = 0;
  double battery_kWh = 0;  // -integral of V I
  double max_abs_grade = 0;
};

// Writes the log (candump -L; .gz compresses), and where the paths are not empty the truth
// CSV (as busrange vbus's: time_s, soc, speed_m_s, distance_m, ..., true_remaining_range_km) and
// the route profile (busrange-ecu --route). Returns the writers' codes.
Status import_trip(const Trip& trip, const ImportOptions& options, const std::string& log_path,
                   const std::string& truth_path, const std::string& route_path, ImportResult& out,
                   std::string& error);

// The smoothed grade along the trip (rise / run at each row; 0 where the distance is too short
// to tell).
std::vector<double> smoothed_grade(const std::vector<BusSample>& s, double window_m);

}  // namespace busrange::import
