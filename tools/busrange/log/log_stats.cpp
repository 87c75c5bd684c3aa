#include "tools/busrange/log/log_stats.hpp"

#include <cinttypes>

namespace busrange::logtool {
namespace {

void keep_if_large(MessageStats& m, Gap gap) {
  std::size_t i = m.gap_count;
  if (i == kGapsKept) {
    if (gap.length_us <= m.gaps[kGapsKept - 1].length_us) return;
    --i;  // drops the smallest
  } else {
    ++m.gap_count;
  }
  // Insertion into the short sorted list; ties keep the earlier gap first.
  while (i > 0 && m.gaps[i - 1].length_us < gap.length_us) {
    m.gaps[i] = m.gaps[i - 1];
    --i;
  }
  m.gaps[i] = gap;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string id_text(std::uint32_t id, bool extended) {
  char buf[16];
  std::snprintf(buf, sizeof buf, extended ? "0x%08" PRIX32 : "0x%03" PRIX32, id);
  return buf;
}

double seconds(std::int64_t us) { return static_cast<double>(us) * 1e-6; }
double millis(std::int64_t us) { return static_cast<double>(us) * 1e-3; }

// Log times are Unix seconds: a double would round the microseconds.
std::string json_seconds(std::int64_t us) { return time_text(us); }

}  // namespace

StatsAccumulator::StatsAccumulator() {
  for (const auto& m : bus_messages()) {
    MessageStats s;
    s.message = &m;
    stats_.messages.push_back(s);
  }
}

void StatsAccumulator::add(const hal::CanFrame& f) {
  if (stats_.frames == 0) stats_.first_us = f.timestamp_us;
  ++stats_.frames;
  stats_.last_us = f.timestamp_us;
  if (f.error) {
    ++stats_.error_frames;
    return;
  }
  if (f.remote) {
    ++stats_.remote_frames;
    return;
  }
  const MessageDesc* desc = find_message(f.id, f.extended);
  if (desc == nullptr) {
    ++stats_.unknown_id_frames;
    ++stats_.unknown_ids[{f.id, f.extended}];
    return;
  }
  MessageStats& m = stats_.messages[static_cast<std::size_t>(desc - bus_messages().data())];
  if (f.length != desc->length) {
    ++m.wrong_length;
    ++stats_.wrong_length_frames;
    return;
  }
  if (m.count > 0) {
    const std::int64_t interval = f.timestamp_us - m.last_us;
    if (m.count == 1 || interval < m.min_interval_us) m.min_interval_us = interval;
    if (m.count == 1 || interval > m.max_interval_us) m.max_interval_us = interval;
    if (interval < 0) ++m.backwards;
    keep_if_large(m, Gap{m.last_us, interval});
  } else {
    m.first_us = f.timestamp_us;
  }
  m.last_us = f.timestamp_us;
  ++m.count;
}

LogStats StatsAccumulator::finish(const std::string& path, std::uint64_t lines, std::uint64_t malformed) {
  stats_.path = path;
  stats_.lines = lines;
  stats_.malformed_lines = malformed;
  return stats_;
}

void print_stats_text(const LogStats& s, std::FILE* out) {
  std::fprintf(out, "%s: %" PRIu64 " lines, %" PRIu64 " frames over %.3f s\n", s.path.c_str(), s.lines,
               s.frames, seconds(s.last_us - s.first_us));
  std::fprintf(out, "%-26s %-10s %9s %7s %9s %9s %9s %9s %9s  %s\n", "message", "id", "count", "cycle",
               "rate_Hz", "dbc_Hz", "min_ms", "mean_ms", "max_ms", "largest gaps (at s: ms)");
  for (const auto& m : s.messages) {
    if (m.count == 0 && m.wrong_length == 0) continue;
    char cycle[16];
    std::snprintf(cycle, sizeof cycle, m.message->cycle_time_ms ? "%ums" : "-", m.message->cycle_time_ms);
    std::fprintf(out, "%-26s %-10s %9" PRIu64 " %7s %9.3f %9.3f %9.3f %9.3f %9.3f ", m.message->name.c_str(),
                 id_text(m.message->id, m.message->extended).c_str(), m.count, cycle, m.rate_hz(),
                 m.expected_hz(), millis(m.min_interval_us), m.mean_interval_s() * 1e3, millis(m.max_interval_us));
    for (std::size_t i = 0; i < m.gap_count; ++i) {
      std::fprintf(out, " %s: %.3f", time_text(m.gaps[i].at_us).c_str(), millis(m.gaps[i].length_us));
    }
    if (m.wrong_length) std::fprintf(out, "  [%" PRIu64 " wrong length]", m.wrong_length);
    if (m.backwards) std::fprintf(out, "  [%" PRIu64 " backwards in time]", m.backwards);
    std::fprintf(out, "\n");
  }
  std::fprintf(out,
               "unknown ids: %zu (%" PRIu64 " frames); wrong length: %" PRIu64 " frames; error frames: %" PRIu64
               "; remote frames: %" PRIu64 "; malformed lines: %" PRIu64 "\n",
               s.unknown_ids.size(), s.unknown_id_frames, s.wrong_length_frames, s.error_frames, s.remote_frames,
               s.malformed_lines);
  for (const auto& [key, count] : s.unknown_ids) {
    std::fprintf(out, "  unknown %s: %" PRIu64 " frames\n", id_text(key.first, key.second).c_str(), count);
  }
}

std::string stats_json(const LogStats& s) {
  std::string j = "{\"file\":" + json_string(s.path);
  auto field = [&j](const char* key, double v) { j += std::string(",\"") + key + "\":" + json_number(v); };
  field("lines", static_cast<double>(s.lines));
  field("frames", static_cast<double>(s.frames));
  field("malformed_lines", static_cast<double>(s.malformed_lines));
  field("unknown_id_frames", static_cast<double>(s.unknown_id_frames));
  field("wrong_length_frames", static_cast<double>(s.wrong_length_frames));
  field("error_frames", static_cast<double>(s.error_frames));
  field("remote_frames", static_cast<double>(s.remote_frames));
  j += ",\"first_s\":" + json_seconds(s.first_us) + ",\"duration_s\":" + json_seconds(s.last_us - s.first_us);
  j += ",\"messages\":[";
  bool first = true;
  for (const auto& m : s.messages) {
    if (m.count == 0 && m.wrong_length == 0) continue;
    j += first ? "{" : ",{";
    first = false;
    j += "\"name\":" + json_string(m.message->name) + ",\"id\":" +
         json_string(id_text(m.message->id, m.message->extended));
    field("count", static_cast<double>(m.count));
    field("wrong_length", static_cast<double>(m.wrong_length));
    field("cycle_time_ms", m.message->cycle_time_ms);
    field("dbc_rate_hz", m.expected_hz());
    field("rate_hz", m.rate_hz());
    j += ",\"first_s\":" + json_seconds(m.first_us) + ",\"last_s\":" + json_seconds(m.last_us);
    field("interval_min_ms", millis(m.min_interval_us));
    field("interval_mean_ms", m.mean_interval_s() * 1e3);
    field("interval_max_ms", millis(m.max_interval_us));
    field("backwards", static_cast<double>(m.backwards));
    j += ",\"gaps\":[";
    for (std::size_t i = 0; i < m.gap_count; ++i) {
      j += (i ? ",{\"at_s\":" : "{\"at_s\":") + json_seconds(m.gaps[i].at_us) +
           ",\"length_ms\":" + json_number(millis(m.gaps[i].length_us)) + "}";
    }
    j += "]}";
  }
  j += "],\"unknown_ids\":[";
  first = true;
  for (const auto& [key, count] : s.unknown_ids) {
    j += (first ? "{\"id\":" : ",{\"id\":") + json_string(id_text(key.first, key.second)) +
         ",\"frames\":" + json_number(static_cast<double>(count)) + "}";
    first = false;
  }
  return j + "]}";
}

}  // namespace busrange::logtool
