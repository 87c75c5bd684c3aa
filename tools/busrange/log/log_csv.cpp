#include "tools/busrange/log/log_csv.hpp"

#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string_view>
#include <vector>

#include "tools/busrange/log/log_messages.hpp"

namespace busrange::logtool {
namespace {

constexpr const char* kFixedColumns[] = {"time_s", "interface", "message"};
constexpr std::size_t kFixed = 3;

// First CSV column of each message's signals, in the order of bus_messages().
std::vector<std::size_t> first_columns(std::size_t& total) {
  std::vector<std::size_t> first;
  total = 0;
  for (const auto& m : bus_messages()) {
    first.push_back(total);
    total += m.signals.size();
  }
  return first;
}

// Splits one line into fields (no quoting: no cell of ours holds a comma).
void split(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return;
    }
    fields.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '"')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '"' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// "seconds[.fraction]" with at most 6 fraction digits, exactly (no double).
bool parse_time(std::string_view text, std::int64_t& us) {
  const std::size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  std::int64_t seconds = 0;
  const auto r = std::from_chars(whole.data(), whole.data() + whole.size(), seconds);
  if (whole.empty() || r.ec != std::errc() || r.ptr != whole.data() + whole.size() || seconds < 0) return false;
  std::int64_t micros = 0;
  if (dot != std::string_view::npos) {
    const std::string_view fraction = text.substr(dot + 1);
    if (fraction.empty() || fraction.size() > 6) return false;
    for (std::size_t i = 0; i < 6; ++i) {
      const char c = i < fraction.size() ? fraction[i] : '0';
      if (c < '0' || c > '9') return false;
      micros = micros * 10 + (c - '0');
    }
  }
  us = seconds * 1'000'000 + micros;
  return true;
}

// getline's buffer, reused for every line.
struct LineBuffer {
  char* data = nullptr;
  std::size_t capacity = 0;
  ~LineBuffer() { std::free(data); }
};

}  // namespace

Status write_csv(hal::CandumpReader& reader, std::FILE* out, const ToCsvOptions& options, ToCsvResult& result,
                 std::string& error) {
  const auto& messages = bus_messages();
  std::size_t total = 0;
  const std::vector<std::size_t> first = first_columns(total);

  std::string row;
  for (const char* c : kFixedColumns) row += std::string(row.empty() ? "" : ",") + c;
  for (const auto& m : messages) {
    for (const auto& s : m.signals) row += "," + m.name + "." + s.name;
  }
  row += '\n';
  std::fwrite(row.data(), 1, row.size(), out);

  std::vector<std::string> last(options.wide ? total : 0);  // forward-filled cells
  hal::CanFrame frame;
  std::string_view interface;
  Decoded decoded;
  Status status;
  while ((status = reader.next(frame, interface)) == Status::kOk) {
    if (options.progress && reader.counters().frames % kProgressFrames == 0) {
      options.progress(reader.counters().frames);
    }
    if (frame.error || frame.remote) {
      ++result.other;
      continue;
    }
    const MessageDesc* m = find_message(frame.id, frame.extended);
    if (m == nullptr) {
      ++result.unknown_id;
      continue;
    }
    if (frame.length != m->length) {
      ++result.wrong_length;
      continue;
    }
    m->decode(frame.data.data(), decoded);
    const std::size_t index = static_cast<std::size_t>(m - messages.data());
    row = time_text(frame.timestamp_us);
    row += ',';
    row.append(interface.data(), interface.size());
    row += ',';
    row += m->name;
    if (options.wide) {
      for (std::size_t i = 0; i < m->signals.size(); ++i) {
        std::string& cell = last[first[index] + i];
        cell.clear();
        format_value(m->signals[i], decoded.raw[i], decoded.validity[i], cell);
      }
      for (const auto& cell : last) {
        row += ',';
        row += cell;
      }
    } else {
      row.append(first[index], ',');
      for (std::size_t i = 0; i < m->signals.size(); ++i) {
        row += ',';
        format_value(m->signals[i], decoded.raw[i], decoded.validity[i], row);
      }
      row.append(total - first[index] - m->signals.size(), ',');
    }
    row += '\n';
    std::fwrite(row.data(), 1, row.size(), out);
    ++result.rows;
  }
  if (status != Status::kEndOfStream) {
    error = reader.error();
    return Status::kIoError;
  }
  if (std::fflush(out) != 0 || std::ferror(out)) {
    error = std::string("writing the CSV failed: ") + std::strerror(errno);
    return Status::kIoError;
  }
  return Status::kOk;
}

