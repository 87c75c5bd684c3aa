#include "tools/busrange/extract/regen_extract.hpp"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string_view>

#include "firmware/model/regen_block.hpp"
#include "firmware/numerics/sample_window.hpp"
#include "hal/log/candump_reader.hpp"
#include "sim/common/read_text_file.hpp"
#include "tools/busrange/json_writer.hpp"
#include "tools/busrange/log/log_messages.hpp"

namespace busrange::extract {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTruthMargin_s = 1.0;       // the truth's SoC is held this far past its ends
constexpr double kTruthSpeedMaxRms_m_s = 1.0;  // a truth whose speed differs more is not the log's

const char* const kInputColumns[kMaxInputs] = {"torque_Nm", "speed_rad_s", "eta_em", "soc", "battery_temp_C"};

// A signal of the bus DBC, found by name in the log tool's table (the generated code).
struct SignalRef {
  const logtool::MessageDesc* message = nullptr;
  std::size_t index = 0;
};

SignalRef signal_ref(std::string_view message, std::string_view signal) {
  SignalRef r;
  r.message = logtool::find_message(message);
  if (r.message == nullptr) return r;
  for (std::size_t i = 0; i < r.message->signals.size(); ++i) {
    if (r.message->signals[i].name == signal) {
      r.index = i;
      return r;
    }
  }
  r.message = nullptr;
  return r;
}

// The physical value raw x factor + offset in double (the exact decimal the DBC means),
// NaN unless the generated decode calls it valid.
double physical(const SignalRef& s, const logtool::Decoded& d) {
  if (d.validity[s.index] != dbc::Validity::kValid) return kNaN;
  const logtool::SignalDesc& desc = s.message->signals[s.index];
  const std::uint64_t raw = d.raw[s.index];
  double r = static_cast<double>(raw);
  if (desc.is_signed && desc.bit_size < 64 && (raw >> (desc.bit_size - 1)) & 1u) {
    r = static_cast<double>(static_cast<std::int64_t>(raw | (~std::uint64_t{0} << desc.bit_size)));
  }
  return r * desc.factor + desc.offset;
}

// The latest valid value of a signal and when it came.
struct Held {
  double value = kNaN;
  std::int64_t time_us = 0;
  bool have = false;

  void set(double v, std::int64_t t) {
    have = std::isfinite(v);
    value = v;
    time_us = t;
  }
  double at(std::int64_t t, std::int64_t max_age_us) const {
    return have && t - time_us <= max_age_us ? value : kNaN;
  }
};

std::int64_t max_age_us(const logtool::MessageDesc* m) {
  return static_cast<std::int64_t>(std::llround(kStaleCycles * m->cycle_time_ms * 1e3));
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq, double margin) {
  if (x.empty() || !(xq >= x.front() - margin && xq <= x.back() + margin)) return kNaN;
  if (xq <= x.front()) return y.front();
  if (xq >= x.back()) return y.back();
  const auto hi = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), xq) - x.begin());
  const std::size_t lo = hi - 1;
  const double f = (xq - x[lo]) / (x[hi] - x[lo]);
  return y[lo] + f * (y[hi] - y[lo]);
}

namespace {

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  for (std::size_t a = 0;;) {
    const std::size_t b = line.find(',', a);
    fields.push_back(line.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a));
    if (b == std::string_view::npos) break;
    a = b + 1;
  }
  for (auto& f : fields) {
    while (!f.empty() && (f.front() == ' ' || f.front() == '"')) f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '"' || f.back() == '\r')) f.remove_suffix(1);
  }
  return fields;
}

bool parse_double(std::string_view text, double& v) {
  if (text.empty()) return false;
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(v);
}

