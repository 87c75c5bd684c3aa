#include "sim/cycles/drive_cycle.hpp"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string_view>
#include <utility>

#include "sim/common/read_text_file.hpp"

namespace busrange::sim {

DriveCycle::DriveCycle(std::string name, std::vector<CycleSample> samples)
    : name_(std::move(name)), samples_(std::move(samples)) {
  assert(samples_.size() >= 2);
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const CycleSample& s = samples_[i];
    assert(i == 0 || samples_[i - 1].time_s < s.time_s);
    max_speed_m_s_ = std::max(max_speed_m_s_, s.speed_m_s);
    if (i > 0) {
      const CycleSample& p = samples_[i - 1];
      distance_m_ += 0.5 * (p.speed_m_s + s.speed_m_s) * (s.time_s - p.time_s);
    }
  }
}

std::size_t DriveCycle::segment_for(double t) const {
  const std::size_t last_segment = samples_.size() - 2;
  std::size_t i = std::min(cursor_, last_segment);
  // Sequential use: t is in the remembered segment or the next one.
  if (samples_[i].time_s <= t) {
    if (t < samples_[i + 1].time_s) return i;
    if (i < last_segment && t < samples_[i + 2].time_s) return cursor_ = i + 1;
  }
  // A jump: binary search for the first sample after t.
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), t,
                                      [](double v, const CycleSample& s) { return v < s.time_s; });
  const auto index = static_cast<std::size_t>(after - samples_.begin());
  return cursor_ = std::clamp<std::size_t>(index, 1, last_segment + 1) - 1;
}

CycleSample DriveCycle::at(double t) const {
  if (!(t > start_time_s())) return samples_.front();
  if (!(t < end_time_s())) return samples_.back();
  const std::size_t i = segment_for(t);
  const CycleSample& a = samples_[i];
  const CycleSample& b = samples_[i + 1];
  const double f = (t - a.time_s) / (b.time_s - a.time_s);
  return {t, a.speed_m_s + f * (b.speed_m_s - a.speed_m_s), a.grade + f * (b.grade - a.grade)};
}

namespace {

constexpr double kMetresPerSecondPerMph = 0.44704;  // exact: 1609.344 m / 3600 s

enum class Format { kFastSim, kAdvisor };

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// Header columns of each format; FASTSim's optional 4th column (road type) is ignored.
bool match_header(const std::vector<std::string_view>& h, Format& format) {
  if (h.size() == 2 && h[0] == "time_s" && h[1] == "speed_mph") {
    format = Format::kAdvisor;
    return true;
  }
  if ((h.size() == 3 || h.size() == 4) && h[0] == "cycSecs" && h[1] == "cycMps" && h[2] == "cycGrade" &&
      (h.size() == 3 || h[3] == "cycRoadType")) {
    format = Format::kFastSim;
    return true;
  }
  return false;
}

bool parse_number(std::string_view field, double& value) {
  const char* end = field.data() + field.size();
  const auto result = std::from_chars(field.data(), end, value);
  return !field.empty() && result.ec == std::errc() && result.ptr == end;
}

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Reads and checks the samples; errors name `source_name` and the line.
bool parse_samples(const std::string& text, const std::string& source_name, std::vector<CycleSample>& samples,
                   std::string& error) {
  std::string_view rest = text;
  if (rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);  // UTF-8 BOM (wltc_3b.csv)

  auto fail = [&](std::size_t line, const std::string& what) {
    error = source_name + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what;
    return false;
  };

  bool have_header = false;
  Format format = Format::kFastSim;
  std::size_t columns = 0;
  for (std::size_t line_no = 1; !rest.empty(); ++line_no) {
    const auto newline = rest.find('\n');
    std::string_view line = rest.substr(0, newline);
    rest.remove_prefix(newline == std::string_view::npos ? rest.size() : newline + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim(line).empty()) continue;

    const std::vector<std::string_view> fields = split_fields(line);
    if (!have_header) {
      if (!match_header(fields, format)) {
        return fail(line_no, "unknown header \"" + std::string(line) +
                                 "\"; expected \"cycSecs,cycMps,cycGrade[,cycRoadType]\" (FASTSim) "
                                 "or \"time_s,speed_mph\" (ADVISOR)");
      }
      have_header = true;
      columns = fields.size();
      continue;
    }

    double values[4] = {};
    bool numbers = fields.size() == columns;
    for (std::size_t i = 0; numbers && i < columns; ++i) numbers = parse_number(fields[i], values[i]);
    if (!numbers) {
      return fail(line_no, "expected " + std::to_string(columns) + " comma-separated numbers, got \"" +
                               std::string(line) + "\"");
    }
    for (std::size_t i = 0; i < columns; ++i) {
      if (!std::isfinite(values[i])) {
        return fail(line_no, "value \"" + std::string(fields[i]) + "\" is not a finite number");
      }
    }
    CycleSample s;
    s.time_s = values[0];
    if (format == Format::kAdvisor) {
      s.speed_m_s = values[1] * kMetresPerSecondPerMph;
    } else {
      s.speed_m_s = values[1];
      s.grade = values[2];
    }
    if (values[1] < 0.0) return fail(line_no, "negative speed " + format_number(values[1]));
    if (s.speed_m_s > kMaxSpeed_m_s) {
      return fail(line_no, "speed " + format_number(values[1]) + " is above " + format_number(kMaxSpeed_m_s) +
                               " m/s (no road vehicle's cycle)");
    }
    if (!(std::fabs(s.grade) <= kMaxGrade)) {
      return fail(line_no, "grade " + format_number(s.grade) + " is steeper than " + format_number(kMaxGrade) +
                               " (rise over run; a column in percent must be divided by 100)");
    }
    if (s.time_s < 0.0 || s.time_s > kMaxCycleDuration_s) {
      return fail(line_no, "time " + format_number(s.time_s) + " s is outside [0, " +
                               format_number(kMaxCycleDuration_s) + "] s (a cycle is at most a day)");
    }
    if (!samples.empty() && !(s.time_s > samples.back().time_s)) {
      return fail(line_no, "time " + format_number(s.time_s) + " s is not after the previous " +
                               format_number(samples.back().time_s) + " s (time must strictly increase)");
    }
    samples.push_back(s);
  }
  if (!have_header) return fail(0, "empty file (no header line)");
  if (samples.size() < 2) {
    return fail(0, "a drive cycle needs at least 2 samples, got " + std::to_string(samples.size()));
  }
  return true;
}

}  // namespace

bool parse_drive_cycle(const std::string& text, const std::string& source_name, DriveCycle& out,
                       std::string& error) {
  std::vector<CycleSample> samples;
  if (!parse_samples(text, source_name, samples, error)) return false;
  out = DriveCycle(source_name, std::move(samples));
  return true;
}

Status load_drive_cycle(const std::string& path, DriveCycle& out, std::string& error) {
  std::string text;
  if (const Status s = read_text_file(path, text, error, kMaxCycleFileBytes); s != Status::kOk) return s;
  std::vector<CycleSample> samples;
  if (!parse_samples(text, path, samples, error)) return Status::kParseError;
  out = DriveCycle(std::filesystem::path(path).stem().string(), std::move(samples));
  return Status::kOk;
}

}  // namespace busrange::sim