Status csv_to_log(const std::string& csv_path, hal::CandumpWriter& writer, std::uint64_t& frames,
                  std::string& error) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> owned(nullptr, &std::fclose);
  std::FILE* in = stdin;
  if (csv_path != "-") {
    owned.reset(std::fopen(csv_path.c_str(), "r"));
    if (!owned) {
      const int err = errno;
      error = csv_path + ": " + std::strerror(err);
      return err == ENOENT ? Status::kNotFound : Status::kIoError;
    }
    in = owned.get();
  }
  const auto& messages = bus_messages();
  auto fail = [&](std::uint64_t line, const std::string& why) {
    error = csv_path + ":" + std::to_string(line) + ": " + why;
    return Status::kParseError;
  };

  LineBuffer buffer;
  std::vector<std::string_view> fields;
  // column[m][s]: CSV column of signal s of message m, or npos when the header lacks it.
  std::vector<std::vector<std::size_t>> column;
  std::uint64_t line_number = 0;
  frames = 0;
  for (;;) {
    errno = 0;
    const ssize_t n = getline(&buffer.data, &buffer.capacity, in);
    if (n < 0) {
      if (std::ferror(in)) {
        error = csv_path + ": " + std::strerror(errno);
        return Status::kIoError;
      }
      break;
    }
    ++line_number;
    std::string_view line(buffer.data, static_cast<std::size_t>(n));
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
    split(line, fields);
    for (auto& f : fields) f = trim(f);

    if (line_number == 1) {
      for (std::size_t i = 0; i < kFixed; ++i) {
        if (fields.size() <= i || fields[i] != kFixedColumns[i]) {
          return fail(1, std::string("header: column ") + std::to_string(i + 1) + " must be '" +
                             kFixedColumns[i] + "'");
        }
      }
      for (const auto& m : messages) column.emplace_back(m.signals.size(), std::string_view::npos);
      for (std::size_t c = kFixed; c < fields.size(); ++c) {
        const std::size_t dot = fields[c].find('.');
        const MessageDesc* m = dot == std::string_view::npos ? nullptr : find_message(fields[c].substr(0, dot));
        std::size_t s = m ? 0 : std::string_view::npos;
        while (m && s < m->signals.size() && m->signals[s].name != fields[c].substr(dot + 1)) ++s;
        if (m == nullptr || s == m->signals.size()) {
          return fail(1, "header: column '" + std::string(fields[c]) + "' is no Message.Signal of the DBC");
        }
        column[static_cast<std::size_t>(m - messages.data())][s] = c;
      }
      continue;
    }
    if (line.empty()) continue;

    hal::CanFrame frame;
    if (!parse_time(fields[0], frame.timestamp_us)) {
      return fail(line_number, "time_s '" + std::string(fields[0]) + "' is not seconds with up to 6 decimals");
    }
    if (fields.size() < kFixed || fields[1].empty()) return fail(line_number, "missing interface");
    // A blank would split the log line's interface field (candump names have none).
    if (fields[1].find_first_of(" \t") != std::string_view::npos) {
      return fail(line_number, "interface name '" + std::string(fields[1]) + "' has a blank");
    }
    const MessageDesc* m = find_message(fields[2]);
    if (m == nullptr) return fail(line_number, "message '" + std::string(fields[2]) + "' is not in the DBC");
    const auto& cols = column[static_cast<std::size_t>(m - messages.data())];
    std::uint64_t raw[kMaxSignals] = {};
    std::string why;
    for (std::size_t s = 0; s < m->signals.size(); ++s) {
      auto where = [&] { return m->name + "." + m->signals[s].name; };
      if (cols[s] == std::string_view::npos) return fail(line_number, "no column " + where());
      if (cols[s] >= fields.size()) return fail(line_number, where() + ": empty value");
      if (!parse_value(*m, s, fields[cols[s]], raw[s], why)) return fail(line_number, where() + ": " + why);
    }
    frame.id = m->id;
    frame.extended = m->extended;
    frame.length = static_cast<std::uint8_t>(m->length);
    m->encode(raw, frame.data.data());
    const Status s = writer.write(frame, fields[1]);
    if (s == Status::kInvalidArgument) return fail(line_number, "interface name cannot be written to a log");
    if (s != Status::kOk) {
      error = writer.error();
      return Status::kIoError;
    }
    ++frames;
  }
  if (line_number == 0) return fail(1, "empty file (expected the header line)");
  return Status::kOk;
}

}  // namespace busrange::logtool
