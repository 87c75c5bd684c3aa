#include "sim/vbus/plant/plant_toml.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string_view>
#include <vector>

#include "sim/common/read_text_file.hpp"
#include "sim/common/toml_text.hpp"
#include "sim/config/vehicle_toml.hpp"

namespace busrange::sim {
namespace {

struct DoubleField {
  std::string_view section, key;
  double* value;
};
struct IntField {
  std::string_view section, key;
  int* value;
};
struct CurveField {
  std::string_view section, key;
  Curve* value;
};

struct Fields {
  std::vector<DoubleField> doubles;
  std::vector<IntField> ints;
  std::vector<CurveField> curves;
};

// Every key of the schema, bound to the field of `p` it sets.
Fields fields_of(PlantParams& p) {
  Fields f;
  f.doubles = {
      {"plant", "ambient_C", &p.ambient_C},
      {"plant", "driver_lag_s", &p.driver_lag_s},
      {"plant", "driver_max_accel_m_s2", &p.driver_max_accel_m_s2},
      {"plant", "passenger_kg", &p.passenger_kg},
      {"plant", "mean_boarding_per_stop", &p.mean_boarding_per_stop},
      {"plant", "payload_kg", &p.vehicle.payload_kg},
      {"motor", "copper_W_per_Nm2", &p.motor.copper_W_per_Nm2},
      {"motor", "iron_W_per_rad_s_1_5", &p.motor.iron_W_per_rad_s_1_5},
      {"motor", "windage_W_per_rad2_s2", &p.motor.windage_W_per_rad2_s2},
      {"motor", "standing_W", &p.motor.standing_W},
      {"inverter", "efficiency", &p.inverter.efficiency},
      {"brakes", "regen_max_decel_m_s2", &p.brakes.regen_max_decel_m_s2},
      {"brakes", "fade_start_m_s", &p.brakes.fade_start_m_s},
      {"brakes", "fade_end_m_s", &p.brakes.fade_end_m_s},
      {"brakes", "max_decel_m_s2", &p.brakes.max_decel_m_s2},
      {"pack", "ocv_temp_coeff_V_per_K", &p.pack.ocv_temp_coeff_V_per_K},
      {"pack", "polarisation_ohm", &p.pack.polarisation_ohm},
      {"pack", "polarisation_tau_s", &p.pack.polarisation_tau_s},
      {"pack", "heat_capacity_J_K", &p.pack.heat_capacity_J_K},
      {"pack", "ua_W_K", &p.pack.ua_W_K},
      {"pack", "heater_on_C", &p.pack.heater_on_C},
      {"pack", "heater_off_C", &p.pack.heater_off_C},
      {"pack", "heater_W", &p.pack.heater_W},
      {"pack", "chiller_on_C", &p.pack.chiller_on_C},
      {"pack", "chiller_off_C", &p.pack.chiller_off_C},
      {"pack", "chiller_heat_W", &p.pack.chiller_heat_W},
      {"pack", "chiller_electric_W", &p.pack.chiller_electric_W},
      {"pack", "initial_temp_C", &p.pack.initial_temp_C},
      {"motor_thermal", "heat_capacity_J_K", &p.motor_thermal.heat_capacity_J_K},
      {"motor_thermal", "ua_W_K", &p.motor_thermal.ua_W_K},
      {"aux", "base_W", &p.aux.base_W},
      {"aux", "cabin_setpoint_C", &p.aux.cabin_setpoint_C},
      {"aux", "cabin_ua_W_K", &p.aux.cabin_ua_W_K},
      {"aux", "door_ua_W_K", &p.aux.door_ua_W_K},
      {"aux", "cooling_cop", &p.aux.cooling_cop},
      {"aux", "heating_cop", &p.aux.heating_cop},
      {"aux", "hvac_fan_W", &p.aux.hvac_fan_W},
      {"aux", "hvac_max_W", &p.aux.hvac_max_W},
      {"aux", "layover_hvac_factor", &p.aux.layover_hvac_factor},
      {"aux", "solar_gain_W", &p.aux.solar_gain_W},
      {"aux", "compressor_W", &p.aux.compressor_W},
      {"aux", "air_capacity_l", &p.aux.air_capacity_l},
      {"aux", "air_leak_l_s", &p.aux.air_leak_l_s},
      {"aux", "air_per_door_cycle_l", &p.aux.air_per_door_cycle_l},
      {"aux", "air_per_brake_kJ_l", &p.aux.air_per_brake_kJ_l},
      {"aux", "compressor_l_s", &p.aux.compressor_l_s},
      {"aux", "door_W", &p.aux.door_W},
  };
  for (auto& [name, sensor] : p.sensors.channels()) {
    f.doubles.push_back({name, "offset", &sensor->offset});
    f.doubles.push_back({name, "gain_error", &sensor->gain_error});
    f.doubles.push_back({name, "noise_std", &sensor->noise_std});
  }
  const std::pair<std::string_view, double*> impairments[] = {
      {"jitter_std_ms", &p.sensors.drive.jitter_std_ms},
      {"drop_probability", &p.sensors.drive.drop_probability},
      {"gaps_per_hour", &p.sensors.drive.gaps_per_hour},
      {"gap_min_s", &p.sensors.drive.gap_min_s},
      {"gap_max_s", &p.sensors.drive.gap_max_s},
      {"rate_spread", &p.sensors.drive.rate_spread},
      {"max_latency_ms", &p.sensors.drive.max_latency_ms},
  };
  for (const auto& [key, value] : impairments) f.doubles.push_back({"drive_mode", key, value});
  f.ints = {
      {"motor", "speed_points", &p.motor.speed_points},
      {"motor", "torque_points", &p.motor.torque_points},
  };
  f.curves = {
      {"bms", "charge_current_vs_soc", &p.bms.charge_current_vs_soc},
      {"bms", "charge_derate_vs_temp", &p.bms.charge_derate_vs_temp},
      {"bms", "discharge_current_vs_soc", &p.bms.discharge_current_vs_soc},
      {"bms", "discharge_derate_vs_temp", &p.bms.discharge_derate_vs_temp},
      {"pack", "resistance_factor_vs_temp", &p.pack.resistance_factor_vs_temp},
      {"route", "grade_vs_distance", &p.grade_vs_distance},
  };
  return f;
}

std::string where(const std::string& source, const toml::node& n) {
  const auto& b = n.source().begin;
  return source + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": ";
}

bool read_array(const toml::node* n, std::vector<double>& out) {
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a) return false;
  out.clear();
  for (const toml::node& e : *a) {
    const auto v = e.value<double>();  // integers convert
    if (!v) return false;
    out.push_back(*v);
  }
  return true;
}

// Applies one [plant] or [plant.<section>] table.
bool apply_table(const toml::table& t, std::string_view section, Fields& f, const std::string& source,
                 std::string& error, std::map<std::string, std::string>& set_at) {
  for (const auto& [key_node, node] : t) {
    const std::string_view key = key_node.str();
    const std::string name = (section == "plant" ? "plant." : "plant." + std::string(section) + ".") + std::string(key);
    if (section == "plant" && node.is_table()) continue;  // a subsection, applied by the caller
    set_at[name] = where(source, node);
    bool known = false;
    for (auto& d : f.doubles) {
      if (d.section != section || d.key != key) continue;
      const auto v = node.value<double>();
      if (!v || node.is_boolean()) {
        error = where(source, node) + name + " must be a number";
        return false;
      }
      if (!std::isfinite(*v)) {
        error = where(source, node) + name + " must be a finite number";
        return false;
      }
      *d.value = *v;
      known = true;
    }
    for (auto& i : f.ints) {
      if (i.section != section || i.key != key) continue;
      const auto v = node.as_integer();
      if (!v) {
        error = where(source, node) + name + " must be an integer";
        return false;
      }
      *i.value = static_cast<int>(v->get());
      known = true;
    }
    for (auto& c : f.curves) {
      if (c.section != section || c.key != key) continue;
      const toml::table* ct = node.as_table();
      Curve curve;
      if (!ct || !read_array(ct->get("x"), curve.x) || !read_array(ct->get("y"), curve.y) || ct->size() != 2) {
        error = where(source, node) + name + " must be a table { x = [numbers], y = [numbers] }";
        return false;
      }
      for (const std::vector<double>* axis : {&curve.x, &curve.y}) {
        for (double v : *axis) {
          if (!std::isfinite(v)) {
            error = where(source, node) + name + ": every point must be a finite number";
            return false;
          }
        }
      }
      if (!curve.valid()) {
        error = where(source, node) + name + ": x and y need the same length (>= 2) and x must be strictly increasing";
        return false;
      }
      *c.value = std::move(curve);
      known = true;
    }
    if (!known) {
      error = where(source, node) + "unknown key " + name;
      return false;
    }
  }
  return true;
}

}  // namespace

