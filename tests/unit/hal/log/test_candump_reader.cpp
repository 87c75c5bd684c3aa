// CandumpReader and CandumpWriter: streaming, gzip, malformed lines, and can-utils'
// own parser (log2long) as an independent oracle.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "hal/log/candump_reader.hpp"
#include "hal/log/candump_writer.hpp"

namespace busrange::hal {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "busrange_hal_" + std::to_string(getpid()) + "_" + name;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

void WriteGzip(const std::string& path, const std::string& text) {
  gzFile gz = gzopen(path.c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
  ASSERT_EQ(gzclose(gz), Z_OK);
}

std::vector<CanFrame> ReadAll(CandumpReader& reader, Status* end_status = nullptr) {
  std::vector<CanFrame> frames;
  CanFrame f;
  Status s;
  while ((s = reader.next(f)) == Status::kOk) frames.push_back(f);
  if (end_status != nullptr) *end_status = s;
  return frames;
}

// A mix of every frame form, deterministic.
std::vector<CanFrame> MixedFrames(std::size_t count) {
  std::mt19937 rng(1234);
  std::vector<CanFrame> frames;
  std::int64_t t = 1'700'000'000'000'000;
  for (std::size_t i = 0; i < count; ++i) {
    CanFrame f;
    t += static_cast<std::int64_t>(rng() % 5000);
    f.timestamp_us = t;
    switch (rng() % 6) {
      case 0: f.id = rng() & kStandardIdMask; f.length = static_cast<std::uint8_t>(rng() % 9); break;
      case 1: f.extended = true; f.id = rng() & kExtendedIdMask; f.length = static_cast<std::uint8_t>(rng() % 9); break;
      case 2: f.remote = true; f.id = rng() & kStandardIdMask; f.length = static_cast<std::uint8_t>(rng() % 9); break;
      case 3: {
        static const std::uint8_t kFdLengths[] = {0, 5, 8, 12, 16, 20, 24, 32, 48, 64};
        f.fd = true;
        f.extended = rng() % 2 == 0;
        f.id = rng() & (f.extended ? kExtendedIdMask : kStandardIdMask);
        f.length = kFdLengths[rng() % 10];
        f.bit_rate_switch = rng() % 2 == 0;
        f.error_passive = rng() % 2 == 0;
        break;
      }
      case 4: f.error = true; f.id = rng() & 0x1FF; f.length = 8; break;
      default: f.id = 0x100; f.length = 8; break;
    }
    if (!f.remote) {
      for (std::size_t b = 0; b < f.length; ++b) f.data[b] = static_cast<std::uint8_t>(rng());
    }
    frames.push_back(f);
  }
  return frames;
}

std::string WriteLog(const std::string& path, const std::vector<CanFrame>& frames) {
  CandumpWriter writer;
  EXPECT_EQ(writer.open(path), Status::kOk) << writer.error();
  for (const CanFrame& f : frames) EXPECT_EQ(writer.write(f, "can0"), Status::kOk);
  EXPECT_EQ(writer.close(), Status::kOk) << writer.error();
  return path;
}

void ExpectSameFrames(const std::vector<CanFrame>& got, const std::vector<CanFrame>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_TRUE(same_content(got[i], want[i])) << "frame " << i;
    ASSERT_EQ(got[i].timestamp_us, want[i].timestamp_us) << "frame " << i;
  }
}

TEST(CandumpReader, WriterAndReaderRoundTripEveryForm) {
  const std::vector<CanFrame> frames = MixedFrames(5000);
  const std::string path = WriteLog(TempPath("mixed.log"), frames);
  CandumpReader reader;
  ASSERT_EQ(reader.open(path), Status::kOk);
  EXPECT_FALSE(reader.compressed());
  Status end;
  ExpectSameFrames(ReadAll(reader, &end), frames);
  EXPECT_EQ(end, Status::kEndOfStream);
  EXPECT_EQ(reader.counters().frames, frames.size());
  EXPECT_EQ(reader.counters().malformed, 0u);
  std::remove(path.c_str());
}

TEST(CandumpReader, GzipLogsAreDetectedAndRead) {
  const std::vector<CanFrame> frames = MixedFrames(3000);
  const std::string path = WriteLog(TempPath("mixed.log.gz"), frames);  // ".gz": compressed
  std::ifstream raw(path, std::ios::binary);
  ASSERT_EQ(raw.get(), 0x1F);
  ASSERT_EQ(raw.get(), 0x8B);
  CandumpReader reader;
  ASSERT_EQ(reader.open(path), Status::kOk);
  EXPECT_TRUE(reader.compressed());
  ExpectSameFrames(ReadAll(reader), frames);
  std::remove(path.c_str());
}

TEST(CandumpReader, TruncatedGzipIsAnIoErrorAfterTheGoodFrames) {
  std::string text;
  for (int i = 0; i < 20000; ++i) text += "(1436509052.249713) can0 123#DEADBEEF\n";
  const std::string path = TempPath("cut.log.gz");
  WriteGzip(path, text);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  WriteFile(path, bytes.substr(0, bytes.size() / 2));
  CandumpReader reader;
  ASSERT_EQ(reader.open(path), Status::kOk);
  Status end;
  const auto frames = ReadAll(reader, &end);
  EXPECT_EQ(end, Status::kIoError);
  EXPECT_GT(frames.size(), 0u);
  EXPECT_LT(frames.size(), 20000u);
  // Every frame is whole: the line the error cut short gives none (123#DEAD from 123#DEADBEEF)
  // and is not reported as malformed.
  for (const CanFrame& f : frames) ASSERT_EQ(f.length, 4u);
  EXPECT_EQ(reader.counters().malformed, 0u);
  EXPECT_EQ(reader.counters().lines, frames.size() + 1);
  // The error names the file and the line it cut short (the last one read).
  EXPECT_EQ(reader.error().rfind(path + ":" + std::to_string(reader.counters().lines) + ": ", 0), 0u)
      << reader.error();
  CanFrame after;
  EXPECT_EQ(reader.next(after), Status::kIoError) << "the error stays";
  EXPECT_EQ(reader.error().find("<fd:"), std::string::npos) << reader.error();
  std::remove(path.c_str());
}

TEST(CandumpReader, MalformedLinesAreReportedWithLineNumbersSkippedAndCounted) {
  const std::string path = TempPath("bad.log");
  WriteFile(path,
            "(1.000000) can0 123#00\n"
            "garbage\n"
            "\n"
            "(1.000001) can0 123#0\n"
            "(1.000002) can0 456#11\r\n"
            "(1.000003) can0 789#22");  // last line without '\n'
  CandumpReader reader;
  std::vector<std::string> messages;
  reader.set_diagnostics([&](const std::string& m) { messages.push_back(m); });
  ASSERT_EQ(reader.open(path), Status::kOk);
  const auto frames = ReadAll(reader);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[1].id, 0x456u);
  EXPECT_EQ(frames[2].id, 0x789u);
  EXPECT_EQ(reader.counters().lines, 6u);
  EXPECT_EQ(reader.counters().malformed, 2u);
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_EQ(messages[0].rfind(path + ":2: ", 0), 0u) << messages[0];
  EXPECT_EQ(messages[1].rfind(path + ":4: ", 0), 0u) << messages[1];
  std::remove(path.c_str());
}

