#include "firmware/numerics/lookup_table.hpp"

#include <gtest/gtest.h>

#include <cmath>

using busrange::numerics::Table1D;

namespace {
constexpr Table1D<double, 3> kTable{{0.0, 1.0, 3.0}, {10.0, 20.0, 40.0}};
}

TEST(Table1D, InterpolatesLinearlyBetweenBreakpoints) {
  EXPECT_DOUBLE_EQ(kTable(0.5), 15.0);   // 10 + 0.5*(20-10)
  EXPECT_DOUBLE_EQ(kTable(2.0), 30.0);   // 20 + (2-1)/(3-1)*(40-20)
  EXPECT_DOUBLE_EQ(kTable(1.0), 20.0);   // on a breakpoint
}

TEST(Table1D, HoldsEndValuesOutside) {
  EXPECT_DOUBLE_EQ(kTable(-5.0), 10.0);
  EXPECT_DOUBLE_EQ(kTable(7.0), 40.0);
  EXPECT_DOUBLE_EQ(kTable(std::nan("")), 10.0);
}

TEST(Table1D, InverseUndoesForward) {
  for (double x = 0.0; x <= 3.0; x += 0.125) {
    EXPECT_NEAR(kTable.inverse(kTable(x)), x, 1e-12) << x;
  }
  EXPECT_DOUBLE_EQ(kTable.inverse(35.0), 2.5);  // 1 + (35-20)/(40-20)*2
}

TEST(Table1D, ChecksMonotonicity) {
  static_assert(kTable.x_increasing());
  constexpr Table1D<double, 3> bad{{0.0, 2.0, 1.0}, {0.0, 1.0, 2.0}};
  static_assert(!bad.x_increasing());
  EXPECT_TRUE(kTable.y_increasing());
}
