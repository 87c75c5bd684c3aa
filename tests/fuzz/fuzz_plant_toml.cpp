// libFuzzer: the plant-file TOML loader (sim/vbus/plant/plant_toml) takes any text without a
// crash or a hang: either an error that names a file (the plant file, "plant.toml:..." or
// "plant.toml: ...", or the vehicle file it names) and leaves the parameters as they were, or
// parameters that check_plant_params() accepts, their vehicle part check_vehicle_params() too.
// A `vehicle = "..."` key is read relative to BUSRANGE_FUZZ_PLANT_DIR (data/plant, so the
// seeds' "../vehicles/..." load); an input that names a device or process file (/dev, /proc,
// /sys: stdin or a never-ending stream) is skipped, it would test the machine, not the loader.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "firmware/vehicle/param_hash.hpp"
#include "firmware/vehicle/vehicle_params.hpp"
#include "sim/vbus/plant/plant_params.hpp"
#include "sim/vbus/plant/plant_toml.hpp"

#ifndef BUSRANGE_FUZZ_PLANT_DIR
#error "BUSRANGE_FUZZ_PLANT_DIR: the folder a plant file's vehicle path is relative to"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace busrange;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const char* special : {"/dev", "/proc", "/sys"}) {
    if (text.find(special) != std::string::npos) return 0;
  }
  sim::PlantParams plant;
  plant.ambient_C = 12.25;  // not the defaults: a failed load must keep them
  plant.vehicle.curb_mass_kg = 12345.5;
  const std::uint32_t before = param_hash(plant.vehicle);
  std::string error;
  if (!sim::parse_plant_toml(text, "plant.toml", BUSRANGE_FUZZ_PLANT_DIR, plant, error)) {
    if (error.empty() || error.find(": ") == std::string::npos) std::abort();
    // the plant file, or the vehicle file it names (a path, relative to the plant's folder)
    if (error.rfind("plant.toml", 0) != 0 && error.rfind(BUSRANGE_FUZZ_PLANT_DIR, 0) != 0 && error[0] != '/') {
      std::abort();
    }
    if (plant.ambient_C != 12.25 || param_hash(plant.vehicle) != before) std::abort();  // unchanged
    return 0;
  }
  if (!sim::check_plant_params(plant).key.empty()) std::abort();
  if (check_vehicle_params(plant.vehicle).field != nullptr) std::abort();
  return 0;
}