void counts_json(cli::JsonWriter& j, const Counts& c) {
  j.num("speed_samples", static_cast<double>(c.speed_samples)).num("kept", static_cast<double>(c.kept));
  j.begin("rejected")
      .num("no_accel", static_cast<double>(c.no_accel))
      .num("not_decelerating", static_cast<double>(c.not_decelerating))
      .num("not_sustained", static_cast<double>(c.not_sustained))
      .num("standstill", static_cast<double>(c.standstill))
      .num("no_signal", static_cast<double>(c.no_signal))
      .num("not_in_regen", static_cast<double>(c.not_in_regen))
      .num("measured_traction", static_cast<double>(c.measured_traction))
      .num("non_finite", static_cast<double>(c.non_finite))
      .end();
}

void accumulate(const LogResult& log, InputSet inputs, Means& m) {
  const std::size_t n = input_count(inputs);
  for (const Sample& s : log.samples) {
    for (std::size_t i = 0; i < n; ++i) m.theta[i] += s.theta[i];
    m.soc += s.soc_in;
    m.battery_temp_C += s.battery_temp_C;
    m.p_em_W += s.p_em_W;
    m.pbm_p_em_W += s.pbm_p_em_W;
    ++m.samples;
  }
}

Means finish(Means m, InputSet inputs) {
  const double n = static_cast<double>(m.samples);
  const double scale = m.samples > 0 ? 1.0 / n : kNaN;
  for (std::size_t i = 0; i < kMaxInputs; ++i) m.theta[i] = i < input_count(inputs) ? m.theta[i] * scale : kNaN;
  m.soc *= scale;
  m.battery_temp_C *= scale;
  m.p_em_W *= scale;
  m.pbm_p_em_W *= scale;
  return m;
}

}  // namespace

const char* to_string(InputSet s) {
  return s == InputSet::kThesis ? "thesis" : s == InputSet::kSoc ? "soc" : "extended";
}
const char* to_string(AccelFilter f) {
  return f == AccelFilter::kSlope7 ? "slope7" : f == AccelFilter::kSlope5 ? "slope5" : "central3";
}

std::string csv_header(InputSet s) {
  std::string h;
  for (std::size_t i = 0; i < input_count(s); ++i) h += std::string(kInputColumns[i]) + ",";
  return h + "p_em_W";
}

void Counts::add(const Counts& o) {
  speed_samples += o.speed_samples;
  kept += o.kept;
  no_accel += o.no_accel;
  not_decelerating += o.not_decelerating;
  not_sustained += o.not_sustained;
  standstill += o.standstill;
  no_signal += o.no_signal;
  not_in_regen += o.not_in_regen;
  measured_traction += o.measured_traction;
  non_finite += o.non_finite;
}

