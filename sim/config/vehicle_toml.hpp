// Vehicle parameter files: TOML in and out of busrange::VehicleParams.
//
// One table per section of vehicle_params.hpp, keys named as the struct's fields:
//   [body]     curb_mass_kg = 13086.0   payload_kg = 5727.0 ...
//   [battery]  cells_series = 141
//              cell_ocv_vs_soc = { soc = [0.0, 0.5, 1.0], ocv_V = [2.5, 3.75, 4.19] }
// Sections: body, wheel, final_drive, motor, inverter, battery, aux, range (the list
// is visit_vehicle_params() in firmware/vehicle/param_hash.hpp). Every key is
// optional: the file overrides busrange::kXcelsiorCharge40. Doubles accept integers;
// ints must be integers; a table gives both arrays (same length, 2 up to its capacity)
// and may also be written as dotted keys or a [battery.cell_ocv_vs_soc] table.
//
// Host only. data/vehicles/ holds the default bus and examples.
#pragma once

#include <iosfwd>
#include <string>

#include "firmware/common/status.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::sim {

// Loads a vehicle file. Returns: kOk; kNotFound or kIoError (the file cannot be read);
// kParseError (its content). On failure leaves `out` unchanged and sets `error` to "path:line:col: what" (TOML syntax errors, unknown sections or keys, wrong
// types, tables too long or of unequal length, and values check_vehicle_params()
// rejects, located at the key that set them) or "path: what" if there is no place.
Status load_vehicle_file(const std::string& path, VehicleParams& out, std::string& error);

// The same for text in memory; `source_name` stands in for the path in messages.
bool parse_vehicle_toml(const std::string& text, const std::string& source_name, VehicleParams& out,
                        std::string& error);

// Writes every key of `p`, each with a comment on where the default comes from (and
// the default, where `p` differs). The output loads back into exactly `p`: doubles
// are written in their shortest round-trip form.
void write_vehicle_toml(const VehicleParams& p, std::ostream& os);

}  // namespace busrange::sim
