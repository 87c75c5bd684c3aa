#include "sim/config/vehicle_toml.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstring>
#include <map>
#include <ostream>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "firmware/vehicle/param_hash.hpp"
#include "sim/common/read_text_file.hpp"
#include "sim/common/toml_text.hpp"

namespace busrange::sim {
namespace {

// Where each default comes from (the comments of vehicle_params.hpp), for the files
// write_vehicle_toml() writes. A field without an entry here fails the tests.
constexpr std::pair<std::string_view, std::string_view> kFieldComments[] = {
    {"curb_mass_kg", "Table 1/2: 28,850 lb curb weight"},
    {"payload_kg", "passengers and load; full: 18813 - 13086 = 5727 kg"},
    {"max_payload_kg", "Table 2: 84 passengers x 150 lb (68 kg)"},
    {"rotating_mass_fraction", "Table 2: M_eff = 1.1 M; M_eq = 0.1 x curb mass (rotating parts do not grow with payload)"},
    {"air_density_kg_m3", "Table 2: sea level"},
    {"drag_coefficient", "Table 2"},
    {"frontal_area_m2", "Table 2: 90 % of width x height"},
    {"rolling_resistance", "Table 2: Continental, approximate maximum"},
    {"gravity_m_s2", "standard gravity"},
    {"tire_radius_m", "Table 2: 305/70R22.5"},
    {"loaded_radius_factor", "eq. 5: R_w,loaded = 0.98 R_w (torque arm)"},
    {"effective_radius_factor", "eq. 7: R_w,eff = 0.95 R_w (rolling radius)"},
    {"final_drive_ratio", "thesis tau_diff (wheel/motor speed): 5.68:1"},
    {"final_drive_efficiency", "not given; a single-reduction hypoid axle (ZF AVE 130 class) is 0.96-0.98"},
    {"motor_max_torque_Nm", "Table 1: 1,033 lb-ft"},
    {"motor_max_power_W", "Table 1: 160 kW (base speed 160e3/1400 = 114 rad/s)"},
    {"motor_max_speed_rad_s", "not given; ~4200 rpm, 70 mph at the 5.68:1 axle"},
    {"willans_efficiency", "not given; Willans slope e, 92-94 % at rated load (thesis Figure 4 shape)"},
    {"willans_loss_torque_Nm", "not given; Willans T_loss, speed-proportional spinning loss"},
    {"regen_efficiency_vs_soc", "eq. 11, table not given: fitted by least squares to the regen network's training set (tools/train-regen.sh, data/nn/training.txt); flat below 0.85, where the pack takes charge freely; 0 at full charge"},
    {"inverter_efficiency", "thesis: eta_M-Inv = 0.95"},
    {"capacity_Ah", "Table 2: C_nom, from dyno data"},
    {"r_discharge_ohm", "Table 2: R0, pack level (fitted on pack data)"},
    {"r_charge_ohm", "Table 2 gives one R0; eq. 16 allows two"},
    {"cells_series", "not given; 440 kWh / 841.13 Ah / 3.716 V (mean cell OCV) = 140.8"},
    {"cells_parallel", "not given; 841.13 Ah / 5.0 Ah per cell"},
    {"cell_ocv_vs_soc", "per cell, LG M50 from PyBaMM Chen2020 electrode OCPs (data/ocv/, BSD-3)"},
    {"max_discharge_current_A", "not given (BMS); ~1.6C peak"},
    {"max_charge_current_A", "not given (BMS); ~0.5C peak regen / depot charge"},
    {"min_cell_voltage_V", "not given (BMS); under load"},
    {"max_cell_voltage_V", "not given (BMS)"},
    {"aux_power_W", "a 40-ft bus without HVAC: air compressor, steering pump, 24 V DC-DC, lights"},
    {"reserve_soc", "SoC kept in reserve: range counts down to it"},
};

std::string_view comment_for(std::string_view name) {
  for (const auto& [field, comment] : kFieldComments) {
    if (field == name) return comment;
  }
  return {};
}

// --- Loading ------------------------------------------------------------------------

// The sections and keys a file may use, from visit_vehicle_params().
struct KnownFields {
  std::map<std::string, std::vector<std::string>, std::less<>> by_section;
  template <typename Field, typename... TableAxes>
  void operator()(const char* section, const char* name, const Field&, TableAxes...) {
    by_section[section].push_back(name);
  }
};

// Applies the file's values to the fields it names; stops at the first error.
struct Overrides {
  const toml::table& root;
  const std::string& source;
  std::string error;
  struct SetAt {
    toml::source_region at;
    std::string key;  // section.name
  };
  std::map<std::string, SetAt, std::less<>> set_at;  // field -> its key in the file