Status decode_log(const std::string& path, DecodedLog& out, std::string& error,
                  const std::function<void(const std::string&)>& diagnostics) {
  static const SignalRef speed = signal_ref("VehicleSpeed", "VehicleSpeed_kph");
  static const SignalRef motor = signal_ref("TractionInverter_Current", "MotorInverterCurrent_A");
  static const SignalRef link = signal_ref("DcDc_Voltage", "DcDcVoltage_V");
  static const SignalRef aux = signal_ref("AuxInverter_Current", "AuxInverterCurrent_A");
  static const SignalRef battery = signal_ref("BMS_BattCurrent", "BattCurrent_A");
  static const SignalRef temperature = signal_ref("BMS_Temperature", "BattTemp_degC");
  static const SignalRef pack_v = signal_ref("PackMeter_Measure", "PackVoltage_V");
  static const SignalRef pack_i = signal_ref("PackMeter_Measure", "PackAbsCurrent_A");
  for (const SignalRef* s : {&speed, &motor, &link, &aux, &battery, &temperature, &pack_v, &pack_i}) {
    if (s->message == nullptr) {
      error = "the bus DBC lacks a signal busrange extract reads (dbc/busrange.dbc changed?)";
      return Status::kUnknownId;
    }
  }

  out = DecodedLog{};
  out.path = path;
  out.speed_period_s = speed.message->cycle_time_ms * 1e-3;
  hal::CandumpReader reader;
  reader.set_diagnostics(diagnostics ? diagnostics : [](const std::string&) {});
  if (const Status s = reader.open(path); s != Status::kOk) {
    error = reader.error();
    return s;
  }
  Held h_motor, h_link, h_aux, h_temp, h_battery;
  bool have_current = false;
  double current_A = 0;
  std::int64_t current_us = 0, charge_uAs = 0;
  bool dcdc_ocv = false;
  double dcdc_ocv_V = 0;
  std::int64_t dcdc_ocv_us = 0, dcdc_ocv_charge = 0;
  const std::int64_t hold_max_us = static_cast<std::int64_t>(kMaxChargeHold_s * 1e6);
  logtool::Decoded d{};
  hal::CanFrame f;
  Status s;
  while ((s = reader.next(f)) == Status::kOk) {
    if (out.frames++ == 0) out.first_us = f.timestamp_us;
    const logtool::MessageDesc* m = f.error || f.remote ? nullptr : logtool::find_message(f.id, f.extended);
    if (m == nullptr || f.length != m->length) {
      ++out.skipped_frames;
      continue;
    }
    m->decode(f.data.data(), d);
    const std::int64_t t = f.timestamp_us;
    if (m == speed.message) {
      SpeedRecord r;
      r.time_us = t;
      r.speed_m_s = physical(speed, d) / 3.6;
      r.motor_current_A = h_motor.at(t, max_age_us(motor.message));
      r.dc_voltage_V = h_link.at(t, max_age_us(link.message));
      r.aux_current_A = h_aux.at(t, max_age_us(aux.message));
      r.battery_temp_C = h_temp.at(t, max_age_us(temperature.message));
      r.charge_uAs = charge_uAs;
      out.speed.push_back(r);
    } else if (m == motor.message) {
      h_motor.set(physical(motor, d), t);
    } else if (m == link.message) {
      h_link.set(physical(link, d), t);
      const double i = h_battery.at(t, max_age_us(battery.message));
      if (!dcdc_ocv && h_link.have && finite(i) && std::abs(i) <= kOcvMaxCurrent_A) {
        dcdc_ocv = true;
        dcdc_ocv_V = h_link.value;
        dcdc_ocv_us = t;
        dcdc_ocv_charge = charge_uAs;
      }
    } else if (m == aux.message) {
      h_aux.set(physical(aux, d), t);
    } else if (m == temperature.message) {
      h_temp.set(physical(temperature, d), t);
    } else if (m == battery.message) {
      // Eq. 18 as the firmware counts it: each interval's charge rounded once to 1 uA s
      // (A x us = uA s) and summed in an integer; the previous current held over the
      // interval (at most kMaxChargeHold_s); an interval after an invalid current counts nothing.
      const double i = physical(battery, d);
      if (have_current && t > current_us) {
        charge_uAs += std::llround(current_A * static_cast<double>(std::min(t - current_us, hold_max_us)));
      }
      have_current = finite(i);
      current_A = i;
      current_us = t;
      h_battery.set(i, t);
    } else if (m == pack_v.message && !out.have_ocv) {
      const double v = physical(pack_v, d), i = physical(pack_i, d);
      if (finite(v) && finite(i) && i <= kOcvMaxCurrent_A) {
        out.have_ocv = true;
        out.ocv_V = v;
        out.ocv_time_us = t;
        out.ocv_charge_uAs = charge_uAs;
        out.ocv_message = "PackMeter_Measure";
      }
    }
  }
  out.malformed_lines = reader.counters().malformed;
  if (s != Status::kEndOfStream) {
    error = reader.error() + " (after line " + std::to_string(reader.counters().lines) + ")";
    return s == Status::kNotFound ? s : Status::kIoError;
  }
  if (!out.have_ocv && dcdc_ocv) {
    out.have_ocv = true;
    out.ocv_V = dcdc_ocv_V;
    out.ocv_time_us = dcdc_ocv_us;
    out.ocv_charge_uAs = dcdc_ocv_charge;
    out.ocv_message = "DcDc_Voltage";
  }
  return Status::kOk;
}

