// The registry and main of the ECU's GoogleTest subset (gtest/gtest.h next to this file): runs
// every registered test, prints each failure and `N passed, N failed` through semihosting, and
// exits 1 if a test failed. --gtest_filter=-PATTERN:... (semihosting command line) leaves tests
// out, as GoogleTest's negative filter does. Exit 2: the registry overflowed (tests would be left
// out silently).
#include <gtest/gtest.h>

#include "firmware/target/semihosting.hpp"
#include "firmware/target/text_line.hpp"

namespace testing::internal {
namespace {

TestInfo g_tests[kMaxTests];
std::size_t g_count = 0;
bool g_overflow = false;
int g_failures = 0;  // checks failed in the running test

}  // namespace

bool register_test(const char* suite, const char* name, RunFn run) {
  if (g_count == kMaxTests) {
    g_overflow = true;
    return false;
  }
  g_tests[g_count++] = TestInfo{suite, name, run};
  return true;
}

void write(const char* text) { busrange::target::write_text(text); }

void write_unsigned(unsigned long long v) {
  char s[21];
  int n = 20;
  s[n] = '\0';
  do {
    s[--n] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  write(s + n);
}

void write_signed(long long v) {
  if (v < 0) write("-");
  write_unsigned(v < 0 ? 0ull - static_cast<unsigned long long>(v) : static_cast<unsigned long long>(v));
}

// Six decimals are enough to read a failure; exact digits are not the point.
void write_double(double v) {
  if (v != v) return write("nan");
  if (v < 0) {
    write("-");
    v = -v;
  }
  if (v > 1.7976931348623157e308) return write("inf");
  if (v > 1e18) return write(">1e18");
  const auto whole = static_cast<unsigned long long>(v);
  auto frac = static_cast<unsigned long long>((v - static_cast<double>(whole)) * 1e6 + 0.5);
  write_unsigned(whole);
  write(".");
  char s[7] = "000000";
  for (int i = 5; i >= 0; --i, frac /= 10u) s[i] = static_cast<char>('0' + frac % 10u);
  write(s);
}

void fail_location(const char* file, int line) {
  ++g_failures;
  write(file);
  write(":");
  write_signed(line);
  write(": failed: ");
}

// `*` matches any run of characters: enough for GoogleTest's filter patterns.
bool glob(const char* p, const char* s) {
  if (*p == '\0') return *s == '\0';
  if (*p == '*') return glob(p + 1, s) || (*s != '\0' && glob(p, s + 1));
  return *p == *s && glob(p + 1, s + 1);
}

// "SUITE.NAME" against --gtest_filter=-PATTERN:PATTERN... (negative patterns only: the tests left
// out). The patterns are split in place at ':'.
bool excluded(const TestInfo& t, char* const* patterns, int count) {
  char name[128];
  std::size_t n = 0;
  for (const char* p = t.suite; *p != '\0' && n + 2 < sizeof name;) name[n++] = *p++;
  name[n++] = '.';
  for (const char* p = t.name; *p != '\0' && n + 1 < sizeof name;) name[n++] = *p++;
  name[n] = '\0';
  for (int i = 0; i < count; ++i) {
    if (glob(patterns[i], name)) return true;
  }
  return false;
}

char g_command_line[1024];

// The patterns of "--gtest_filter=-A:B" on the semihosting command line; 0 without one.
int filter_patterns(char** patterns, int max) {
  if (!busrange::target::semihost_command_line(g_command_line, sizeof g_command_line)) return 0;
  constexpr char kFlag[] = "--gtest_filter=-";
  char* p = std::strstr(g_command_line, kFlag);
  if (p == nullptr) return 0;
  p += sizeof kFlag - 1;
  int count = 0;
  while (*p != '\0' && *p != ' ' && count < max) {
    patterns[count++] = p;
    while (*p != '\0' && *p != ' ' && *p != ':') ++p;
    if (*p == '\0') break;
    *p++ = '\0';
  }
  if (*p == ' ') *p = '\0';
  return count;
}

}  // namespace testing::internal

extern "C" int ecu_main() {
  using namespace testing::internal;
  busrange::target::Line().text("[==========] ").decimal(static_cast<std::uint32_t>(g_count)).text(" tests").write();
  char* patterns[32] = {};
  const int pattern_count = filter_patterns(patterns, 32);
  std::uint32_t passed = 0, failed = 0, filtered = 0;
  for (std::size_t i = 0; i < g_count; ++i) {
    if (excluded(g_tests[i], patterns, pattern_count)) {
      ++filtered;
      continue;
    }
    g_failures = 0;
    // Named before it runs: a fault (exit 100 from the start-up's handler) then shows which test.
    busrange::target::Line().text("[ RUN      ] ").text(g_tests[i].suite).text(".").text(g_tests[i].name).write();
    g_tests[i].run();
    if (g_failures == 0) {
      ++passed;
    } else {
      ++failed;
      busrange::target::Line().text("[  FAILED  ] ").text(g_tests[i].suite).text(".").text(g_tests[i].name).write();
    }
  }
  busrange::target::Line().decimal(passed).text(" passed, ").decimal(failed).text(" failed").write();
  if (filtered != 0u) busrange::target::Line().decimal(filtered).text(" filtered out (--gtest_filter)").write();
  if (g_overflow) {
    busrange::target::Line().text("registry full: more than ").decimal(kMaxTests).text(" tests").write();
    return 2;
  }
  return failed == 0 ? 0 : 1;
}
