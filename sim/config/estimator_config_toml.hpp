// Estimator configuration files: TOML in and out of busrange::estimator::EstimatorConfig.
//
// One table per group of firmware/estimator/config.hpp, keys named as the group's fields:
//   [rest]     current_A = 5.0   time_s = 600.0 ...
//   [thermal]  heater_W = 10000.0 ...
//   [faults.vehicle_speed]  min = 0.0  max = 40.0  max_jump = 2.0  optional = false
// Groups: soc, rest, capacity, speed, window, regen_clip, thermal, band, faults.<signal>,
// route (the list is visit_estimator_config()). Every key is optional: the file overrides
// the configuration it is loaded over (the built-in defaults, as data/config/
// estimator_default.toml states them). Doubles accept integers; quota must be an integer;
// optional a boolean. A signal's cycle time is the DBC's and cannot be set here.
//
// Host only. data/config/ holds the default file; docs/config.md gives each default's reason.
#pragma once

#include <iosfwd>
#include <string>

#include "firmware/common/status.hpp"
#include "firmware/estimator/config.hpp"

namespace busrange::sim {

// Loads a configuration file over `inout`. Returns: kOk; kNotFound or kIoError (the file
// cannot be read); kParseError (its content). On failure leaves `inout` unchanged and sets
// `error` to "path:line:col: group.key: what" (TOML syntax errors, unknown groups or keys,
// wrong types, and values first_invalid_config_field() rejects, located at the key that set
// them) or "path: what" if there is no place.
Status load_estimator_config_file(const std::string& path, estimator::EstimatorConfig& inout, std::string& error);

// The same for text in memory; `source_name` stands in for the path in messages.
bool parse_estimator_config_toml(const std::string& text, const std::string& source_name,
                                 estimator::EstimatorConfig& inout, std::string& error);

// Writes every key of `c` (group by group). The output loads back into exactly `c`
// (except the cycle times, which are not in files): doubles in shortest round-trip form.
void write_estimator_config_toml(const estimator::EstimatorConfig& c, std::ostream& os);

}  // namespace busrange::sim
