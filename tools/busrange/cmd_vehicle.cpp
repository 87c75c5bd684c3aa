// busrange vehicle: print or check vehicle parameter files.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "tools/busrange/command.hpp"
#include "firmware/vehicle/param_hash.hpp"
#include "tools/busrange/json_writer.hpp"
#include "sim/config/vehicle_toml.hpp"

namespace busrange::cli {
namespace {

struct VehicleArgs {
  std::string file;
  bool json = false;
};

VehicleParams load_or_default(const std::string& file) {
  VehicleParams p = kXcelsiorCharge40;
  std::string error;
  if (!file.empty()) {
    if (const Status s = sim::load_vehicle_file(file, p, error); s != Status::kOk) {
      std::fprintf(stderr, "busrange vehicle: %s\n", error.c_str());
      throw Exit{exit_code_for(s)};
    }
  }
  return p;
}

void setup(CLI::App& root) {
  CLI::App* vehicle = root.add_subcommand("vehicle", "Print or check vehicle parameter files (TOML)");
  vehicle->require_subcommand(1);

  auto dump_args = std::make_shared<VehicleArgs>();
  CLI::App* dump = vehicle->add_subcommand(
      "dump", "Write a complete vehicle file (every key, with its source) to standard output");
  dump->add_option("file", dump_args->file, "Vehicle file to start from (default: the built-in bus)");
  dump->callback([dump_args] { sim::write_vehicle_toml(load_or_default(dump_args->file), std::cout); });

  auto check_args = std::make_shared<VehicleArgs>();
  CLI::App* check = vehicle->add_subcommand("check", "Load a vehicle file and print its parameter hash");
  check->add_option("file", check_args->file, "Vehicle file (default: the built-in bus)");
  check->add_flag("--json", check_args->json, "Print the result as JSON");
  check->callback([check_args] {
    const VehicleParams p = load_or_default(check_args->file);
    char hash[16];
    std::snprintf(hash, sizeof hash, "0x%08x", static_cast<unsigned>(param_hash(p)));
    if (check_args->json) {
      JsonWriter j;
      j.begin().str("file", check_args->file).str("param_hash", hash).num("total_mass_kg", p.total_mass_kg());
      j.num("nominal_energy_kWh", p.capacity_Ah * p.pack_ocv_V(0.5) / 1000.0).end();
      std::printf("%s\n", j.text().c_str());
    } else {
      std::printf("%s: ok, parameter hash %s\n",
                  check_args->file.empty() ? "built-in bus" : check_args->file.c_str(), hash);
    }
  });
}

BUSRANGE_COMMAND(setup);

}  // namespace
}  // namespace busrange::cli