  const toml::node* find(const char* section, const char* name) {
    if (!error.empty()) return nullptr;
    const toml::table* table = root[section].as_table();
    const toml::node* node = table ? table->get(name) : nullptr;
    if (node) set_at[name] = SetAt{node->source(), std::string(section) + "." + name};
    return node;
  }
  bool fail(const toml::source_region& at, const std::string& what) {
    error = location(source, at) + ": " + what;
    return false;
  }
  bool fail(const toml::node& at, const std::string& what) { return fail(at.source(), what); }
  bool number(const toml::node& n, const std::string& key, double& out) {
    if (const auto* f = n.as_floating_point()) {
      out = f->get();
    } else if (const auto* i = n.as_integer()) {
      out = static_cast<double>(i->get());
    } else {
      return fail(n, key + ": expected a number, got " + type_name(n));
    }
    return true;
  }

  void operator()(const char* section, const char* name, double& field) {
    if (const toml::node* n = find(section, name)) {
      double v = 0.0;
      if (number(*n, std::string(section) + "." + name, v)) field = v;
    }
  }
  void operator()(const char* section, const char* name, int& field) {
    const toml::node* n = find(section, name);
    if (!n) return;
    const std::string key = std::string(section) + "." + name;
    const auto* i = n->as_integer();
    if (!i) {
      fail(*n, key + ": expected an integer, got " + type_name(*n));
    } else if (i->get() < INT_MIN || i->get() > INT_MAX) {
      fail(*n, key + ": " + std::to_string(i->get()) + " does not fit in an int");
    } else {
      field = static_cast<int>(i->get());
    }
  }
  template <std::size_t N>
  void operator()(const char* section, const char* name, numerics::Table1D<double, N>& field,
                  const char* x_name, const char* y_name) {
    const toml::node* n = find(section, name);
    if (!n) return;
    const std::string key = std::string(section) + "." + name;
    const toml::table* table = n->as_table();
    if (!table) {
      fail(*n, key + ": expected a table { " + x_name + " = [...], " + y_name + " = [...] }, got " + type_name(*n));
      return;
    }
    for (const auto& entry : *table) {
      const toml::key& axis = entry.first;
      if (axis != x_name && axis != y_name) {
        fail(axis.source(), key + ": unknown key \"" + std::string(axis.str()) + "\" (expected " + x_name + " and " + y_name +
                        ")");
        return;
      }
    }
    numerics::Table1D<double, N> t{};
    std::size_t sizes[2] = {};
    const char* axes[2] = {x_name, y_name};
    for (int a = 0; a < 2; ++a) {
      const std::string axis_key = key + "." + axes[a];
      const toml::node* axis = table->get(axes[a]);
      if (!axis) {
        fail(*n, axis_key + " is missing (a table gives both " + x_name + " and " + y_name + ")");
        return;
      }
      const toml::array* values = axis->as_array();
      if (!values) {
        fail(*axis, axis_key + ": expected an array of numbers, got " + type_name(*axis));
        return;
      }
      if (values->size() < 2 || values->size() > N) {
        fail(*axis, axis_key + ": " + std::to_string(values->size()) + " points; the table holds 2 to " +
                        std::to_string(N));
        return;
      }
      auto& out = a == 0 ? t.x : t.y;
      for (std::size_t k = 0; k < values->size(); ++k) {
        if (!number((*values)[k], axis_key + "[" + std::to_string(k) + "]", out[k])) return;
      }
      sizes[a] = values->size();
    }
    if (sizes[0] != sizes[1]) {
      fail(*n, key + ": " + x_name + " has " + std::to_string(sizes[0]) + " points but " + y_name + " has " +
                   std::to_string(sizes[1]));
      return;
    }
    t.size = sizes[0];
    field = t;
  }
};

}  // namespace

bool parse_vehicle_toml(const std::string& text, const std::string& source_name, VehicleParams& out,
                        std::string& error) {
  toml::table root;
  if (!parse_toml_text(text, source_name, root, error)) return false;

  KnownFields known;
  visit_vehicle_params(kXcelsiorCharge40, known);
  for (const auto& [section_key, section] : root) {
    const auto fields = known.by_section.find(section_key.str());
    if (fields == known.by_section.end()) {
      error = location(source_name, section_key.source()) + ": unknown section [" + std::string(section_key.str()) +
              "] (sections: body, wheel, final_drive, motor, inverter, battery, aux, range)";
      return false;
    }
    const toml::table* table = section.as_table();
    if (!table) {
      error = location(source_name, section.source()) + ": " + std::string(section_key.str()) +
              " must be a table ([" + std::string(section_key.str()) + "]), got " + type_name(section);
      return false;
    }
    for (const auto& [key, value] : *table) {
      if (std::find(fields->second.begin(), fields->second.end(), key.str()) == fields->second.end()) {
        error = location(source_name, key.source()) + ": unknown key \"" + std::string(key.str()) + "\" in [" +
                std::string(section_key.str()) + "]";
        return false;
      }
    }
  }

  VehicleParams params = kXcelsiorCharge40;
  Overrides overrides{root, source_name, {}, {}};
  visit_vehicle_params(params, overrides);
  if (!overrides.error.empty()) {
    error = overrides.error;
    return false;
  }
  if (const InvalidField bad = check_vehicle_params(params); bad.field != nullptr) {
    // A field can be invalid through another one (min_cell_voltage_V vs the maximum),
    // so the file may not name it: then there is no line to point at.
    const auto at = overrides.set_at.find(bad.field);
    const std::string where = at == overrides.set_at.end() ? source_name : location(source_name, at->second.at);
    const std::string key = at == overrides.set_at.end() ? bad.field : at->second.key;
    error = where + ": " + key + " is implausible: " + bad.rule + " (check_vehicle_params() in " +
            "firmware/vehicle/vehicle_params.hpp)";
    return false;
  }
  out = params;
  return true;
}

Status load_vehicle_file(const std::string& path, VehicleParams& out, std::string& error) {
  std::string text;
  if (const Status s = read_text_file(path, text, error, kTomlMaxBytes); s != Status::kOk) return s;
  return parse_vehicle_toml(text, path, out, error) ? Status::kOk : Status::kParseError;
}

// --- Writing ------------------------------------------------------------------------

namespace {

template <std::size_t N>
std::string toml_array(const std::array<double, N>& values, std::size_t size) {
  std::string s = "[";
  for (std::size_t i = 0; i < size && i < N; ++i) s += (i ? ", " : "") + toml_float(values[i]);
  return s + "]";
}

// The TOML text of each value; the same text means the same value (shortest form).
std::string value_text(double v) { return toml_float(v); }
std::string value_text(int v) { return std::to_string(v); }
template <std::size_t N>
std::string value_text(const numerics::Table1D<double, N>& t) {
  return toml_array(t.x, t.size) + " " + toml_array(t.y, t.size);
}

// The defaults' value texts in visit order, for the comments of a non-default file.
struct DefaultTexts {
  std::vector<std::string> texts;
  template <typename Field, typename... TableAxes>
  void operator()(const char*, const char*, const Field& field, TableAxes...) {
    texts.push_back(value_text(field));
  }
};

struct Writer {
  std::ostream& os;
  const std::vector<std::string>& defaults;
  std::size_t index = 0;
  std::string_view section;