std::vector<double> acceleration_m_s2(const std::vector<SpeedRecord>& speed, AccelFilter filter, double period_s) {
  const std::size_t n = speed.size();
  const std::size_t half = filter == AccelFilter::kSlope7 ? 3 : filter == AccelFilter::kSlope5 ? 2 : 1;
  const auto gap_us = static_cast<std::int64_t>(std::llround(kGapCycles * period_s * 1e6));
  // ok[k]: the interval k -> k+1 is no gap and both speeds are valid.
  std::vector<bool> ok(n > 0 ? n - 1 : 0);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const std::int64_t dt = speed[k + 1].time_us - speed[k].time_us;
    ok[k] = dt > 0 && dt <= gap_us && finite(speed[k].speed_m_s) && finite(speed[k + 1].speed_m_s);
  }
  std::vector<double> a(n, kNaN);
  for (std::size_t k = half; k + half < n; ++k) {
    bool usable = true;
    for (std::size_t j = k - half; j < k + half; ++j) usable = usable && ok[j];
    if (!usable) continue;
    if (filter == AccelFilter::kCentral3) {
      const double dt_s = static_cast<double>(speed[k + 1].time_us - speed[k - 1].time_us) * 1e-6;
      a[k] = (speed[k + 1].speed_m_s - speed[k - 1].speed_m_s) / dt_s;
      continue;
    }
    // The least-squares slope over the window, centred on k: the estimator's own class
    // (firmware/numerics/sample_window.hpp) fed the same samples, so that the network's
    // training inputs are what the estimator computes at run time.
    numerics::SampleWindow<double, 7> window(2 * half + 1);
    for (std::size_t j = k - half; j <= k + half; ++j) {
      const double dt_s = j == k - half ? 0.0 : static_cast<double>(speed[j].time_us - speed[j - 1].time_us) * 1e-6;
      window.push(speed[j].speed_m_s, dt_s);
    }
    a[k] = window.slope();
  }
  return a;
}

std::vector<bool> sustained_deceleration(const std::vector<double>& accel, double threshold, std::size_t count) {
  std::vector<bool> keep(accel.size(), false);
  std::size_t run = 0;
  for (std::size_t k = 0; k <= accel.size(); ++k) {
    if (k < accel.size() && accel[k] <= threshold) {  // false for NaN
      ++run;
      continue;
    }
    if (run >= count) std::fill(keep.begin() + static_cast<std::ptrdiff_t>(k - run), keep.begin() + static_cast<std::ptrdiff_t>(k), true);
    run = 0;
  }
  return keep;
}

