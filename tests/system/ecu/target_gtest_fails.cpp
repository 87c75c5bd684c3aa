// The ECU's GoogleTest subset must be able to fail: one test passes, one fails an EXPECT (and goes
// on), one fails an ASSERT (and stops there). The image must exit 1
// (ecu_unit_tests_can_fail); the last test checks the ASSERT left its body: 2 passed, 2 failed.
#include <gtest/gtest.h>

namespace {
int after_assert = 0;
}

TEST(TargetGtestSelfTest, Passes) {
  EXPECT_EQ(1 + 1, 2);
  EXPECT_NEAR(0.1 + 0.2, 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(0.1 + 0.2, 0.3);
}

TEST(TargetGtestSelfTest, ExpectFailsAndContinues) {
  EXPECT_EQ(2 + 2, 5) << "deliberate " << 42 << " " << 1.5;
  EXPECT_TRUE(true);
}

TEST(TargetGtestSelfTest, AssertFailsAndStops) {
  ASSERT_LT(3.0, 2.0) << "deliberate";
  ++after_assert;  // never reached
}

// Checked last: a fatal failure left the body before the increment.
TEST(TargetGtestSelfTest, ZAssertStopped) { EXPECT_EQ(after_assert, 0); }
