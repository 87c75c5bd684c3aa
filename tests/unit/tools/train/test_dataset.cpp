// The training CSV (tools/train/dataset.cpp): columns by header name in any order, into the
// network's input order; unknown, repeated or missing columns and too few rows refused with
// file:line (issue 15: a one-line CSV trained to "test RMSE 0" with rc 0; columns were taken
// by position, so a reordered file trained on the wrong inputs without a word).
#include "tools/train/dataset.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace busrange::train {
namespace {

std::string write_csv(const std::string& name, const std::string& header, const std::vector<std::vector<double>>& rows) {
  const std::string path = testing::TempDir() + "/busrange_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream f(path);
  f << header << "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) f << (i ? "," : "") << r[i];
    f << "\n";
  }
  return path;
}

// Twelve samples; torque, speed, eta, soc, temperature, power distinct in every row.
std::vector<std::vector<double>> canonical(std::size_t columns) {
  std::vector<std::vector<double>> rows;
  for (int k = 0; k < 12; ++k) {
    std::vector<double> r = {-100.0 - k, 50.0 + k, 0.9 - 0.01 * k, 0.5 + 0.01 * k, 20.0 + k, -4000.0 - 100 * k};
    if (columns == 4) r = {r[0], r[1], r[2], r[5]};
    if (columns == 5) r = {r[0], r[1], r[2], r[3], r[5]};
    rows.push_back(r);
  }
  return rows;
}

TEST(DatasetCsv, ColumnsAreTakenByNameInAnyOrder) {
  Dataset a, b;
  std::string error;
  ASSERT_EQ(read_dataset_csv(write_csv("canon.csv", "torque_Nm,speed_rad_s,eta_em,soc,battery_temp_C,p_em_W", canonical(6)),
                             a, error),
            Status::kOk)
      << error;
  // The same samples with the columns permuted (and blanks around the names).
  std::vector<std::vector<double>> permuted;
  for (const auto& r : canonical(6)) permuted.push_back({r[5], r[4], r[2], r[0], r[3], r[1]});
  ASSERT_EQ(read_dataset_csv(write_csv("perm.csv", "p_em_W, battery_temp_C ,eta_em,torque_Nm,soc,speed_rad_s", permuted),
                             b, error),
            Status::kOk)
      << error;
  ASSERT_EQ(a.inputs, 5u);
  ASSERT_EQ(b.inputs, 5u);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(dataset_hash(a), dataset_hash(b));
  EXPECT_EQ(b.input(3)[0], -103.0);  // torque first, whatever its column
  EXPECT_EQ(b.output(3)[0], -4300.0);
  Dataset thesis;
  ASSERT_EQ(read_dataset_csv(write_csv("thesis.csv", "eta_em,p_em_W,speed_rad_s,torque_Nm",
                                       [] {
                                         std::vector<std::vector<double>> rows;
                                         for (const auto& r : canonical(4)) rows.push_back({r[2], r[3], r[1], r[0]});
                                         return rows;
                                       }()),
                             thesis, error),
            Status::kOk)
      << error;
  EXPECT_EQ(thesis.inputs, 3u);
  EXPECT_EQ(thesis.input(0)[0], -100.0);
  EXPECT_EQ(thesis.input(0)[1], 50.0);
}

TEST(DatasetCsv, BadHeadersAndTooFewRowsAreMalformed) {
  const struct {
    const char* name;
    const char* header;
    std::size_t columns;
    const char* message;
  } cases[] = {
      {"unknown.csv", "torque,speed_rad_s,eta_em,p_em_W", 4, ":1: unknown column \"torque\""},
      {"twice.csv", "torque_Nm,speed_rad_s,torque_Nm,p_em_W", 4, ":1: column \"torque_Nm\" given twice"},
      {"no_output.csv", "torque_Nm,speed_rad_s,eta_em,soc", 4, ":1: no p_em_W column"},
      {"no_eta.csv", "torque_Nm,speed_rad_s,soc,p_em_W", 4, ":1: no eta_em column"},
      {"temp_no_soc.csv", "torque_Nm,speed_rad_s,eta_em,battery_temp_C,p_em_W", 5, ":1: battery_temp_C needs a soc column"},
  };
  for (const auto& c : cases) {
    Dataset d;
    std::string error;
    const std::string path = write_csv(c.name, c.header, canonical(c.columns));
    EXPECT_EQ(read_dataset_csv(path, d, error), Status::kParseError) << c.name;
    EXPECT_NE(error.find(path + c.message), std::string::npos) << error;
  }
  for (std::size_t rows : {0u, 1u, 9u}) {
    auto r = canonical(4);
    r.resize(rows);
    Dataset d;
    std::string error;
    const std::string path = write_csv("few.csv", "torque_Nm,speed_rad_s,eta_em,p_em_W", r);
    EXPECT_EQ(read_dataset_csv(path, d, error), Status::kParseError) << rows;
    EXPECT_NE(error.find(std::to_string(rows) + " samples; training and its 8/2 train/test split need at least 10"),
              std::string::npos)
        << error;
  }
  auto ten = canonical(4);
  ten.resize(10);
  Dataset d;
  std::string error;
  EXPECT_EQ(read_dataset_csv(write_csv("ten.csv", "torque_Nm,speed_rad_s,eta_em,p_em_W", ten), d, error), Status::kOk)
      << error;
}

}  // namespace
}  // namespace busrange::train
