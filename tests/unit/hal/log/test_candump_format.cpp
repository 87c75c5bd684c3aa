// Every candump -L line form, parsed and formatted, byte for byte as can-utils writes it
// (lib.c sprint_canframe, candump's "(%010ld.%06ld) %s %s").
#include <gtest/gtest.h>

#include <string>

#include "hal/log/candump_format.hpp"

namespace busrange::hal::candump {
namespace {

struct Parsed {
  Status status;
  CanFrame frame;
  std::string interface;
  std::string reason;
};

Parsed Parse(std::string_view line) {
  Parsed p;
  std::string_view name;
  const char* reason = "";
  p.status = parse_line(line, p.frame, name, reason);
  p.interface = std::string(name);
  p.reason = reason;
  return p;
}

std::string Format(const CanFrame& f, std::string_view interface = "can0") {
  char buf[kMaxLineLength];
  const std::size_t n = format_line(f, interface, buf, sizeof buf);
  return std::string(buf, n);
}

// Parses `line`, checks it formats back to exactly `line`, returns the frame.
CanFrame RoundTrip(const std::string& line) {
  const Parsed p = Parse(line);
  EXPECT_EQ(p.status, Status::kOk) << line << ": " << p.reason;
  EXPECT_EQ(Format(p.frame, p.interface), line + "\n");
  return p.frame;
}

TEST(CandumpFormat, StandardDataFrame) {
  const CanFrame f = RoundTrip("(1436509052.249713) can0 123#DEADBEEF");
  EXPECT_EQ(f.timestamp_us, 1436509052249713);
  EXPECT_EQ(f.id, 0x123u);
  EXPECT_FALSE(f.extended || f.fd || f.remote || f.error);
  ASSERT_EQ(f.length, 4);
  EXPECT_EQ(f.data[0], 0xDE);
  EXPECT_EQ(f.data[3], 0xEF);
}

TEST(CandumpFormat, ZeroLengthAndFullLength) {
  EXPECT_EQ(RoundTrip("(0000000001.000000) vcan0 7FF#").length, 0);
  EXPECT_EQ(RoundTrip("(0000000001.000000) vcan0 000#0102030405060708").length, 8);
}

TEST(CandumpFormat, ExtendedIdHasEightDigits) {
  const CanFrame f = RoundTrip("(1436509052.249713) can0 1F334455#1122");
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x1F334455u);
  const CanFrame low = RoundTrip("(1436509052.249713) can0 00000123#");
  EXPECT_TRUE(low.extended);
  EXPECT_EQ(low.id, 0x123u);
}

TEST(CandumpFormat, RemoteFramesWithAndWithoutLength) {
  CanFrame f = RoundTrip("(1436509052.249713) can0 123#R");
  EXPECT_TRUE(f.remote);
  EXPECT_EQ(f.length, 0);
  f = RoundTrip("(1436509052.249713) can0 123#R5");
  EXPECT_EQ(f.length, 5);
  f = RoundTrip("(1436509052.249713) can0 1ABCDE00#R8");
  EXPECT_TRUE(f.remote && f.extended);
  EXPECT_EQ(f.length, 8);
  EXPECT_EQ(Parse("(1436509052.249713) can0 123#r").status, Status::kOk);  // lower case too
}

TEST(CandumpFormat, FdFramesCarryTheFlagsNibble) {
  CanFrame f = RoundTrip("(1436509052.249713) can0 123##1112233");
  EXPECT_TRUE(f.fd);
  EXPECT_TRUE(f.bit_rate_switch);
  EXPECT_FALSE(f.error_passive);
  EXPECT_EQ(f.length, 3);
  f = RoundTrip("(1436509052.249713) can0 12345678##3");
  EXPECT_TRUE(f.fd && f.extended && f.bit_rate_switch && f.error_passive);
  EXPECT_EQ(f.length, 0);
  std::string line = "(1436509052.249713) can0 321##2";
  for (int i = 0; i < 64; ++i) line += "A5";
  f = RoundTrip(line);
  EXPECT_EQ(f.length, 64);
  // Kernels with CAN XL support set FDF (4) in every FD frame: read, not written back.
  const Parsed fdf = Parse("(1.000000) can0 123##5AA");
  ASSERT_EQ(fdf.status, Status::kOk);
  EXPECT_TRUE(fdf.frame.bit_rate_switch);
  EXPECT_EQ(Format(fdf.frame), "(0000000001.000000) can0 123##1AA\n");
}

TEST(CandumpFormat, ErrorFramesCarryTheErrorFlagInTheId) {
  const CanFrame f = RoundTrip("(1436509052.249713) can0 20000080#0000000000000000");
  EXPECT_TRUE(f.error);
  EXPECT_FALSE(f.extended);
  EXPECT_EQ(f.id, can_error::kBusError);
  EXPECT_EQ(f.length, 8);
  const CanFrame c = RoundTrip("(1436509052.249713) can0 20000004#0004000000000000");
  EXPECT_EQ(c.id, can_error::kController);
  EXPECT_EQ(c.data[1], 0x04);
}

TEST(CandumpFormat, LenientInputsCanplayerAccepts) {
  // '.' between bytes, lower-case hex, tabs and several blanks, CRLF line ends.
  const Parsed p = Parse("(1436509052.249713)\tcan1   1f334455#11.22.aa\r");
  ASSERT_EQ(p.status, Status::kOk) << p.reason;
  EXPECT_EQ(p.interface, "can1");
  EXPECT_EQ(p.frame.length, 3);
  EXPECT_EQ(p.frame.data[2], 0xAA);
  EXPECT_EQ(Format(p.frame, p.interface), "(1436509052.249713) can1 1F334455#1122AA\n");
}

TEST(CandumpFormat, TimestampsArePaddedLikeCandump) {
  CanFrame f;
  f.id = 1;
  f.timestamp_us = 5;
  EXPECT_EQ(Format(f), "(0000000000.000005) can0 001#\n");
  f.timestamp_us = 12345678901234567;  // 11-digit seconds: no truncation
  EXPECT_EQ(Format(f), "(12345678901.234567) can0 001#\n");
}

TEST(CandumpFormat, MalformedLinesAreRejectedWithAReason) {
  const char* bad[] = {
      "",
      "1436509052.249713 can0 123#00",           // no parentheses
      "(1436509052.2497) can0 123#00",           // 4 fraction digits
      "(1436509052.249713)can0 123#00",          // no blank
      "(1436509052.249713) can0",                // no frame
      "(1436509052.249713) can0 123",            // no '#'
      "(1436509052.249713) can0 12#00",          // 2-digit id
      "(1436509052.249713) can0 1234#00",        // 4-digit id
      "(1436509052.249713) can0 800#00",         // standard id above 0x7FF
      "(1436509052.249713) can0 40000000#00",    // EFF/RTR flag bits in the text
      "(1436509052.249713) can0 12G#00",         // bad hex in the id
      "(1436509052.249713) can0 123#0",          // odd digit count
      "(1436509052.249713) can0 123#0G",         // bad hex in the data
      "(1436509052.249713) can0 123#000102030405060708",  // 9 classic bytes
      "(1436509052.249713) can0 123##1000102030405060708",  // FD length 9
      "(1436509052.249713) can0 123##G00",       // bad flags nibble
      "(1436509052.249713) can0 123##",          // missing flags nibble
      "(1436509052.249713) can0 123#R9",         // remote length above 8
      "(1436509052.249713) can0 123#R55",        // text after the remote length
      "(1436509052.249713) can0 20000080#R",     // remote error frame
      "(1436509052.249713) can0 20000080##100",  // FD error frame
      "(1436509052.249713) can0 123#00 junk",    // trailing text
      "(1436509052.249713) averyveryverylongname 123#00",  // interface name > 15
  };
  for (const char* line : bad) {
    const Parsed p = Parse(line);
    EXPECT_EQ(p.status, Status::kParseError) << "accepted: " << line;
    EXPECT_FALSE(p.reason.empty()) << line;
  }
}

TEST(CandumpFormat, FormatRefusesFramesThatCannotExist) {
  CanFrame f;
  f.id = 0x800;
  EXPECT_EQ(Format(f), "");
  f.id = 1;
  f.timestamp_us = -1;
  EXPECT_EQ(Format(f), "");
  f.timestamp_us = 0;
  EXPECT_EQ(Format(f, ""), "");
  EXPECT_EQ(Format(f, "sixteen-chars-xx"), "");
  char tiny[8];
  EXPECT_EQ(format_line(f, "can0", tiny, sizeof tiny), 0u);
}

}  // namespace
}  // namespace busrange::hal::candump
