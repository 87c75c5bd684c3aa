// busrange log: CSV values computed by hand, round trips log -> CSV -> log, statistics
// of a log with a known gap, and bad lines counted and reported with their line numbers.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "hal/log/candump_reader.hpp"
#include "hal/log/candump_writer.hpp"
#include "tools/busrange/log/log_csv.hpp"
#include "tools/busrange/log/log_messages.hpp"
#include "tools/busrange/log/log_stats.hpp"
#include "tools/busrange/log/log_synth.hpp"

using namespace busrange;
using namespace busrange::logtool;

namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "/log_tool_" + name;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// to-csv of a log file; the CSV text.
std::string to_csv(const std::string& log, bool wide, ToCsvResult* result = nullptr) {
  hal::CandumpReader reader;
  reader.set_diagnostics([](const std::string&) {});
  EXPECT_EQ(reader.open(log), Status::kOk);
  const std::string csv = log + (wide ? ".wide.csv" : ".csv");
  std::FILE* out = std::fopen(csv.c_str(), "w");
  ToCsvOptions options;
  options.wide = wide;
  ToCsvResult r;
  std::string error;
  EXPECT_EQ(write_csv(reader, out, options, r, error), Status::kOk) << error;
  std::fclose(out);
  if (result) *result = r;
  return read_text(csv);
}