  void start(const char* s) {
    if (section == s) return;
    os << (section.empty() ? "" : "\n") << "[" << s << "]\n";
    section = s;
  }
  std::string comment(const char* name, const std::string& text) {
    const std::string& default_text = defaults[index++];
    return std::string(comment_for(name)) + (text == default_text ? "" : " (default " + default_text + ")");
  }
  template <typename Scalar>
  void operator()(const char* s, const char* name, const Scalar& v) {
    start(s);
    const std::string text = value_text(v);
    os << name << " = " << text << "  # " << comment(name, text) << "\n";
  }
  template <std::size_t N>
  void operator()(const char* s, const char* name, const numerics::Table1D<double, N>& t, const char* x_name,
                  const char* y_name) {
    start(s);
    // Dotted keys: a table in the middle of its section, each array on its own line.
    os << "# " << name << ": " << comment(name, value_text(t)) << "\n"
       << name << "." << x_name << " = " << toml_array(t.x, t.size) << "\n"
       << name << "." << y_name << " = " << toml_array(t.y, t.size) << "\n";
  }
};

}  // namespace

void write_vehicle_toml(const VehicleParams& p, std::ostream& os) {
  os << "# busrange vehicle file (sim/config/vehicle_toml.hpp). SI units: kg, m, s, N, W, A, V, Ohm;\n"
        "# the OCV table is per cell. Every key is optional: a missing one keeps the default\n"
        "# (busrange::kXcelsiorCharge40, the New Flyer Xcelsior CHARGE NG 40 of the thesis).\n"
        "# Comments give the source of each default (\"Table n\", \"eq. n\": the thesis').\n\n";
  DefaultTexts defaults;
  visit_vehicle_params(kXcelsiorCharge40, defaults);
  Writer writer{os, defaults.texts, 0, {}};
  visit_vehicle_params(p, writer);
}

}  // namespace busrange::sim