Status read_truth_csv(const std::string& path, Truth& out, std::string& error) {
  std::string text;
  if (const Status s = sim::read_text_file(path, text, error); s != Status::kOk) return s;
  Truth t;
  t.path = path;
  std::size_t line_no = 0, pos = 0;
  long time_col = -1, soc_col = -1, speed_col = -1, range_col = -1, distance_col = -1;
  std::size_t columns = 0;
  const auto fail = [&](std::size_t line, const std::string& what) {
    error = path + ":" + std::to_string(line) + ": " + what;
    return Status::kParseError;
  };
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string_view> fields = split_fields(line);
    if (time_col < 0) {  // the header
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i] == "time_s") time_col = static_cast<long>(i);
        if (fields[i] == "soc") soc_col = static_cast<long>(i);
        if (fields[i] == "speed_m_s") speed_col = static_cast<long>(i);
        if (fields[i] == "true_remaining_range_km") range_col = static_cast<long>(i);
        if (fields[i] == "distance_m") distance_col = static_cast<long>(i);
      }
      if (time_col < 0 || soc_col < 0) {
        return fail(line_no, std::string("the header has no ") + (time_col < 0 ? "time_s" : "soc") +
                                 " column (a truth CSV of busrange vbus starts time_s,...)");
      }
      columns = fields.size();
      continue;
    }
    if (fields.size() != columns) {
      return fail(line_no, std::to_string(fields.size()) + " fields, the header has " + std::to_string(columns));
    }
    double time = 0, soc = 0, speed = 0;
    if (!parse_double(fields[static_cast<std::size_t>(time_col)], time)) {
      return fail(line_no, "time_s is not a number: '" + std::string(fields[static_cast<std::size_t>(time_col)]) + "'");
    }
    if (!parse_double(fields[static_cast<std::size_t>(soc_col)], soc)) {
      return fail(line_no, "soc is not a number: '" + std::string(fields[static_cast<std::size_t>(soc_col)]) + "'");
    }
    if (!(soc >= 0.0 && soc <= 1.0)) return fail(line_no, "soc " + std::string(fields[static_cast<std::size_t>(soc_col)]) + " is outside [0, 1]");
    if (!t.time_s.empty() && !(time > t.time_s.back())) return fail(line_no, "time_s does not increase");
    if (speed_col >= 0) {
      if (!parse_double(fields[static_cast<std::size_t>(speed_col)], speed)) {
        return fail(line_no, "speed_m_s is not a number: '" + std::string(fields[static_cast<std::size_t>(speed_col)]) + "'");
      }
      t.speed_m_s.push_back(speed);
    }
    if (range_col >= 0) {
      const std::string_view field = fields[static_cast<std::size_t>(range_col)];
      double km = std::numeric_limits<double>::quiet_NaN();  // empty: not a range run
      if (!field.empty() && field != "\r" && (!parse_double(field, km) || !(km >= 0.0 && km < 1e5))) {
        return fail(line_no, "true_remaining_range_km is not a distance in [0, 1e5) km: '" + std::string(field) + "'");
      }
      t.true_remaining_km.push_back(km);
    }
    if (distance_col >= 0) {
      double m = 0;
      const std::string_view field = fields[static_cast<std::size_t>(distance_col)];
      if (!parse_double(field, m) || !(m >= 0.0 && m < 1e8)) {
        return fail(line_no, "distance_m is not a distance in [0, 1e8) m: '" + std::string(field) + "'");
      }
      t.distance_m.push_back(m);
    }
    t.time_s.push_back(time);
    t.soc.push_back(soc);
  }
  if (time_col < 0) return fail(1, "empty: no header line");
  if (t.time_s.empty()) return fail(line_no, "no rows after the header");
  out = std::move(t);
  return Status::kOk;
}

bool Truth::has_true_range() const {
  for (const double km : true_remaining_km) {
    if (std::isfinite(km)) return true;
  }
  return false;
}

