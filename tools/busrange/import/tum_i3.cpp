#include "tools/busrange/import/tum_i3.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string_view>
#include <utility>

#include "dbc/busrange_dbc_bus.hpp"
#include "hal/log/candump_writer.hpp"
#include "sim/cycles/drive_cycle.hpp"
#include "sim/cycles/route_profile.hpp"

namespace busrange::import {
namespace {

namespace bus = busrange::dbc::bus;

constexpr std::size_t kMaxFileBytes = 256u << 20;  // a 10 Hz day is ~50 MB
constexpr double kMaxRowGap_s = 5.0;               // a longer gap in the 10 Hz data is refused
constexpr double kMinSocDrop = 0.01;               // the range truth needs 1 pp of SoC spent after t
constexpr std::uint16_t kRouteId = 1;
// The i3's cabin heater (a PTC) and compressor draw at most ~6 and ~3 kW; TripB02's CAN heating
// signal reads 20.01 and 40.04 kW in 1,483 rows while its LIN reading stays at 3-5 kW: values
// above this are not readings, and the last one below is held.
constexpr double kMaxAuxReading_kW = 10.0;

// A column: its name up to the unit's '[' (trimmed), its physical bounds.
struct Column {
  const char* name;
  double TripRow::*field;
  double lo, hi;
};
constexpr Column kColumns[] = {
    {"Time", &TripRow::time_s, 0, 1e6},
    {"Velocity", &TripRow::speed_kmh, 0, 250},
    {"Elevation", &TripRow::elevation_m, -500, 9000},
    {"Motor Torque", &TripRow::motor_torque_Nm, -1000, 1000},
    {"Battery Voltage", &TripRow::voltage_V, 100, 1000},
    {"Battery Current", &TripRow::current_A, -1000, 1000},
    {"Battery Temperature", &TripRow::battery_temp_C, -40, 80},
    {"SoC", &TripRow::soc_pct, 0, 100},
    {"displayed SoC", &TripRow::displayed_soc_pct, 0, 100},
    // -0.01 kW readings: the sensor's offset; above 10 kW: not a reading (to_bus holds the last)
    {"Heating Power CAN", &TripRow::heating_kW, -1, 100},
    {"AirCon Power", &TripRow::aircon_kW, -1, 20},
    {"Ambient Temperature", &TripRow::ambient_C, -50, 60},
};
constexpr std::size_t kColumnCount = sizeof kColumns / sizeof kColumns[0];

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string_view column_name(std::string_view header_field) {
  const std::size_t bracket = header_field.find('[');
  return trim(bracket == std::string_view::npos ? header_field : header_field.substr(0, bracket));
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  for (std::size_t a = 0;;) {
    const std::size_t b = line.find(';', a);
    out.push_back(trim(line.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a)));
    if (b == std::string_view::npos) break;
    a = b + 1;
  }
  return out;
}

bool parse_number(std::string_view text, double& v) {
  if (text.empty() || text.size() > 64) return false;
  char buf[72];
  std::memcpy(buf, text.data(), text.size());
  buf[text.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  v = std::strtod(buf, &end);
  return end == buf + text.size() && errno != ERANGE && std::isfinite(v);
}

template <typename Msg>
void put(hal::CanFrame& f, const Msg& m, std::uint64_t& saturated) {
  f.id = Msg::kId;
  f.extended = Msg::kExtended;
  f.length = static_cast<std::uint8_t>(Msg::kLength);
  if (bus::encode(m, Span<std::uint8_t>(f.data.data(), Msg::kLength)) != Status::kOk) ++saturated;
}

Status write_text(const std::string& path, const std::string& text, std::string& error) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    error = path + ": cannot write";
    return Status::kIoError;
  }
  return Status::kOk;
}

}  // namespace