TEST(CandumpReader, LinesAcrossBufferBoundariesAndHugeLines) {
  // A line longer than the 1 MiB buffer is skipped as one malformed line; frames around
  // it, and lines straddling refills, still arrive.
  std::string text = "(1.000000) can0 001#01\n" + std::string(3u << 20, 'x') + "\n(1.000001) can0 002#02\n";
  for (int i = 0; i < 100000; ++i) text += "(2.000000) can0 003#0303\n";
  const std::string path = TempPath("huge.log");
  WriteFile(path, text);
  CandumpReader reader;
  reader.set_diagnostics(nullptr);
  ASSERT_EQ(reader.open(path), Status::kOk);
  const auto frames = ReadAll(reader);
  ASSERT_EQ(frames.size(), 100002u);
  EXPECT_EQ(frames[1].id, 2u);
  EXPECT_EQ(reader.counters().malformed, 1u);
  EXPECT_EQ(reader.counters().lines, 100003u);
  std::remove(path.c_str());
}

TEST(CandumpReader, MissingFileAndUnopenedReader) {
  CandumpReader reader;
  CanFrame f;
  EXPECT_EQ(reader.next(f), Status::kUnavailable);
  EXPECT_EQ(reader.open(TempPath("does-not-exist.log")), Status::kNotFound);
  EXPECT_NE(reader.error().find("does-not-exist"), std::string::npos);
  CandumpWriter writer;
  EXPECT_EQ(writer.write(f, "can0"), Status::kUnavailable);
  EXPECT_EQ(writer.open("/nonexistent-dir/x.log"), Status::kNotFound);
}

TEST(CandumpWriter, RefusesUnwritableFrames) {
  CandumpWriter writer;
  const std::string path = TempPath("refuse.log");
  ASSERT_EQ(writer.open(path), Status::kOk);
  CanFrame f;
  f.id = 0x800;
  EXPECT_EQ(writer.write(f, "can0"), Status::kInvalidArgument);
  f.id = 1;
  EXPECT_EQ(writer.write(f, ""), Status::kInvalidArgument);
  EXPECT_EQ(writer.close(), Status::kOk);
  EXPECT_EQ(writer.frames(), 0u);
  std::remove(path.c_str());
}