Status select_samples(const DecodedLog& log, const Truth* truth, const ExtractOptions& o, LogResult& out,
                      std::string& error) {
  const model::BusModel<double> bus(o.vehicle);
  out.counts = Counts{};
  out.samples.clear();
  out.frames = log.frames;
  out.malformed_lines = log.malformed_lines;
  out.skipped_frames = log.skipped_frames;
  out.counts.speed_samples = log.speed.size();

  // SoC at each record: the truth's (its time_s counts from the run's start, which is the
  // log's first frame: vbus writes both from the first step), or a Coulomb count from
  // the OCV of the first terminal voltage at low current.
  std::vector<double> soc(log.speed.size(), kNaN);
  if (truth != nullptr) {
    out.soc_source = SocSource::kTruth;
    out.truth_path = truth->path;
    const auto truth_time = [&](std::int64_t t_us) {
      return static_cast<double>(t_us - log.first_us) * 1e-6 + truth->time_s.front();
    };
    if (!log.speed.empty() && truth_time(log.speed.back().time_us) > truth->time_s.back() + kTruthMargin_s) {
      char buf[96];
      std::snprintf(buf, sizeof buf, ": ends at %.2f s, the log's speed goes on to %.2f s", truth->time_s.back(),
                    truth_time(log.speed.back().time_us));
      error = truth->path + buf + ": not the whole truth of " + log.path;
      return Status::kParseError;
    }
    double sq = 0;
    std::size_t compared = 0;
    for (std::size_t k = 0; k < log.speed.size(); ++k) {
      const double tt = truth_time(log.speed[k].time_us);
      soc[k] = interpolate(truth->time_s, truth->soc, tt, kTruthMargin_s);
      if (!truth->speed_m_s.empty() && finite(log.speed[k].speed_m_s)) {
        const double v = interpolate(truth->time_s, truth->speed_m_s, tt, 0.0);
        if (finite(v)) {
          sq += (log.speed[k].speed_m_s - v) * (log.speed[k].speed_m_s - v);
          ++compared;
        }
      }
    }
    const double rms = compared > 0 ? std::sqrt(sq / static_cast<double>(compared)) : 0.0;
    if (rms > kTruthSpeedMaxRms_m_s) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.2f", rms);
      error = truth->path + ": its speed_m_s differs from the VehicleSpeed of " + log.path + " by " + buf +
              " m/s rms: not the truth of this log (--truth files go in the order of the --log files)";
      return Status::kParseError;
    }
    out.initial_soc = interpolate(truth->time_s, truth->soc, truth_time(log.first_us), kTruthMargin_s);
  } else {
    out.soc_source = SocSource::kCoulomb;
    if (!log.have_ocv) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", kOcvMaxCurrent_A);
      error = log.path + ": no terminal voltage at low current (|I| <= " + buf +
              " A) to start the Coulomb count from its OCV; give the run's --truth";
      return Status::kParseError;
    }
    const double soc_ocv = bus.battery().soc_at_ocv(log.ocv_V);
    const double capacity_As = o.vehicle.capacity_As();
    for (std::size_t k = 0; k < log.speed.size(); ++k) {
      soc[k] = soc_ocv + static_cast<double>(log.ocv_charge_uAs - log.speed[k].charge_uAs) * 1e-6 / capacity_As;
    }
    out.initial_soc = soc_ocv + static_cast<double>(log.ocv_charge_uAs) * 1e-6 / capacity_As;
    out.ocv_message = log.ocv_message;
  }

  const std::vector<double> accel = acceleration_m_s2(log.speed, o.accel_filter, log.speed_period_s);
  const std::vector<bool> sustained = sustained_deceleration(accel, o.decel_threshold_m_s2, o.decel_count);
  const std::size_t n_inputs = input_count(o.inputs);
  Counts& c = out.counts;
  for (std::size_t k = 0; k < log.speed.size(); ++k) {
    const SpeedRecord& r = log.speed[k];
    const double a = accel[k];
    if (!finite(a)) { ++c.no_accel; continue; }
    if (a > o.decel_threshold_m_s2) { ++c.not_decelerating; continue; }
    if (!sustained[k]) { ++c.not_sustained; continue; }
    if (!(r.speed_m_s > 0.0)) { ++c.standstill; continue; }
    if (!finite(r.motor_current_A) || !finite(r.dc_voltage_V) || !finite(r.battery_temp_C) || !finite(soc[k])) {
      ++c.no_signal;
      continue;
    }
    Sample s;
    s.time_us = r.time_us;
    model::ModelInputs<double>& mi = s.model_inputs;
    mi.speed_m_s = r.speed_m_s;
    mi.accel_m_s2 = a;
    mi.grade = 0.0;  // the dyno's rollers are level
    mi.wind_m_s = 0.0;
    // As the estimator: the aux inverter's current at the link voltage, else the vehicle's
    // default (the regen inputs do not depend on it; step()'s charge limit does).
    mi.aux_power_W = finite(r.aux_current_A) ? std::max(r.aux_current_A * r.dc_voltage_V, 0.0) : o.vehicle.aux_power_W;
    mi.battery_temperature_C = r.battery_temp_C;
    s.soc = soc[k];
    bool in_regen = false;
    const model::RegenInputs<double> ri = bus.regen_inputs(mi, s.soc, &in_regen);
    if (!in_regen) { ++c.not_in_regen; continue; }
    const double p_dc = r.motor_current_A * r.dc_voltage_V;
    if (p_dc > 0.0) { ++c.measured_traction; continue; }
    // In regen the machine feeds the inverter: P_DC = P_EM eta_inv (eq. 12 read in regen).
    s.p_em_W = p_dc / o.vehicle.inverter_efficiency;
    if (o.inputs == InputSet::kThesis) {
      const auto x = model::regen_features<double, 3>(ri);
      std::copy(x.begin(), x.end(), s.theta.begin());
    } else if (o.inputs == InputSet::kSoc) {
      const auto x = model::regen_features<double, 4>(ri);
      std::copy(x.begin(), x.end(), s.theta.begin());
    } else {
      const auto x = model::regen_features<double, 5>(ri);
      std::copy(x.begin(), x.end(), s.theta.begin());
    }
    s.pbm_p_em_W = bus.regen().electric_power_W(ri);
    s.regen_inputs = ri;
    s.motor_current_A = r.motor_current_A;
    s.dc_voltage_V = r.dc_voltage_V;
    s.soc_in = ri.soc;
    s.battery_temp_C = ri.battery_temperature_C;
    bool all_finite = finite(s.p_em_W) && finite(s.pbm_p_em_W) && finite(s.soc_in) && finite(s.battery_temp_C);
    for (std::size_t i = 0; i < n_inputs; ++i) all_finite = all_finite && finite(s.theta[i]);
    if (!all_finite) { ++c.non_finite; continue; }
    out.samples.push_back(s);
    ++c.kept;
  }
  return Status::kOk;
}