Status from_csv(const std::string& csv, const std::string& log, std::string& error) {
  hal::CandumpWriter writer;
  EXPECT_EQ(writer.open(log), Status::kOk);
  std::uint64_t frames = 0;
  const Status s = csv_to_log(csv, writer, frames, error);
  EXPECT_EQ(writer.close(), Status::kOk);
  return s;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The cells of `message`'s columns in a CSV row (header gives the columns).
std::vector<std::string> cells(const std::string& header, const std::string& row, const std::string& message) {
  std::vector<std::string> names, values, out;
  for (std::string::size_type a = 0, b;; a = b + 1) {
    b = header.find(',', a);
    names.push_back(header.substr(a, b - a));
    if (b == std::string::npos) break;
  }
  for (std::string::size_type a = 0, b;; a = b + 1) {
    b = row.find(',', a);
    values.push_back(row.substr(a, b - a));
    if (b == std::string::npos) break;
  }
  EXPECT_EQ(names.size(), values.size());
  for (std::size_t i = 0; i < names.size() && i < values.size(); ++i) {
    if (names[i].rfind(message + ".", 0) == 0) out.push_back(values[i]);
  }
  return out;
}

TEST(LogToCsv, PhysicalValuesAndValidityComputedByHand) {
  const std::string log = temp_path("hand.log");
  write_text(log,
             // BattCurrent_A raw 0x8234 = 33332: 33332 x 0.05 - 1600 = 66.6 A
             "(1700000000.000010) can0 0CFF10F3#3482FFFFFFFFFFFF\n"
             // PackVoltage_V raw 0x7E90 = 32400: x 0.02 = 648 V; PackAbsCurrent_A raw 0x0FA0 = 4000: x 0.05 = 200 A
             "(1700000000.500000) can1 18FF14F4#907EA00FFFFFFFFF\n"
             // VehicleSpeed_kph raw 0x1A80 = 6784: / 256 = 26.5 km/h
             "(1700000001.000000) can0 18FF150B#801AFFFFFFFFFFFF\n"
             // BattCurrent_A raw 0xFF00: first "not available" raw -> NA
             "(1700000001.010000) can0 0CFF10F3#00FFFFFFFFFFFFFF\n"
             // raw 0xFFFF: not available, not the first of the range -> NA:0xFFFF
             "(1700000001.020000) can0 0CFF10F3#FFFFFFFFFFFFFFFF\n"
             // raw 0xFE00: first "error" raw -> ERR
             "(1700000001.030000) can0 0CFF10F3#00FEFFFFFFFFFFFF\n"
             // raw 0xFB00 = 64256 > 64255 (1612.75 A): out of range -> OOR:0xFB00
             "(1700000001.040000) can0 0CFF10F3#00FBFFFFFFFFFFFF\n"
             // Body_Status: KeyState raw 2 (Run), AmbientTemp raw 0x24B8 = 9400: x 0.03125 - 273 = 20.75 degC
             "(1700000001.050000) can0 18FF1821#F2B824FFFFFFFFFF\n");
  const auto lines = lines_of(to_csv(log, false));
  ASSERT_EQ(lines.size(), 9u);
  const std::string& h = lines[0];
  EXPECT_EQ(h.rfind("time_s,interface,message,BMS_BattCurrent.BattCurrent_A,", 0), 0u);
  EXPECT_EQ(lines[1].rfind("1700000000.000010,can0,BMS_BattCurrent,66.6,", 0), 0u) << lines[1];
  EXPECT_EQ(cells(h, lines[1], "BMS_BattCurrent"), std::vector<std::string>{"66.6"});
  EXPECT_EQ(cells(h, lines[1], "PackMeter_Measure"), (std::vector<std::string>{"", ""}));
  EXPECT_EQ(lines[2].rfind("1700000000.500000,can1,PackMeter_Measure,", 0), 0u);
  EXPECT_EQ(cells(h, lines[2], "PackMeter_Measure"), (std::vector<std::string>{"648", "200"}));
  EXPECT_EQ(cells(h, lines[3], "VehicleSpeed"), std::vector<std::string>{"26.5"});
  EXPECT_EQ(cells(h, lines[4], "BMS_BattCurrent"), std::vector<std::string>{"NA"});
  EXPECT_EQ(cells(h, lines[5], "BMS_BattCurrent"), std::vector<std::string>{"NA:0xFFFF"});
  EXPECT_EQ(cells(h, lines[6], "BMS_BattCurrent"), std::vector<std::string>{"ERR"});
  EXPECT_EQ(cells(h, lines[7], "BMS_BattCurrent"), std::vector<std::string>{"OOR:0xFB00"});
  EXPECT_EQ(cells(h, lines[8], "Body_Status"), (std::vector<std::string>{"2", "20.75"}));
}

TEST(LogToCsv, WideForwardFillsTheLastValueOfEverySignal) {
  const std::string log = temp_path("wide.log");
  write_text(log,
             "(1700000000.000000) can0 0CFF10F3#3482FFFFFFFFFFFF\n"
             "(1700000000.001000) can0 18FF150B#801AFFFFFFFFFFFF\n"
             "(1700000000.002000) can0 0CFF10F3#00FFFFFFFFFFFFFF\n");
  const auto lines = lines_of(to_csv(log, true));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(cells(lines[0], lines[1], "VehicleSpeed"), std::vector<std::string>{""});  // not seen yet
  EXPECT_EQ(cells(lines[0], lines[2], "BMS_BattCurrent"), std::vector<std::string>{"66.6"});
  EXPECT_EQ(cells(lines[0], lines[3], "BMS_BattCurrent"), std::vector<std::string>{"NA"});
  EXPECT_EQ(cells(lines[0], lines[3], "VehicleSpeed"), std::vector<std::string>{"26.5"});
}

TEST(LogToCsv, SkipsAndCountsUnknownIdsAndWrongLengths) {
  const std::string log = temp_path("skip.log");
  write_text(log,
             "(1700000000.000000) can0 0CFF10F3#3482FFFFFFFFFFFF\n"
             "(1700000000.001000) can0 18FEF100#0011223344556677\n"  // not in the DBC
             "(1700000000.002000) can0 0CFF10F3#3482\n"              // DBC id, 2 bytes
             "(1700000000.003000) can0 123#00\n");                   // standard id: unknown
  ToCsvResult r;
  EXPECT_EQ(lines_of(to_csv(log, false, &r)).size(), 2u);
  EXPECT_EQ(r.rows, 1u);
  EXPECT_EQ(r.unknown_id, 2u);
  EXPECT_EQ(r.wrong_length, 1u);
}

// Every raw of every signal (16 bits and below; a sample of wider ones) survives the text.
TEST(LogCsvValues, EveryRawSurvivesFormatAndParse) {
  std::mt19937_64 rng(7);
  for (const auto& m : bus_messages()) {
    for (std::size_t i = 0; i < m.signals.size(); ++i) {
      const SignalDesc& s = m.signals[i];
      const std::uint64_t all = (1ull << s.bit_size) - 1;
      const std::uint64_t n = s.bit_size <= 16 ? all + 1 : 100000;
      for (std::uint64_t k = 0; k < n; ++k) {
        const std::uint64_t raw = s.bit_size <= 16 ? k : (k < 10 ? all - k : rng() & all);
        std::string text, why;
        format_value(s, raw, m.validity_of(i, raw), text);
        std::uint64_t back = ~0ull;
        ASSERT_TRUE(parse_value(m, i, text, back, why)) << m.name << "." << s.name << " " << text << ": " << why;
        ASSERT_EQ(back, raw) << m.name << "." << s.name << " " << text;
      }
    }
  }
}

TEST(LogCsvValues, RejectsNumbersOutsideTheDbcRangeAndBadTokens) {
  const MessageDesc* m = find_message("BMS_BattCurrent");
  ASSERT_NE(m, nullptr);
  std::uint64_t raw = 0;
  std::string why;
  EXPECT_TRUE(parse_value(*m, 0, "1612.75", raw, why));
  EXPECT_EQ(raw, 64255u);
  EXPECT_TRUE(parse_value(*m, 0, "-1600.02", raw, why));  // rounds to raw 0
  EXPECT_EQ(raw, 0u);
  EXPECT_FALSE(parse_value(*m, 0, "1612.8", raw, why));  // raw 64256
  EXPECT_NE(why.find("outside the DBC range"), std::string::npos) << why;
  EXPECT_FALSE(parse_value(*m, 0, "12,5", raw, why));
  EXPECT_FALSE(parse_value(*m, 0, "NA:0x1234", raw, why));  // a valid raw, not "not available"
  EXPECT_FALSE(parse_value(*m, 0, "OOR", raw, why));        // needs its raw
  const MessageDesc* est = find_message("Est_Status");
  ASSERT_NE(est, nullptr);
  EXPECT_FALSE(parse_value(*est, 0, "2", raw, why));  // FaultStale is 1 bit
}

// A random log of every DBC message (raws anywhere in each signal's bits, so also NA,
// error and out of range) plus the synthetic input log: log -> CSV -> log is byte-identical.
TEST(LogRoundTrip, LogToCsvToLogIsByteIdentical) {
  const std::string log = temp_path("random.log");
  {
    hal::CandumpWriter w;
    ASSERT_EQ(w.open(log), Status::kOk);
    std::mt19937_64 rng(42);
    const auto& messages = bus_messages();
    for (int k = 0; k < 20000; ++k) {
      const MessageDesc& m = messages[rng() % messages.size()];
      std::uint64_t raw[kMaxSignals];
      for (std::size_t i = 0; i < m.signals.size(); ++i) raw[i] = rng() & ((1ull << m.signals[i].bit_size) - 1);
      hal::CanFrame f;
      f.timestamp_us = 1'700'000'000'000'000 + k * 997;
      f.id = m.id;
      f.extended = m.extended;
      f.length = static_cast<std::uint8_t>(m.length);
      m.encode(raw, f.data.data());
      ASSERT_EQ(w.write(f, k % 3 ? "can0" : "vcan12"), Status::kOk);
    }
    ASSERT_EQ(w.close(), Status::kOk);
  }
  const std::string synth = temp_path("synth.log");
  SynthOptions options;
  options.frames = 5000;
  std::string error;
  ASSERT_EQ(write_synth_log(synth, options, error), Status::kOk) << error;

  for (const std::string& original : {log, synth}) {
    for (bool wide : {false, true}) {
      to_csv(original, wide);
      const std::string csv = original + (wide ? ".wide.csv" : ".csv");
      const std::string back = original + (wide ? ".wide.back.log" : ".back.log");
      ASSERT_EQ(from_csv(csv, back, error), Status::kOk) << error;
      EXPECT_TRUE(read_text(back) == read_text(original)) << original << (wide ? " --wide" : "");
    }
  }
}

TEST(LogFromCsv, ErrorsNameFileLineAndColumn) {
  const std::string csv = temp_path("bad.csv");
  const std::string log = temp_path("bad.log");
  const std::string header = "time_s,interface,message,BMS_BattCurrent.BattCurrent_A,VehicleSpeed.VehicleSpeed_kph\n";
  std::string error;
  write_text(csv, header + "1700000000.000000,can0,BMS_BattCurrent,66.6,\n1700000000.010000,can0,BMS_BattCurrent,abc,\n");
  EXPECT_EQ(from_csv(csv, log, error), Status::kParseError);
  EXPECT_NE(error.find(csv + ":3: BMS_BattCurrent.BattCurrent_A:"), std::string::npos) << error;
  write_text(csv, header + "1700000000.000000,can0,BMS_Limits,1,\n");
  EXPECT_EQ(from_csv(csv, log, error), Status::kParseError);
  EXPECT_NE(error.find(":2: no column BMS_Limits.BattDischargeLimit_A"), std::string::npos) << error;
  write_text(csv, header + "1700000000.5.1,can0,VehicleSpeed,,1\n");
  EXPECT_EQ(from_csv(csv, log, error), Status::kParseError);
  EXPECT_NE(error.find(":2: time_s"), std::string::npos) << error;
  write_text(csv, header + "1700000000,can0,NoSuchMessage,,1\n");
  EXPECT_EQ(from_csv(csv, log, error), Status::kParseError);
  EXPECT_NE(error.find(":2: message 'NoSuchMessage'"), std::string::npos) << error;
  write_text(csv, header + "1700000000,can 0,VehicleSpeed,,1\n");
  EXPECT_EQ(from_csv(csv, log, error), Status::kParseError);
  EXPECT_NE(error.find(":2: interface name 'can 0' has a blank"), std::string::npos) << error;
  write_text(csv, "time_s,interface,message,BMS_BattCurrent.Nope\n");
  EXPECT_EQ(from_csv(csv, log, error), Status::kParseError);
  EXPECT_NE(error.find(":1: header"), std::string::npos) << error;

  // A hand-written row: fewer decimals, NA by name.
  write_text(csv, header + "1700000000.5,can0,VehicleSpeed,,NA\n1700000001,can0,BMS_BattCurrent,66.6,\n");
  ASSERT_EQ(from_csv(csv, log, error), Status::kOk) << error;
  EXPECT_EQ(read_text(log),
            "(1700000000.500000) can0 18FF150B#00FFFFFFFFFFFFFF\n"
            "(1700000001.000000) can0 0CFF10F3#3482FFFFFFFFFFFF\n");
}

// 100 BMS_BattCurrent frames at 10 ms with the 51st (t = 0.500 s) missing, 10 VehicleSpeed
// frames at 100 ms, 2 unknown-id frames, 1 wrong-length frame and 2 malformed lines.
TEST(LogStats, KnownGapRatesAndCounts) {
  const std::string log = temp_path("gap.log");
  std::string text;
  char line[96];
  for (int k = 0; k < 100; ++k) {
    if (k != 50) {
      std::snprintf(line, sizeof line, "(1700000000.%06d) can0 0CFF10F3#3482FFFFFFFFFFFF\n", k * 10000);
      text += line;
    }
    if (k % 10 == 0) {
      std::snprintf(line, sizeof line, "(1700000000.%06d) can0 18FF150B#801AFFFFFFFFFFFF\n", k * 10000 + 5000);
      text += line;
    }
  }
  text += "(1700000001.000000) can0 18FEF100#00\n(1700000001.001000) can0 18FEF100#00\n";
  text += "(1700000001.002000) can0 0CFF10F3#3482\n";
  text += "this is no candump line\n(1700000001.003000) can0 0CFF10F3#34821\n";
  write_text(log, text);

  hal::CandumpReader reader;
  std::vector<std::string> reports;
  reader.set_diagnostics([&reports](const std::string& m) { reports.push_back(m); });
  ASSERT_EQ(reader.open(log), Status::kOk);
  StatsAccumulator acc;
  hal::CanFrame f;
  while (reader.next(f) == Status::kOk) acc.add(f);
  const LogStats s = acc.finish(log, reader.counters().lines, reader.counters().malformed);

  // 99 + 10 + 2 + 1 frames on 114 lines.
  EXPECT_EQ(s.frames, 112u);
  EXPECT_EQ(s.lines, 114u);
  EXPECT_EQ(s.malformed_lines, 2u);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].rfind(log + ":113: ", 0), 0u) << reports[0];
  EXPECT_EQ(reports[1].rfind(log + ":114: ", 0), 0u) << reports[1];
  EXPECT_EQ(s.unknown_id_frames, 2u);
  ASSERT_EQ(s.unknown_ids.size(), 1u);
  EXPECT_EQ(s.unknown_ids.begin()->first.first, 0x18FEF100u);
  EXPECT_EQ(s.wrong_length_frames, 1u);

  const MessageStats& bc = s.messages[0];
  ASSERT_EQ(bc.message->name, "BMS_BattCurrent");
  EXPECT_EQ(bc.count, 99u);
  EXPECT_EQ(bc.wrong_length, 1u);
  EXPECT_EQ(bc.min_interval_us, 10000);
  EXPECT_EQ(bc.max_interval_us, 20000);
  // 98 intervals over 0.990 s: mean 10.1020 ms, 98.99 Hz against the DBC's 100 Hz.
  EXPECT_NEAR(bc.mean_interval_s(), 0.990 / 98, 1e-12);
  EXPECT_NEAR(bc.rate_hz(), 98 / 0.990, 1e-9);
  EXPECT_DOUBLE_EQ(bc.expected_hz(), 100.0);
  ASSERT_EQ(bc.gap_count, 3u);
  EXPECT_EQ(bc.gaps[0].at_us, 1'700'000'000'490'000);  // the frame before the missing one
  EXPECT_EQ(bc.gaps[0].length_us, 20000);
  EXPECT_EQ(bc.gaps[1].length_us, 10000);

  const MessageStats& vs = s.messages[5];
  ASSERT_EQ(vs.message->name, "VehicleSpeed");
  EXPECT_EQ(vs.count, 10u);
  EXPECT_NEAR(vs.rate_hz(), 10.0, 1e-9);
  EXPECT_EQ(vs.min_interval_us, 100000);
  EXPECT_EQ(vs.max_interval_us, 100000);

  const std::string json = stats_json(s);
  EXPECT_NE(json.find("\"gaps\":[{\"at_s\":1700000000.490000,\"length_ms\":20}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"unknown_ids\":[{\"id\":\"0x18FEF100\",\"frames\":2}]"), std::string::npos) << json;
}

}  // namespace