Status read_trip(const std::string& path, Trip& out, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    error = path + ": cannot open: " + std::strerror(err);
    return err == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  // Read at most one chunk beyond the limit: /dev/zero is refused, not read for ever.
  std::string text;
  std::vector<char> chunk(1u << 20);
  while (in && text.size() <= kMaxFileBytes) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) {
    error = path + ": read error";
    return Status::kIoError;
  }
  if (text.size() > kMaxFileBytes) {
    error = path + ": larger than " + std::to_string(kMaxFileBytes >> 20) + " MiB: not a trip of the dataset";
    return Status::kParseError;
  }
  Trip t;
  t.path = path;
  const auto fail = [&](std::size_t line, const std::string& what) {
    error = path + ":" + std::to_string(line) + ": " + what;
    return Status::kParseError;
  };
  std::size_t index[kColumnCount];
  std::size_t fields_expected = 0;
  std::size_t line_no = 0, pos = 0;
  bool header = true;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // a UTF-8 byte-order mark
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line = trim(std::string_view(text).substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = split(line);
    if (header) {
      for (std::size_t c = 0; c < kColumnCount; ++c) {
        index[c] = fields.size();
        for (std::size_t i = 0; i < fields.size(); ++i) {
          if (column_name(fields[i]) == kColumns[c].name) index[c] = i;
        }
        if (index[c] == fields.size()) {
          return fail(line_no, std::string("no '") + kColumns[c].name +
                                   "' column (a trip of the TUM BMW i3 dataset: semicolon-separated, one header row)");
        }
      }
      fields_expected = fields.size();
      header = false;
      continue;
    }
    if (fields.size() != fields_expected) {
      return fail(line_no, std::to_string(fields.size()) + " fields, the header has " + std::to_string(fields_expected));
    }
    TripRow r{};
    bool empty_field = false;
    for (std::size_t c = 0; c < kColumnCount && !empty_field; ++c) {
      double v = 0;
      const std::string_view f = fields[index[c]];
      if (f.empty()) {  // a row the logger did not finish (TripB05's last): reported and dropped
        t.dropped.push_back(path + ":" + std::to_string(line_no) + ": " + kColumns[c].name + " is empty: row dropped");
        empty_field = true;
        break;
      }
      if (!parse_number(f, v)) return fail(line_no, std::string(kColumns[c].name) + " is not a number: '" + std::string(f) + "'");
      if (v < kColumns[c].lo || v > kColumns[c].hi) {
        return fail(line_no, std::string(kColumns[c].name) + " " + std::string(f) + " is outside [" +
                                 std::to_string(kColumns[c].lo) + ", " + std::to_string(kColumns[c].hi) + "]");
      }
      r.*(kColumns[c].field) = v;
    }
    if (empty_field) continue;
    if (!t.rows.empty()) {
      const double dt = r.time_s - t.rows.back().time_s;
      if (!(dt > 0)) return fail(line_no, "Time does not increase");
      if (dt > kMaxRowGap_s) return fail(line_no, "a gap of " + std::to_string(dt) + " s in 10 Hz data");
    }
    t.rows.push_back(r);
  }
  if (header) return fail(1, "empty: no header line");
  if (t.rows.size() < 2) return fail(line_no, "fewer than 2 rows");
  out = std::move(t);
  return Status::kOk;
}

std::vector<BusSample> to_bus(const Trip& trip, std::uint64_t* held_readings) {
  std::vector<BusSample> out;
  out.reserve(trip.rows.size());
  double distance = 0;
  double heating_kW = 0, aircon_kW = 0;  // the last valid readings
  for (std::size_t i = 0; i < trip.rows.size(); ++i) {
    const TripRow& r = trip.rows[i];
    BusSample s{};
    s.time_s = r.time_s - trip.rows.front().time_s;
    s.speed_m_s = r.speed_kmh / 3.6;
    s.voltage_V = r.voltage_V;
    s.battery_current_A = -r.current_A;  // the data: negative in discharge; the bus: positive
    // The power readings dip to -0.01 kW at rest (their offset): no aux power flows back.
    for (auto [reading, held] : {std::pair{r.heating_kW, &heating_kW}, std::pair{r.aircon_kW, &aircon_kW}}) {
      if (reading <= kMaxAuxReading_kW) {
        *held = std::max(reading, 0.0);
      } else if (held_readings != nullptr) {
        ++*held_readings;
      }
    }
    s.aux_current_A = (heating_kW + aircon_kW) * 1e3 / r.voltage_V;
    s.motor_current_A = s.battery_current_A - s.aux_current_A;
    s.battery_temp_C = r.battery_temp_C;
    s.ambient_C = r.ambient_C;
    s.soc = r.soc_pct / 100.0;
    s.displayed_soc = r.displayed_soc_pct / 100.0;
    s.elevation_m = r.elevation_m;
    s.motor_torque_Nm = r.motor_torque_Nm;
    if (i > 0) distance += 0.5 * (s.speed_m_s + out.back().speed_m_s) * (s.time_s - out.back().time_s);
    s.distance_m = distance;
    out.push_back(s);
  }
  return out;
}