Status extract_log(const std::string& log_path, const std::string& truth_path, const ExtractOptions& options,
                   LogResult& out, std::string& error, const std::function<void(const std::string&)>& diagnostics) {
  DecodedLog log;
  if (const Status s = decode_log(log_path, log, error, diagnostics); s != Status::kOk) return s;
  Truth truth;
  if (!truth_path.empty()) {
    if (const Status s = read_truth_csv(truth_path, truth, error); s != Status::kOk) return s;
  }
  out = LogResult{};
  out.log_path = log_path;
  return select_samples(log, truth_path.empty() ? nullptr : &truth, options, out, error);
}

Means means_of(const std::vector<LogResult>& logs, InputSet inputs) {
  Means m;
  for (const LogResult& log : logs) accumulate(log, inputs, m);
  return finish(m, inputs);
}

Means means_of(const LogResult& log, InputSet inputs) {
  Means m;
  accumulate(log, inputs, m);
  return finish(m, inputs);
}

Status write_training_csv(const std::string& path, InputSet inputs, const std::vector<LogResult>& logs,
                          std::string& error) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!f) {
    const int err = errno;
    error = path + ": cannot write: " + std::strerror(err);
    return err == ENOENT ? Status::kNotFound : Status::kIoError;
  }
  std::setvbuf(f.get(), nullptr, _IOFBF, 1 << 16);
  std::fprintf(f.get(), "%s\n", csv_header(inputs).c_str());
  const std::size_t n = input_count(inputs);
  for (const LogResult& log : logs) {
    for (const Sample& s : log.samples) {
      for (std::size_t i = 0; i < n; ++i) std::fprintf(f.get(), "%.17g,", s.theta[i]);
      std::fprintf(f.get(), "%.17g\n", s.p_em_W);
    }
  }
  const bool write_failed = std::ferror(f.get()) != 0;
  if (std::fclose(f.release()) != 0 || write_failed) {
    error = path + ": writing failed: " + std::strerror(errno);
    return Status::kIoError;
  }
  return Status::kOk;
}