bool parse_plant_toml(const std::string& text, const std::string& source_name, const std::string& base_dir,
                      PlantParams& out, std::string& error, Status* vehicle_status) {
  toml::table doc;
  if (!parse_toml_text(text, source_name, doc, error)) return false;
  PlantParams p;
  for (const auto& [key_node, node] : doc) {
    const std::string_view key = key_node.str();
    if (key == "plant" && node.is_table()) continue;
    if (key == "vehicle") {
      const auto file = node.value<std::string>();
      if (!file || file->empty()) {  // "" named no file: the error said ": cannot open"
        error = where(source_name, node) + "vehicle must be a file name";
        return false;
      }
      const std::string path = ((*file)[0] == '/' || base_dir.empty()) ? *file : base_dir + "/" + *file;
      if (const Status s = load_vehicle_file(path, p.vehicle, error); s != Status::kOk) {
        if (vehicle_status != nullptr) *vehicle_status = s;
        return false;
      }
      continue;
    }
    error = where(source_name, node) + "unknown key '" + std::string(key) + "' (expected vehicle or [plant])";
    return false;
  }
  Fields f = fields_of(p);
  std::map<std::string, std::string> set_at;  // key -> "file:line:column: " where the file sets it
  if (const toml::table* plant = doc["plant"].as_table()) {
    if (!apply_table(*plant, "plant", f, source_name, error, set_at)) return false;
    for (const auto& [key_node, node] : *plant) {
      if (!node.is_table()) continue;
      const std::string_view section = key_node.str();
      bool known = false;
      for (const char* s : {"motor", "inverter", "brakes", "bms", "pack", "motor_thermal", "aux", "route", "drive_mode"}) {
        known = known || section == s;
      }
      for (const auto& [name, sensor] : p.sensors.channels()) known = known || section == name;
      if (!known) {
        error = where(source_name, node) + "unknown section [plant." + std::string(section) + "]";
        return false;
      }
      if (!apply_table(*node.as_table(), section, f, source_name, error, set_at)) return false;
    }
  }
  if (const PlantFieldError bad = check_plant_params(p); !bad.key.empty()) {
    // The key's line if the file sets it (a section's bound: its first key), else the file.
    std::string at = source_name + ": ";
    for (const auto& [key, line] : set_at) {
      if (key == bad.key || key.rfind(bad.key + ".", 0) == 0) {
        at = line;
        break;
      }
    }
    error = at + bad.key + " is implausible: " + bad.rule + " (check_plant_params() in sim/vbus/plant/plant_params.cpp)";
    return false;
  }
  out = std::move(p);
  return true;
}

Status load_plant_file(const std::string& path, PlantParams& out, std::string& error) {
  std::string text;
  if (const Status s = read_text_file(path, text, error, kTomlMaxBytes); s != Status::kOk) return s;
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  Status vehicle = Status::kOk;
  if (parse_plant_toml(text, path, dir, out, error, &vehicle)) return Status::kOk;
  // A vehicle file that cannot be found or read is an I/O error (exit 4), as it would be alone.
  return vehicle == Status::kNotFound || vehicle == Status::kIoError ? vehicle : Status::kParseError;
}

}  // namespace busrange::sim
