// Plant files: the virtual bus's truth parameters in TOML (schema in docs/vbus.md).
//
//   vehicle = "../vehicles/xcelsior_charge_ng40.toml"   # optional, relative to this file
//   [plant]            ambient_C, driver_lag_s, driver_max_accel_m_s2, passenger_kg, ...
//   [plant.motor]      copper_W_per_Nm2, iron_W_per_rad_s_1_5, ...   (MotorLossParams)
//   [plant.inverter] [plant.brakes] [plant.pack] [plant.motor_thermal] [plant.aux]
//   [plant.bms]        charge_current_vs_soc = { x = [...], y = [...] }, ...
//   [plant.route]      grade_vs_distance = { x = [m...], y = [rise/run...] }
//   [plant.<sensor>]   offset, gain_error, noise_std (battery_current, motor_current, ...)
//   [plant.drive_mode] jitter_std_ms, drop_probability, gaps_per_hour, ... (DriveImpairments)
// Keys are the field names of plant_params.hpp; every key is optional (defaults are the
// mild calibrated bus); unknown sections and keys are errors. The VehicleParams part
// comes from the vehicle file through the project's vehicle loader.
#pragma once

#include <string>

#include "firmware/common/status.hpp"
#include "sim/vbus/plant/plant_params.hpp"

namespace busrange::sim {

// Loads a plant file. Returns: kOk; kNotFound or kIoError (the file, or the vehicle file it
// names, cannot be read); kParseError (its content, or the vehicle file's). On failure leaves `out`
// unchanged and sets `error` to "path:line:col: what" (or "path: what").
Status load_plant_file(const std::string& path, PlantParams& out, std::string& error);
// The same for text in memory (false: malformed).
// vehicle_status (optional): the named vehicle file's load status (kNotFound, kIoError: it
// could not be read; the file is then an I/O error, not malformed).
bool parse_plant_toml(const std::string& text, const std::string& source_name, const std::string& base_dir,
                      PlantParams& out, std::string& error,
                      Status* vehicle_status = nullptr);

}  // namespace busrange::sim
