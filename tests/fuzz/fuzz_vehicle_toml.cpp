// libFuzzer: the vehicle-file TOML loader (sim/config/vehicle_toml) takes any text without a
// crash or a hang: either an error that names the source ("veh.toml:..." or "veh.toml: ...")
// and leaves the parameters as they were, or parameters check_vehicle_params() accepts, which
// write out and load back to the same parameters and the same text (the header's promise).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "firmware/vehicle/param_hash.hpp"
#include "firmware/vehicle/vehicle_params.hpp"
#include "sim/config/vehicle_toml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace busrange;
  const std::string text(reinterpret_cast<const char*>(data), size);
  VehicleParams params = kXcelsiorCharge40;
  params.curb_mass_kg = 12345.5;  // not the default: a failed load must keep it
  const std::uint32_t before = param_hash(params);
  std::string error;
  if (!sim::parse_vehicle_toml(text, "veh.toml", params, error)) {
    if (error.rfind("veh.toml", 0) != 0) std::abort();  // every error names the file
    if (param_hash(params) != before) std::abort();      // a failed load changes nothing
    return 0;
  }
  if (check_vehicle_params(params).field != nullptr) std::abort();
  std::ostringstream once;
  sim::write_vehicle_toml(params, once);
  VehicleParams again = kXcelsiorCharge40;
  if (!sim::parse_vehicle_toml(once.str(), "again.toml", again, error)) std::abort();
  if (param_hash(again) != param_hash(params)) std::abort();
  std::ostringstream twice;
  sim::write_vehicle_toml(again, twice);
  if (once.str() != twice.str()) std::abort();
  return 0;
}