// A log stops at its limit with a clear error; what fit is written whole.
TEST(CandumpWriter, StopsAtItsSizeLimit) {
  CandumpWriter writer;
  const std::string path = TempPath("limit.log");
  ASSERT_EQ(writer.open(path), Status::kOk);
  writer.set_max_bytes(100);  // "(0000000001.000000) can0 001#01\n" is 32 bytes: 3 fit
  CanFrame f;
  f.id = 1;
  f.length = 1;
  f.timestamp_us = 1000000;
  for (int i = 0; i < 3; ++i) ASSERT_EQ(writer.write(f, "can0"), Status::kOk) << i;
  EXPECT_EQ(writer.write(f, "can0"), Status::kIoError);
  EXPECT_NE(writer.error().find("would exceed 100 bytes"), std::string::npos) << writer.error();
  EXPECT_EQ(writer.close(), Status::kOk);
  EXPECT_EQ(writer.frames(), 3u);
  CandumpReader reader;
  ASSERT_EQ(reader.open(path), Status::kOk);
  EXPECT_EQ(ReadAll(reader).size(), 3u);
  std::remove(path.c_str());
}

// A stream without newlines (/dev/zero given as a log) ends the read at 16 MiB with an error,
// instead of being read for ever.
TEST(CandumpReader, AnEndlessLineEndsTheRead) {
  const std::string path = TempPath("endless.log");
  WriteFile(path, "(1.000000) can0 001#01\n" + std::string(17u << 20, '\0'));
  CandumpReader reader;
  reader.set_diagnostics(nullptr);
  ASSERT_EQ(reader.open(path), Status::kOk);
  CanFrame f;
  std::string_view iface;
  ASSERT_EQ(reader.next(f, iface), Status::kOk);
  EXPECT_EQ(reader.next(f, iface), Status::kIoError);
  EXPECT_NE(reader.error().find("a line longer than 16 MiB"), std::string::npos) << reader.error();
  EXPECT_EQ(reader.next(f, iface), Status::kIoError);  // and stays ended
  std::remove(path.c_str());
}

// can-utils' log2long reads a log with lib.c's parse_canframe and prints every frame in
// long form: an independent parser to check our writer (and so our reader) against.
std::string LongForm(const CanFrame& f) {
  char buf[512];
  int n = std::snprintf(buf, sizeof buf, "(%010lld.%06lld)  can0  ",
                        static_cast<long long>(f.timestamp_us / 1000000),
                        static_cast<long long>(f.timestamp_us % 1000000));
  std::string s(buf, static_cast<std::size_t>(n));
  if (f.error) {
    n = std::snprintf(buf, sizeof buf, "%08X", f.id | 0x20000000u);
  } else if (f.extended) {
    n = std::snprintf(buf, sizeof buf, "%08X", f.id);
  } else {
    n = std::snprintf(buf, sizeof buf, "     %03X", f.id);
  }
  s.append(buf, static_cast<std::size_t>(n));
  n = std::snprintf(buf, sizeof buf, f.fd ? "  [%02d] " : "   [%d] ", f.length);
  s.append(buf, static_cast<std::size_t>(n));
  if (f.remote) return s + " remote request";
  for (std::size_t i = 0; i < f.length; ++i) {
    n = std::snprintf(buf, sizeof buf, " %02X", f.data[i]);
    s.append(buf, static_cast<std::size_t>(n));
  }
  return s;
}

TEST(CandumpOracle, Log2longReadsWhatWeWrite) {
  if (access("/usr/bin/log2long", X_OK) != 0) GTEST_SKIP() << "can-utils log2long not installed";
  const std::vector<CanFrame> frames = MixedFrames(2000);
  const std::string path = WriteLog(TempPath("oracle.log"), frames);
  FILE* pipe = popen(("/usr/bin/log2long < " + path).c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char chunk[65536];
  std::size_t n;
  while ((n = std::fread(chunk, 1, sizeof chunk, pipe)) > 0) out.append(chunk, n);
  ASSERT_EQ(pclose(pipe), 0);
  std::istringstream lines(out);
  std::string line;
  std::size_t i = 0;
  for (; std::getline(lines, line); ++i) {
    ASSERT_LT(i, frames.size());
    const std::string want = LongForm(frames[i]);
    // log2long pads with the ASCII column after the data; compare the frame part.
    ASSERT_EQ(line.substr(0, want.size()), want) << "frame " << i;
  }
  EXPECT_EQ(i, frames.size());
  std::remove(path.c_str());
}

}  // namespace
}  // namespace busrange::hal
