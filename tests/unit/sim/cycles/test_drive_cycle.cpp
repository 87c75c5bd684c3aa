// Drive-cycle loader: the bundled files against their source READMEs, interpolation
// by hand, and every malformed-input error with its file:line.
#include "sim/cycles/drive_cycle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace busrange::sim {
namespace {

const std::string kDataDir = BUSRANGE_DATA_DIR;
constexpr double kMph = 0.44704;

struct BundledCycle {
  const char* file;
  const char* name;
  std::size_t rows;
  double duration_s;
  double distance_km;  // data/cycles/*/README.md
  double max_speed_m_s;
};

class BundledCycles : public ::testing::TestWithParam<BundledCycle> {};

TEST_P(BundledCycles, MatchTheSourceReadme) {
  const BundledCycle& c = GetParam();
  DriveCycle cycle;
  std::string error;
  ASSERT_EQ(load_drive_cycle(kDataDir + "/cycles/" + c.file, cycle, error), Status::kOk) << error;
  EXPECT_EQ(cycle.name(), c.name);
  EXPECT_EQ(cycle.samples().size(), c.rows);
  EXPECT_DOUBLE_EQ(cycle.duration_s(), c.duration_s);
  EXPECT_NEAR(cycle.distance_m(), c.distance_km * 1000.0, c.distance_km * 1000.0 * 1e-3);
  EXPECT_NEAR(cycle.max_speed_m_s(), c.max_speed_m_s, 0.005 * c.max_speed_m_s);
  EXPECT_EQ(cycle.speed_at(0.0), 0.0);
  EXPECT_EQ(cycle.grade_at(100.0), 0.0);
}

// v_max from the READMEs (mph or km/h), so the unit conversion is checked too.
INSTANTIATE_TEST_SUITE_P(
    Data, BundledCycles,
    ::testing::Values(
        BundledCycle{"advisor/CYC_MANHATTAN.csv", "CYC_MANHATTAN", 1090, 1089, 3.324, 25.3 * kMph},
        BundledCycle{"advisor/CYC_NewYorkBus.csv", "CYC_NewYorkBus", 601, 600, 0.989, 30.8 * kMph},
        BundledCycle{"advisor/CYC_OCC.csv", "CYC_OCC", 1910, 1909, 10.526, 40.6 * kMph},
        BundledCycle{"advisor/CYC_CBDBUS.csv", "CYC_CBDBUS", 575, 574, 3.228, 20.0 * kMph},
        BundledCycle{"advisor/CYC_ARTERIAL.csv", "CYC_ARTERIAL", 292, 291, 3.221, 40.0 * kMph},
        BundledCycle{"advisor/CYC_COMMUTER.csv", "CYC_COMMUTER", 330, 329, 6.442, 55.0 * kMph},
        BundledCycle{"advisor/CYC_UDDSHDV.csv", "CYC_UDDSHDV", 1061, 1060, 8.935, 58.0 * kMph},
        BundledCycle{"fastsim/udds.csv", "udds", 1370, 1369, 11.99, 91.3 / 3.6},
        BundledCycle{"fastsim/hwfet.csv", "hwfet", 766, 765, 16.51, 96.4 / 3.6},
        BundledCycle{"fastsim/wltc_3b.csv", "wltc_3b", 1801, 1800, 23.27, 131.3 / 3.6},
        BundledCycle{"fastsim/us06.csv", "us06", 601, 600, 12.89, 129.2 / 3.6}),
    [](const auto& test) { return std::string(test.param.name); });

DriveCycle parse_ok(const std::string& text) {
  DriveCycle cycle;
  std::string error;
  EXPECT_TRUE(parse_drive_cycle(text, "t.csv", cycle, error)) << error;
  return cycle;
}

TEST(DriveCycle, InterpolatesSpeedAndGradeLinearly) {
  const DriveCycle c = parse_ok("cycSecs,cycMps,cycGrade\n0,0,0\n2,4,0.02\n6,0,-0.02\n");
  EXPECT_DOUBLE_EQ(c.speed_at(0.5), 1.0);
  EXPECT_DOUBLE_EQ(c.speed_at(2.0), 4.0);
  EXPECT_DOUBLE_EQ(c.speed_at(3.0), 3.0);
  EXPECT_DOUBLE_EQ(c.grade_at(1.0), 0.01);
  EXPECT_DOUBLE_EQ(c.grade_at(4.0), 0.0);
  EXPECT_DOUBLE_EQ(c.duration_s(), 6.0);
  EXPECT_DOUBLE_EQ(c.distance_m(), 4.0 + 8.0);  // two triangles
  EXPECT_DOUBLE_EQ(c.max_speed_m_s(), 4.0);
  EXPECT_EQ(c.name(), "t.csv");
}

TEST(DriveCycle, HoldsTheEndValuesOutsideTheCycle) {
  const DriveCycle c = parse_ok("cycSecs,cycMps,cycGrade\n10,1,0.01\n20,3,0.03\n");
  EXPECT_DOUBLE_EQ(c.speed_at(-5.0), 1.0);
  EXPECT_DOUBLE_EQ(c.speed_at(1e9), 3.0);
  EXPECT_DOUBLE_EQ(c.grade_at(25.0), 0.03);
  EXPECT_DOUBLE_EQ(c.at(-5.0).time_s, 10.0);
  EXPECT_DOUBLE_EQ(c.speed_at(std::nan("")), 1.0);
}

TEST(DriveCycle, ConvertsAdvisorMphToMetresPerSecond) {
  const DriveCycle c = parse_ok("time_s,speed_mph\n0,0\n1,10\n");
  EXPECT_DOUBLE_EQ(c.speed_at(1.0), 4.4704);
  EXPECT_DOUBLE_EQ(c.grade_at(0.5), 0.0);
}

TEST(DriveCycle, RandomAccessAgreesWithSequentialAccess) {
  DriveCycle cycle;
  std::string error;
  ASSERT_EQ(load_drive_cycle(kDataDir + "/cycles/advisor/CYC_OCC.csv", cycle, error), Status::kOk) << error;
  // Sequential at 100 Hz (the cursor path), then the same times backwards (the search).
  std::vector<double> forward;
  for (int k = 0; k <= 190900; k += 7) forward.push_back(cycle.speed_at(k * 0.01));
  std::size_t j = forward.size();
  for (int k = 190900 / 7 * 7; k >= 0; k -= 7) EXPECT_EQ(cycle.speed_at(k * 0.01), forward[--j]);
  // Against a hand value: samples 100 and 101 of the file, halfway.
  const auto& s = cycle.samples();
  EXPECT_DOUBLE_EQ(cycle.speed_at(100.5), 0.5 * (s[100].speed_m_s + s[101].speed_m_s));
}

TEST(DriveCycle, AcceptsBomCrlfAndBlankLines) {
  const DriveCycle c = parse_ok("\xEF\xBB\xBF" "cycSecs,cycMps,cycGrade,cycRoadType\r\n0,1,0,0\r\n\r\n1,2,0,0");
  EXPECT_EQ(c.samples().size(), 2u);
  EXPECT_DOUBLE_EQ(c.speed_at(1.0), 2.0);
}

std::string parse_error(const std::string& text) {
  DriveCycle cycle;
  std::string error;
  EXPECT_FALSE(parse_drive_cycle(text, "bad.csv", cycle, error));
  EXPECT_TRUE(cycle.empty());  // untouched on failure
  return error;
}

TEST(DriveCycleErrors, NameFileAndLine) {
  EXPECT_EQ(parse_error("time_s,speed_mph\n0,0\n1,2\nabc\n"),
            "bad.csv:4: expected 2 comma-separated numbers, got \"abc\"");
  EXPECT_EQ(parse_error("time_s,speed_mph\n0,0\n1,2,3\n"),
            "bad.csv:3: expected 2 comma-separated numbers, got \"1,2,3\"");
  EXPECT_EQ(parse_error("time_s,speed_mph\n0,0\n1,2x\n"),
            "bad.csv:3: expected 2 comma-separated numbers, got \"1,2x\"");
  EXPECT_EQ(parse_error("time_s,speed_mph\n0,0\n1,\n"),
            "bad.csv:3: expected 2 comma-separated numbers, got \"1,\"");
  EXPECT_EQ(parse_error("time_s,speed_mph\n0,0\n1,2\n1,3\n"),
            "bad.csv:4: time 1 s is not after the previous 1 s (time must strictly increase)");
  EXPECT_EQ(parse_error("time_s,speed_mph\n0,0\n2,2\n1,3\n"),
            "bad.csv:4: time 1 s is not after the previous 2 s (time must strictly increase)");
  EXPECT_EQ(parse_error("cycSecs,cycMps,cycGrade\n0,0,0\n1,-0.5,0\n"), "bad.csv:3: negative speed -0.5");
  EXPECT_EQ(parse_error("cycSecs,cycMps,cycGrade\n0,0,0\n1,nan,0\n"),
            "bad.csv:3: value \"nan\" is not a finite number");
  EXPECT_EQ(parse_error("cycSecs,cycMps,cycGrade\n0,0,0\n1,1,inf\n"),
            "bad.csv:3: value \"inf\" is not a finite number");
  EXPECT_EQ(parse_error(""), "bad.csv: empty file (no header line)");
  EXPECT_EQ(parse_error("\n  \n"), "bad.csv: empty file (no header line)");
  EXPECT_EQ(parse_error("time_s,speed_mph\n0,0\n"), "bad.csv: a drive cycle needs at least 2 samples, got 1");
  EXPECT_EQ(parse_error("\ntime,speed\n0,0\n"),
            "bad.csv:2: unknown header \"time,speed\"; expected \"cycSecs,cycMps,cycGrade[,cycRoadType]\" "
            "(FASTSim) or \"time_s,speed_mph\" (ADVISOR)");
}

TEST(DriveCycleErrors, FromAFileNameThePath) {
  DriveCycle cycle;
  std::string error;
  const std::string missing = kDataDir + "/cycles/no_such_cycle.csv";
  EXPECT_EQ(load_drive_cycle(missing, cycle, error), Status::kNotFound);
  EXPECT_EQ(error, missing + ": cannot open: No such file or directory");
  // A real file in the wrong format: the OCV table (comment lines, no cycle header).
  const std::string ocv = kDataDir + "/ocv/DERIVED_LGM50_cell_ocv_vs_soc.csv";
  EXPECT_EQ(load_drive_cycle(ocv, cycle, error), Status::kParseError);
  EXPECT_EQ(error.rfind(ocv + ":1: unknown header \"# DERIVED", 0), 0u) << error;
}

}  // namespace
}  // namespace busrange::sim