std::vector<double> smoothed_grade(const std::vector<BusSample>& s, double window_m) {
  std::vector<double> g(s.size(), 0.0);
  const double half = 0.5 * window_m;
  std::size_t lo = 0, hi = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    while (lo < i && s[lo].distance_m < s[i].distance_m - half) ++lo;
    while (hi + 1 < s.size() && s[hi + 1].distance_m <= s[i].distance_m + half) ++hi;
    const double run = s[hi].distance_m - s[lo].distance_m;
    if (run >= half) g[i] = std::clamp((s[hi].elevation_m - s[lo].elevation_m) / run, -0.3, 0.3);
  }
  return g;
}

Status import_trip(const Trip& trip, const ImportOptions& o, const std::string& log_path,
                   const std::string& truth_path, const std::string& route_path, ImportResult& r,
                   std::string& error) {
  r = ImportResult{};
  const std::vector<BusSample> s = to_bus(trip, &r.held_readings);
  const std::vector<double> grade = o.grade ? smoothed_grade(s, o.grade_window_m) : std::vector<double>(s.size(), 0.0);
  const BusSample& last = s.back();
  r.rows = s.size();
  r.duration_s = last.time_s;
  r.distance_km = last.distance_m * 1e-3;
  r.soc_start = s.front().soc;
  r.soc_end = last.soc;
  for (std::size_t i = 1; i < s.size(); ++i) {
    r.battery_kWh += s[i - 1].battery_current_A * s[i - 1].voltage_V * (s[i].time_s - s[i - 1].time_s) / 3.6e6;
  }
  for (const double x : grade) r.max_abs_grade = std::max(r.max_abs_grade, std::fabs(x));

  // The log: every message at its DBC cycle time, the sample of that time held.
  hal::CandumpWriter writer;
  if (const Status st = writer.open(log_path); st != Status::kOk) {
    error = writer.error();
    return st;
  }
  const std::uint32_t cycle_ms[] = {
      bus::BMS_BattCurrent::kCycleTime_ms, bus::TractionInverter_Current::kCycleTime_ms,
      bus::AuxInverter_Current::kCycleTime_ms, bus::DcDc_Voltage::kCycleTime_ms,
      bus::PackMeter_Measure::kCycleTime_ms, bus::VehicleSpeed::kCycleTime_ms,
      bus::BMS_Limits::kCycleTime_ms, bus::BMS_Temperature::kCycleTime_ms,
      bus::Body_Status::kCycleTime_ms, bus::Route_Command::kCycleTime_ms};
  constexpr std::uint64_t kMessages = sizeof cycle_ms / sizeof cycle_ms[0];
  const std::uint64_t end_ms = static_cast<std::uint64_t>(std::llround(last.time_s * 1e3));
  std::size_t k = 0;  // the row held at t
  hal::CanFrame f;
  for (std::uint64_t t_ms = 0; t_ms <= end_ms; ++t_ms) {
    const double t = static_cast<double>(t_ms) * 1e-3;
    while (k + 1 < s.size() && s[k + 1].time_s <= t + 1e-9) ++k;
    const BusSample& x = s[k];
    for (std::uint64_t m = 0; m < kMessages; ++m) {
      if (t_ms % cycle_ms[m] != 0) continue;
      switch (m) {
        case 0: put(f, bus::BMS_BattCurrent{static_cast<float>(x.battery_current_A)}, r.saturated); break;
        case 1: put(f, bus::TractionInverter_Current{static_cast<float>(x.motor_current_A)}, r.saturated); break;
        case 2: put(f, bus::AuxInverter_Current{static_cast<float>(x.aux_current_A)}, r.saturated); break;
        case 3: put(f, bus::DcDc_Voltage{static_cast<float>(x.voltage_V)}, r.saturated); break;
        case 4: {
          bus::PackMeter_Measure pm{};
          pm.PackVoltage_V = static_cast<float>(x.voltage_V);
          pm.PackAbsCurrent_A = static_cast<float>(std::fabs(x.battery_current_A));
          put(f, pm, r.saturated);
          break;
        }
        case 5: put(f, bus::VehicleSpeed{static_cast<float>(x.speed_m_s * 3.6)}, r.saturated); break;
        case 6: {
          bus::BMS_Limits lim{};
          lim.BattDischargeLimit_A = static_cast<float>(o.vehicle.max_discharge_current_A);
          lim.BattChargeLimit_A = static_cast<float>(o.vehicle.max_charge_current_A);
          put(f, lim, r.saturated);
          break;
        }
        case 7: {
          bus::BMS_Temperature bt{};
          bt.BattTemp_degC = bt.BattTempMin_degC = bt.BattTempMax_degC = static_cast<float>(x.battery_temp_C);
          put(f, bt, r.saturated);
          break;
        }
        case 8: {
          bus::Body_Status b{};
          b.KeyState = static_cast<std::uint8_t>(bus::Body_Status::KeyStateValues::kRun);
          b.AmbientTemp_degC = static_cast<float>(x.ambient_C);
          put(f, b, r.saturated);
          break;
        }
        default: {
          bus::Route_Command rc{};
          rc.RouteId = kRouteId;
          rc.RouteDistanceToGo_km = static_cast<float>(std::max(0.0, last.distance_m - x.distance_m) * 1e-3);
          rc.TripReset = t_ms < 1000 ? 1 : 0;
          put(f, rc, r.saturated);
          break;
        }
      }
      // Within a cycle the messages follow each other 0.25 ms apart.
      f.timestamp_us = o.epoch_us + static_cast<std::int64_t>(t_ms) * 1000 + static_cast<std::int64_t>(m) * 250;
      if (const Status st = writer.write(f, o.interface); st != Status::kOk) {
        error = writer.error();
        return st;
      }
      ++r.frames;
    }
  }
  if (const Status st = writer.close(); st != Status::kOk) {
    error = writer.error();
    return st;
  }

  if (!truth_path.empty()) {
    std::string csv =
        "time_s,soc,displayed_soc,speed_m_s,distance_m,battery_current_A,motor_current_A,aux_current_A,"
        "battery_voltage_V,motor_torque_Nm,elevation_m,grade,pack_temp_C,ambient_C,true_remaining_range_km\n";
    char line[384];
    for (std::size_t i = 0; i < s.size(); ++i) {
      const BusSample& x = s[i];
      // The truth's range: the SoC left above the reserve, times the distance the rest of
      // the trip drove per SoC it spent (none where too little SoC is left to spend).
      const double spent = x.soc - last.soc;
      char range[32] = "";
      if (spent >= kMinSocDrop && x.soc > o.reserve_soc) {
        std::snprintf(range, sizeof range, "%.4f", (x.soc - o.reserve_soc) * (last.distance_m - x.distance_m) / spent * 1e-3);
      }
      std::snprintf(line, sizeof line, "%.2f,%.4f,%.4f,%.4f,%.2f,%.3f,%.3f,%.3f,%.2f,%.1f,%.1f,%.5f,%.1f,%.1f,%s\n",
                    x.time_s, x.soc, x.displayed_soc, x.speed_m_s, x.distance_m, x.battery_current_A,
                    x.motor_current_A, x.aux_current_A, x.voltage_V, x.motor_torque_Nm, x.elevation_m, grade[i],
                    x.battery_temp_C, x.ambient_C, range);
      csv += line;
    }
    if (const Status st = write_text(truth_path, csv, error); st != Status::kOk) return st;
  }

  if (!route_path.empty()) {
    std::vector<sim::CycleSample> cs;
    cs.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) cs.push_back({s[i].time_s, s[i].speed_m_s, grade[i]});
    estimator::RouteProfile route;
    if (sim::route_from_cycle(sim::DriveCycle("trip", std::move(cs)), 1, route) != Status::kOk) {
      error = trip.path + ": the trip goes nowhere (no distance): no route profile";
      return Status::kParseError;
    }
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f_route(std::fopen(route_path.c_str(), "w"), &std::fclose);
    if (!f_route) {
      error = route_path + ": cannot write: " + std::strerror(errno);
      return Status::kIoError;
    }
    const std::string comment = "the route of " + trip.path + (o.grade ? " (grade: elevation smoothed over " +
                                                                             std::to_string(o.grade_window_m) + " m)"
                                                                       : " (level)");
    sim::write_route_csv(f_route.get(), route, comment.c_str());
    if (std::ferror(f_route.get()) || std::fclose(f_route.release()) != 0) {
      error = route_path + ": write failed";
      return Status::kIoError;
    }
  }
  return Status::kOk;
}

}  // namespace busrange::import