std::string summary_json(const std::vector<LogResult>& logs, const ExtractOptions& o, const std::string& vehicle,
                         const std::string& output) {
  cli::JsonWriter head;
  head.begin()
      .str("output", output)
      .str("vehicle", vehicle)
      .str("inputs", to_string(o.inputs))
      .str("accel_filter", to_string(o.accel_filter))
      .num("decel_threshold_m_s2", o.decel_threshold_m_s2)
      .num("decel_count", static_cast<double>(o.decel_count))
      .num("inverter_efficiency", o.vehicle.inverter_efficiency);
  std::string j = head.text() + ",\"logs\":[";
  Counts total;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const LogResult& l = logs[i];
    const Means m = means_of(l, o.inputs);
    cli::JsonWriter w;
    w.begin()
        .str("log", l.log_path)
        .str("truth", l.truth_path)
        .str("soc_source", l.soc_source == SocSource::kTruth ? "truth" : std::string("coulomb from ") + l.ocv_message)
        .num("initial_soc", l.initial_soc)
        .num("frames", static_cast<double>(l.frames))
        .num("malformed_lines", static_cast<double>(l.malformed_lines))
        .num("skipped_frames", static_cast<double>(l.skipped_frames));
    counts_json(w, l.counts);
    if (m.samples > 0) {
      w.num("measured_mean_p_em_W", m.p_em_W).num("pbm_mean_p_em_W", m.pbm_p_em_W);
    } else {
      w.begin("n_a").str("means", "no sample kept").end();  // never null (README)
    }
    w.end();
    j += (i ? "," : "") + w.text();
    total.add(l.counts);
  }
  const Means m = means_of(logs, o.inputs);
  cli::JsonWriter tail;
  tail.begin("total");
  counts_json(tail, total);
  tail.end();
  if (m.samples > 0) {
    tail.begin("theta_bar");
    for (std::size_t i = 0; i < input_count(o.inputs); ++i) tail.num(kInputColumns[i], m.theta[i]);
    tail.end();
    tail.num("soc_mean", m.soc)
        .num("battery_temp_mean_C", m.battery_temp_C)
        .num("measured_mean_p_em_W", m.p_em_W)
        .num("pbm_mean_p_em_W", m.pbm_p_em_W);
    if (m.pbm_p_em_W != 0.0) tail.num("measured_over_pbm", m.p_em_W / m.pbm_p_em_W);
  } else {
    tail.begin("n_a").str("means", "no sample kept").end();  // never null (README)
  }
  tail.end();
  // tail.text() is `"total":{...},...}`: the writer's first key has no comma before it.
  return j + "]," + tail.text();
}

void print_summary(const std::vector<LogResult>& logs, const ExtractOptions& o, const std::string& output,
                   std::FILE* out) {
  Counts c;
  for (const LogResult& l : logs) c.add(l.counts);
  const Means m = means_of(logs, o.inputs);
  std::fprintf(out, "busrange extract: %zu log%s, %" PRIu64 " speed samples, %" PRIu64 " kept (%s inputs) -> %s\n",
               logs.size(), logs.size() == 1 ? "" : "s", c.speed_samples, c.kept, to_string(o.inputs),
               output.c_str());
  std::fprintf(out,
               "  rejected: %" PRIu64 " no acceleration, %" PRIu64 " a > %g m/s^2, %" PRIu64 " not sustained (< %zu), %" PRIu64
               " standstill, %" PRIu64 " no signal, %" PRIu64 " model not in regen, %" PRIu64 " measured traction, %" PRIu64
               " non-finite\n",
               c.no_accel, c.not_decelerating, o.decel_threshold_m_s2, c.not_sustained, o.decel_count, c.standstill,
               c.no_signal, c.not_in_regen, c.measured_traction, c.non_finite);
  if (m.samples == 0) return;
  std::fprintf(out, "  means: torque %.1f Nm, speed %.2f rad/s, eta_EM %.4f, SoC %.4f, battery %.2f degC\n", m.theta[0],
               m.theta[1], m.theta[2], m.soc, m.battery_temp_C);
  std::fprintf(out, "  P_EM: measured mean %.3f kW, PBM table mean %.3f kW (ratio %.4f)\n", m.p_em_W * 1e-3,
               m.pbm_p_em_W * 1e-3, m.p_em_W / m.pbm_p_em_W);
}

}  // namespace busrange::extract
