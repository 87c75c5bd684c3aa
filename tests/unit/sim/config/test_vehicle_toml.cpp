// Vehicle files: the bundled ones, overrides, the writer's round trip, and each error.
#include "sim/config/vehicle_toml.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "firmware/vehicle/param_hash.hpp"

namespace busrange::sim {
namespace {

const std::string kDataDir = BUSRANGE_DATA_DIR;

// Every field as numbers (a table as size, x..., y...), named, for field-by-field checks.
struct Flatten {
  std::vector<std::pair<std::string, std::vector<double>>> fields;
  void operator()(const char*, const char* name, const double& v) { fields.push_back({name, {v}}); }
  void operator()(const char*, const char* name, const int& v) { fields.push_back({name, {double(v)}}); }
  template <std::size_t N>
  void operator()(const char*, const char* name, const numerics::Table1D<double, N>& t, const char*, const char*) {
    std::vector<double> v{double(t.size)};
    for (std::size_t i = 0; i < t.size; ++i) v.push_back(t.x[i]);
    for (std::size_t i = 0; i < t.size; ++i) v.push_back(t.y[i]);
    fields.push_back({name, v});
  }
};

void expect_same(const VehicleParams& a, const VehicleParams& b) {
  Flatten fa, fb;
  visit_vehicle_params(a, fa);
  visit_vehicle_params(b, fb);
  ASSERT_EQ(fa.fields.size(), fb.fields.size());
  for (std::size_t i = 0; i < fa.fields.size(); ++i) {
    EXPECT_EQ(fa.fields[i].second, fb.fields[i].second) << fa.fields[i].first;
  }
  EXPECT_EQ(param_hash(a), param_hash(b));
}

TEST(VehicleToml, TheBundledDefaultFileIsExactlyTheDefaultBus) {
  VehicleParams p{};
  p.curb_mass_kg = 1.0;  // the loader must start from the defaults, not from `out`
  std::string error;
  ASSERT_EQ(load_vehicle_file(kDataDir + "/vehicles/xcelsior_charge_ng40.toml", p, error), Status::kOk) << error;
  expect_same(p, kXcelsiorCharge40);
  EXPECT_EQ(p.cell_ocv_vs_soc.size, 21u);
  EXPECT_EQ(p.cell_ocv_vs_soc.y[20], 4.1867);
  EXPECT_EQ(p.regen_efficiency_vs_soc.x[1], 0.9);
}

TEST(VehicleToml, TheBundledFileIsWhatTheWriterWrites) {
  std::ifstream file(kDataDir + "/vehicles/xcelsior_charge_ng40.toml");
  std::stringstream bundled, written;
  bundled << file.rdbuf();
  write_vehicle_toml(kXcelsiorCharge40, written);
  EXPECT_EQ(bundled.str(), written.str()) << "regenerate data/vehicles/xcelsior_charge_ng40.toml";
}

TEST(VehicleToml, FullLoadExampleOverridesOnlyThePayload) {
  VehicleParams p;
  std::string error;
  ASSERT_EQ(load_vehicle_file(kDataDir + "/vehicles/xcelsior_full_load.toml", p, error), Status::kOk) << error;
  EXPECT_EQ(p.payload_kg, 5727.0);
  p.payload_kg = kXcelsiorCharge40.payload_kg;
  expect_same(p, kXcelsiorCharge40);
}

VehicleParams parse_ok(const std::string& text) {
  VehicleParams p;
  std::string error;
  EXPECT_TRUE(parse_vehicle_toml(text, "v.toml", p, error)) << error;
  return p;
}

TEST(VehicleToml, OverridesTheKeysGivenAndKeepsTheRest) {
  const VehicleParams p = parse_ok(
      "[body]\ncurb_mass_kg = 12000   # an integer for a double\ndrag_coefficient = 0.6\n"
      "[battery]\ncells_series = 150\n"
      "cell_ocv_vs_soc = { soc = [0, 0.5, 1], ocv_V = [3.0, 3.7, 4.2] }\n");
  EXPECT_EQ(p.curb_mass_kg, 12000.0);
  EXPECT_EQ(p.drag_coefficient, 0.6);
  EXPECT_EQ(p.cells_series, 150);
  EXPECT_EQ(p.cell_ocv_vs_soc.size, 3u);
  EXPECT_EQ(p.cell_ocv_vs_soc(0.75), 3.95);
  EXPECT_EQ(p.cells_parallel, kXcelsiorCharge40.cells_parallel);
  EXPECT_EQ(p.frontal_area_m2, kXcelsiorCharge40.frontal_area_m2);
}

TEST(VehicleToml, AcceptsATableAsItsOwnSection) {
  const VehicleParams p = parse_ok("[motor.regen_efficiency_vs_soc]\nsoc = [0.0, 1.0]\nefficiency = [0.9, 0.1]\n");
  EXPECT_EQ(p.regen_efficiency_vs_soc.size, 2u);
  EXPECT_EQ(p.regen_efficiency_vs_soc(0.5), 0.5);
}

TEST(VehicleToml, AnEmptyFileIsTheDefaultBus) { expect_same(parse_ok(""), kXcelsiorCharge40); }

// Each field moved off its default by an awkward amount (long mantissas), still valid.
struct Perturb {
  void operator()(const char*, const char*, double& v) { v = v * 1.01 + 1e-3 / 3.0; }
  void operator()(const char*, const char*, int& v) { v += 7; }
  template <std::size_t N>
  void operator()(const char*, const char*, numerics::Table1D<double, N>& t, const char*, const char*) {
    t.size -= 1;
    for (std::size_t i = 0; i < t.size; ++i) {
      t.x[i] = t.x[i] / 3.0;
      t.y[i] = t.y[i] * 0.99 + 1e-3 / 7.0;
    }
    for (std::size_t i = t.size; i < N; ++i) t.x[i] = t.y[i] = 0.0;  // the loader zeroes the rest
  }
};

TEST(VehicleToml, WhatIsWrittenLoadsBackExactly) {
  VehicleParams p = kXcelsiorCharge40;
  Perturb perturb;
  visit_vehicle_params(p, perturb);
  ASSERT_EQ(first_invalid_field(p), nullptr) << first_invalid_field(p);
  std::stringstream text;
  write_vehicle_toml(p, text);
  expect_same(parse_ok(text.str()), p);
  EXPECT_NE(text.str().find("cells_series = 148  # not given; 440 kWh / 841.13 Ah / 3.716 V (mean cell OCV) = 140.8 "
                            "(default 141)\n"),
            std::string::npos)
      << text.str();
}

std::string parse_error(const std::string& text) {
  VehicleParams p = kXcelsiorCharge40;
  p.payload_kg = 42.0;
  std::string error;
  EXPECT_FALSE(parse_vehicle_toml(text, "v.toml", p, error));
  EXPECT_EQ(p.payload_kg, 42.0);  // untouched on failure
  return error;
}

TEST(VehicleTomlErrors, SyntaxErrorsGiveLineAndColumn) {
  const std::string e = parse_error("[body]\ncurb_mass_kg = 13086.0\npayload_kg = = 3\n");
  EXPECT_EQ(e.rfind("v.toml:3:", 0), 0u) << e;
}

TEST(VehicleTomlErrors, UnknownSectionsAndKeys) {
  EXPECT_EQ(parse_error("[body]\ncurb_mass_kg = 1.0\n[engine]\nbore = 1\n"),
            "v.toml:3:2: unknown section [engine] (sections: body, wheel, final_drive, motor, inverter, battery, aux, "
            "range)");
  EXPECT_EQ(parse_error("[body]\ncurb_mass_kg = 1.0\n  mass = 2.0\n"), "v.toml:3:3: unknown key \"mass\" in [body]");
  // A real field in the wrong section is unknown there.
  EXPECT_EQ(parse_error("[wheel]\ncurb_mass_kg = 1.0\n"), "v.toml:2:1: unknown key \"curb_mass_kg\" in [wheel]");
  EXPECT_EQ(parse_error("[battery]\ncell_ocv_vs_soc = { soc = [0, 1], ocv_V = [3, 4], t = [1, 2] }\n"),
            "v.toml:2:51: battery.cell_ocv_vs_soc: unknown key \"t\" (expected soc and ocv_V)");
}

TEST(VehicleTomlErrors, WrongTypes) {
  EXPECT_EQ(parse_error("body = 3\n"), "v.toml:1:8: body must be a table ([body]), got an integer");
  EXPECT_EQ(parse_error("[body]\ncurb_mass_kg = \"heavy\"\n"),
            "v.toml:2:16: body.curb_mass_kg: expected a number, got a string");
  EXPECT_EQ(parse_error("[battery]\ncells_series = 141.0\n"),
            "v.toml:2:16: battery.cells_series: expected an integer, got a float");
  EXPECT_EQ(parse_error("[battery]\ncells_series = 3000000000\n"),
            "v.toml:2:16: battery.cells_series: 3000000000 does not fit in an int");
  EXPECT_EQ(parse_error("[battery]\ncell_ocv_vs_soc = [3.0, 4.0]\n"),
            "v.toml:2:19: battery.cell_ocv_vs_soc: expected a table { soc = [...], ocv_V = [...] }, got an array");
  EXPECT_EQ(parse_error("[battery]\ncell_ocv_vs_soc = { soc = [0, 1], ocv_V = 4 }\n"),
            "v.toml:2:43: battery.cell_ocv_vs_soc.ocv_V: expected an array of numbers, got an integer");
  EXPECT_EQ(parse_error("[battery]\ncell_ocv_vs_soc = { soc = [0, \"half\"], ocv_V = [3, 4] }\n"),
            "v.toml:2:31: battery.cell_ocv_vs_soc.soc[1]: expected a number, got a string");
}

TEST(VehicleTomlErrors, BadTables) {
  std::string many = "[battery]\ncell_ocv_vs_soc.soc = [";
  for (int i = 0; i < 33; ++i) many += std::to_string(i) + (i < 32 ? ", " : "]\n");
  EXPECT_EQ(parse_error(many + "cell_ocv_vs_soc.ocv_V = [1, 2]\n"),
            "v.toml:2:23: battery.cell_ocv_vs_soc.soc: 33 points; the table holds 2 to 32");
  EXPECT_EQ(parse_error("[motor]\nregen_efficiency_vs_soc = { soc = [0.5], efficiency = [0.9] }\n"),
            "v.toml:2:35: motor.regen_efficiency_vs_soc.soc: 1 points; the table holds 2 to 16");
  EXPECT_EQ(parse_error("[motor]\nregen_efficiency_vs_soc = { soc = [0, 1] }\n"),
            "v.toml:2:27: motor.regen_efficiency_vs_soc.efficiency is missing (a table gives both soc and efficiency)");
  EXPECT_EQ(parse_error("[motor]\nregen_efficiency_vs_soc = { soc = [0, 0.5, 1], efficiency = [0.9, 0.1] }\n"),
            "v.toml:2:27: motor.regen_efficiency_vs_soc: soc has 3 points but efficiency has 2");
}

TEST(VehicleTomlErrors, ValuesTheRangeChecksReject) {
  const std::string tail = " (check_vehicle_params() in firmware/vehicle/vehicle_params.hpp)";
  EXPECT_EQ(parse_error("[body]\npayload_kg = -1.0\n"),
            "v.toml:2:14: body.payload_kg is implausible: within 0..max_payload_kg" + tail);
  EXPECT_EQ(parse_error("[battery]\ncell_ocv_vs_soc = { soc = [0, 1], ocv_V = [4, 3] }\n"),
            "v.toml:2:19: battery.cell_ocv_vs_soc is implausible: soc and ocv_V strictly increasing, soc within 0..1, "
            "ocv_V within 1..5 V (lithium cells: 1.5 V for titanate at empty, 4.4 V the highest charge voltage)" + tail);
  // Invalid through another key: the file does not name the field, so no line.
  EXPECT_EQ(parse_error("[battery]\nmax_cell_voltage_V = 2.0\n"),
            "v.toml: min_cell_voltage_V is implausible: within 0..max_cell_voltage_V" + tail);
}

// Absurd finite values (issue 15): each refused at its key's line, with the bound and its reason.
TEST(VehicleTomlErrors, AbsurdFiniteValuesAreRefusedAtTheirLine) {
  const struct {
    const char* text;
    const char* starts;
  } cases[] = {
      {"[body]\ncurb_mass_kg = 1e30\n", "v.toml:2:16: body.curb_mass_kg is implausible: within 1,000..60,000 kg"},
      {"[body]\ncurb_mass_kg = nan\n", "v.toml:2:16: body.curb_mass_kg is implausible"},
      {"[battery]\ncapacity_Ah = -841\n", "v.toml:2:15: battery.capacity_Ah is implausible: within 0..10,000 Ah"},
      {"[battery]\ncapacity_Ah = 1e9\n", "v.toml:2:15: battery.capacity_Ah is implausible"},
      {"[battery]\ncells_series = 0\n", "v.toml:2:16: battery.cells_series is implausible: within 1..600"},
      {"[battery]\ncells_parallel = 1000000\n", "v.toml:2:18: battery.cells_parallel is implausible"},
      {"[battery]\ncell_ocv_vs_soc = { soc = [0, 0.5, 1], ocv_V = [3.0, 3.9, 3.5] }\n",
       "v.toml:2:19: battery.cell_ocv_vs_soc is implausible"},
      {"[battery]\ncell_ocv_vs_soc = { soc = [0, 1], ocv_V = [300, 420] }\n",  // pack volts, not cell
       "v.toml:2:19: battery.cell_ocv_vs_soc is implausible"},
      {"[battery]\ncell_ocv_vs_soc = { soc = [0, 100], ocv_V = [3, 4] }\n",  // SoC in percent
       "v.toml:2:19: battery.cell_ocv_vs_soc is implausible"},
      {"[body]\nfrontal_area_m2 = 772\n", "v.toml:2:19: body.frontal_area_m2 is implausible"},
      {"[wheel]\ntire_radius_m = 492.9\n", "v.toml:2:17: wheel.tire_radius_m is implausible"},  // mm
      {"[motor]\nmotor_max_power_W = 160\nmotor_max_torque_Nm = 1e7\n", "v.toml:3:23: motor.motor_max_torque_Nm is implausible"},
      {"[motor]\nmotor_max_speed_rad_s = 4200\n", "v.toml:2:25: motor.motor_max_speed_rad_s is implausible"},  // rpm
      {"[aux]\naux_power_W = 5e9\n", "v.toml:2:15: aux.aux_power_W is implausible"},
  };
  for (const auto& c : cases) {
    const std::string e = parse_error(c.text);
    EXPECT_EQ(e.rfind(c.starts, 0), 0u) << c.text << " gave: " << e;
  }
  // Every bundled vehicle is plausible (so is the default, a static_assert).
  for (const char* f : {"xcelsior_charge_ng40.toml", "xcelsior_full_load.toml"}) {
    VehicleParams p;
    std::string error;
    EXPECT_EQ(load_vehicle_file(kDataDir + "/vehicles/" + f, p, error), Status::kOk) << error;
  }
}

TEST(VehicleTomlErrors, AMissingFile) {
  VehicleParams p;
  std::string error;
  EXPECT_EQ(load_vehicle_file(kDataDir + "/vehicles/none.toml", p, error), Status::kNotFound);
  EXPECT_EQ(error, kDataDir + "/vehicles/none.toml: cannot open: No such file or directory");
}

// Nesting is bounded however it is spelled (sim/common/toml_limits.hpp): a header, a top-level
// dotted key, a dotted key inside an inline table (32,700 segments crashed toml++ on a 1 MiB
// stack; the limit counted only headers and top-level keys), inline tables in inline tables,
// arrays. Shallow ones, numbers in inline tables and dots in strings are no nesting.
TEST(VehicleTomlErrors, NestingIsBoundedInEveryKindOfKey) {
  const auto dotted = [](int n) {
    std::string s = "a";
    for (int i = 1; i < n; ++i) s += ".a";
    return s;
  };
  const std::string deep = "v.toml:1: nested deeper than 32 levels";
  EXPECT_EQ(parse_error("[" + dotted(50000) + "]\n"), deep);
  EXPECT_EQ(parse_error(dotted(40) + " = 1\n"), deep);
  EXPECT_EQ(parse_error("x = {" + dotted(32700) + " = 1}\n"), deep);
  EXPECT_EQ(parse_error("x = {b = 1, " + dotted(40) + " = 1}\n"), deep);
  EXPECT_EQ(parse_error("x = [{" + dotted(20) + " = {" + dotted(20) + " = 1}}]\n"), deep);
  EXPECT_EQ(parse_error("x = [\n  {" + dotted(40) + " = 1},\n]\n"), "v.toml:2: nested deeper than 32 levels");
  EXPECT_EQ(parse_error("x = " + std::string(40, '[') + std::string(40, ']') + "\n"), deep);
  // within the limit: the loader's own message, not the limit's
  const std::string shallow = parse_error("x = {" + dotted(20) + " = 1, c = {d.e = 2.5}, f = [1.5, 2.5]}\n");
  EXPECT_EQ(shallow.find("nested deeper"), std::string::npos) << shallow;
  const std::string dots_in_strings = parse_error("x = {\"" + dotted(40) + "\" = '" + dotted(40) + "'}\n");
  EXPECT_EQ(dots_in_strings.find("nested deeper"), std::string::npos) << dots_in_strings;
  parse_ok("[battery]\ncell_ocv_vs_soc = { soc = [0.0, 0.5, 1.0], ocv_V = [3.0, 3.7, 4.1] }\n");
}

TEST(VehicleToml, EveryFieldHasASourceComment) {
  std::stringstream text;
  write_vehicle_toml(kXcelsiorCharge40, text);
  std::string line;
  std::size_t keys = 0;
  while (std::getline(text, line)) {
    if (line.find(" = ") != std::string::npos) ++keys;
    // An empty comment ends a key line in "# " and a table's comment line in ": ".
    const std::string end = line.size() >= 2 ? line.substr(line.size() - 2) : line;
    EXPECT_TRUE(end != "# " && end != ": ") << line;
  }
  EXPECT_EQ(keys, 35u);  // 31 plain keys + 2 tables x 2 arrays
}

}  // namespace
}  // namespace busrange::sim
