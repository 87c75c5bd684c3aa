// The GoogleTest subset the core's unit tests use, for the ECU (docs/firmware.md, The unit tests
// on the ECU): the same test sources, unchanged, compile against this header on the target build
// and against GoogleTest on the host. No heap, no exceptions, no RTTI, no iostream, no
// std::string: a fixed-size registry filled by static constructors, checks that print the failing
// expression (and arithmetic values) through semihosting, and a main that prints
// `N passed, N failed` and exits non-zero if a test failed.
//
// What it has: TEST, TEST_F (SetUp/TearDown), TEST_P with INSTANTIATE_TEST_SUITE_P over
// ::testing::Values, EXPECT_/ASSERT_ EQ NE LT LE GT GE TRUE FALSE NEAR DOUBLE_EQ FLOAT_EQ STREQ,
// `<< x` after a check (numbers and C strings printed, anything else ignored), SCOPED_TRACE
// (ignored). BUSRANGE_TARGET_TEST is defined, for the few tests that need the heap.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#define BUSRANGE_TARGET_TEST 1

namespace testing {

// Non-virtual destructor: a virtual one would emit a deleting destructor that calls operator
// delete, which the no-heap link refuses. Tests live on the stack and are never deleted.
class Test {
 public:
  virtual void SetUp() {}
  virtual void TearDown() {}

 protected:
  Test() = default;
  ~Test() = default;
};

template <typename T>
class TestWithParam : public Test {
 public:
  using ParamType = T;
  static const T& GetParam() { return *param_; }
  static inline const T* param_ = nullptr;  // set by the instantiation before each run
};

namespace internal {

void write(const char* text);  // target_gtest_main.cpp: semihosting
void write_signed(long long v);
void write_unsigned(unsigned long long v);
void write_double(double v);
void fail_location(const char* file, int line);  // counts the failure, prints "file:line: "

// `<< x` after a failed check: numbers and C strings printed, anything else ignored.
struct Sink {
  template <typename T>
  const Sink& operator<<(const T& v) const {
    print(v);
    return *this;
  }
  template <typename T>
  static void print(const T& v) {
    using U = std::decay_t<T>;
    if constexpr (std::is_same_v<U, bool>) {
      write(v ? "true" : "false");
    } else if constexpr (std::is_same_v<U, const char*> || std::is_same_v<U, char*>) {
      write(v != nullptr ? v : "(null)");
    } else if constexpr (std::is_array_v<T> && std::is_same_v<std::remove_cv_t<std::remove_extent_t<T>>, char>) {
      write(v);
    } else if constexpr (std::is_floating_point_v<U>) {
      write_double(static_cast<double>(v));
    } else if constexpr (std::is_enum_v<U>) {
      write_signed(static_cast<long long>(v));
    } else if constexpr (std::is_integral_v<U> && std::is_signed_v<U>) {
      write_signed(v);
    } else if constexpr (std::is_integral_v<U>) {
      write_unsigned(v);
    } else {
      write("?");
    }
  }
};

// Ends a failed check's line (after the `<< x`): the sink's temporary dies at the end of the
// full expression, so its destructor writes the newline.
struct FailLine {
  FailLine(const char* file, int line) { fail_location(file, line); }
  FailLine(const FailLine&) = delete;
  ~FailLine() { write("\n"); }
  const Sink& sink() const { return sink_; }
  Sink sink_;
};

// `return Fatal() = sink;` leaves the test body after a failed ASSERT_* (the type is void).
struct Fatal {
  void operator=(const Sink&) const {}
};

template <typename A, typename B>
void print_pair(const A& a, const B& b) {
  write(" (");
  Sink::print(a);
  write(" vs ");
  Sink::print(b);
  write(") ");
}

// Floating-point comparison within 4 units in the last place, as GoogleTest does.
template <typename F, typename Bits>
bool almost_equal(F a, F b) {
  if (a != a || b != b) return false;  // NaN
  Bits ua = 0, ub = 0;
  std::memcpy(&ua, &a, sizeof a);
  std::memcpy(&ub, &b, sizeof b);
  const Bits sign = Bits{1} << (sizeof(Bits) * 8 - 1);
  ua = (ua & sign) != 0 ? ~ua + 1 : ua | sign;  // sign-magnitude to biased
  ub = (ub & sign) != 0 ? ~ub + 1 : ub | sign;
  return (ua >= ub ? ua - ub : ub - ua) <= 4;
}

// As GoogleTest: in double, NaN never near.
inline bool near(double a, double b, double abs_error) { return a - b <= abs_error && b - a <= abs_error; }

// The registry: fixed size, filled before ecu_main by the static constructors.
using RunFn = void (*)();
struct TestInfo {
  const char* suite;
  const char* name;
  RunFn run;
};
inline constexpr std::size_t kMaxTests = 400;
bool register_test(const char* suite, const char* name, RunFn run);

template <typename T>
void run_test() {
  T t;
  t.SetUp();
  t.TestBody();
  t.TearDown();
}

// TEST_P bodies of a parameterised suite, each run once per value of its instantiation.
template <typename Fixture>
struct ParamTests {
  static inline const char* names[16] = {};
  static inline RunFn runs[16] = {};
  static inline std::size_t count = 0;
  static bool add(const char* name, RunFn run) {
    if (count == 16) return false;
    names[count] = name;
    runs[count++] = run;
    return true;
  }
};

template <typename T, std::size_t N>
struct ValueArray {
  T values[N];
};

// One registered test per (value, TEST_P) pair, as GoogleTest counts them: the pairs are
// registered when the instantiation's static constructor runs, after the TEST_Ps of its file.
template <typename Fixture, typename T, std::size_t N>
struct Instantiation {
  static inline ValueArray<T, N> values{};
  template <std::size_t I, std::size_t K>
  static void run_one() {
    Fixture::param_ = &values.values[I];
    ParamTests<Fixture>::runs[K]();
  }
  template <std::size_t I, std::size_t... K>
  static void add_value(const char* suite, std::index_sequence<K...>) {
    ((K < ParamTests<Fixture>::count ? register_test(suite, ParamTests<Fixture>::names[K], &run_one<I, K>) : true), ...);
  }
  template <std::size_t... I>
  static bool add(const char* suite, const ValueArray<T, N>& v, std::index_sequence<I...>) {
    values = v;
    (add_value<I>(suite, std::make_index_sequence<16>{}), ...);
    return true;
  }
};

template <typename Fixture, typename T, std::size_t N>
bool instantiate(const char* suite, const ValueArray<T, N>& v) {
  return Instantiation<Fixture, T, N>::add(suite, v, std::make_index_sequence<N>{});
}

}  // namespace internal

template <typename T, typename... Rest>
internal::ValueArray<T, 1 + sizeof...(Rest)> Values(T first, Rest... rest) {
  return {{first, static_cast<T>(rest)...}};
}

}  // namespace testing

#define BUSRANGE_GTEST_CLASS(suite, name) suite##_##name##_Test

#define BUSRANGE_GTEST_DEFINE(suite, name, fixture)                                                          \
  class BUSRANGE_GTEST_CLASS(suite, name) final : public fixture {                                           \
   public:                                                                                                   \
    void TestBody();                                                                                         \
  };                                                                                                         \
  [[maybe_unused]] static const bool suite##_##name##_registered =                                           \
      ::testing::internal::register_test(#suite, #name,                                                      \
                                         &::testing::internal::run_test<BUSRANGE_GTEST_CLASS(suite, name)>); \
  void BUSRANGE_GTEST_CLASS(suite, name)::TestBody()

#define TEST(suite, name) BUSRANGE_GTEST_DEFINE(suite, name, ::testing::Test)
#define TEST_F(fixture, name) BUSRANGE_GTEST_DEFINE(fixture, name, fixture)

#define TEST_P(fixture, name)                                                                                  \
  class BUSRANGE_GTEST_CLASS(fixture, name) final : public fixture {                                           \
   public:                                                                                                     \
    void TestBody();                                                                                           \
  };                                                                                                           \
  [[maybe_unused]] static const bool fixture##_##name##_registered = ::testing::internal::ParamTests<fixture>::add( \
      #fixture "." #name, &::testing::internal::run_test<BUSRANGE_GTEST_CLASS(fixture, name)>);                \
  void BUSRANGE_GTEST_CLASS(fixture, name)::TestBody()

#define INSTANTIATE_TEST_SUITE_P(prefix, fixture, values) \
  [[maybe_unused]] static const bool prefix##_##fixture##_instantiated = \
      ::testing::internal::instantiate<fixture>(#prefix "/" #fixture, values)

#define SCOPED_TRACE(message) static_cast<void>(0)

// A check: nothing when it holds; else the location, the expression, the values and `<< x`.
// The switch keeps a caller's `if (...) EXPECT_...; else ...` from binding to our else.
#define BUSRANGE_GTEST_CHECK(ok, what, values, on_fail)                              \
  switch (0)                                                                         \
  case 0:                                                                            \
  default:                                                                           \
    if (ok) {                                                                        \
    } else                                                                           \
      on_fail ::testing::internal::FailLine(__FILE__, __LINE__).sink()               \
          << (::testing::internal::write(what), values, "")

#define BUSRANGE_GTEST_NONFATAL
#define BUSRANGE_GTEST_FATAL return ::testing::internal::Fatal() =

#define BUSRANGE_GTEST_CMP(a, b, op, kind)                                                 \
  BUSRANGE_GTEST_CHECK((a)op(b), #a " " #op " " #b, ::testing::internal::print_pair((a), (b)), kind)
#define BUSRANGE_GTEST_BOOL(c, expected, kind) \
  BUSRANGE_GTEST_CHECK(static_cast<bool>(c) == (expected), #c " is " #expected, static_cast<void>(0), kind)
#define BUSRANGE_GTEST_NEAR(a, b, abs_error, kind)                                                               \
  BUSRANGE_GTEST_CHECK(::testing::internal::near(static_cast<double>(a), static_cast<double>(b),                 \
                                                 static_cast<double>(abs_error)),                                  \
                       "|" #a " - " #b "| <= " #abs_error,                                                         \
                       ::testing::internal::print_pair((a), (b)), kind)
#define BUSRANGE_GTEST_DOUBLE(a, b, kind)                                                                    \
  BUSRANGE_GTEST_CHECK((::testing::internal::almost_equal<double, std::uint64_t>((a), (b))), #a " ~= " #b, \
                       ::testing::internal::print_pair((a), (b)), kind)
#define BUSRANGE_GTEST_FLOAT(a, b, kind)                                                                     \
  BUSRANGE_GTEST_CHECK((::testing::internal::almost_equal<float, std::uint32_t>((a), (b))), #a " ~= " #b, \
                       ::testing::internal::print_pair((a), (b)), kind)
#define BUSRANGE_GTEST_STR(a, b, kind)                                                                \
  BUSRANGE_GTEST_CHECK(std::strcmp((a), (b)) == 0, #a " == " #b, ::testing::internal::print_pair((a), (b)), kind)

#define EXPECT_EQ(a, b) BUSRANGE_GTEST_CMP(a, b, ==, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_NE(a, b) BUSRANGE_GTEST_CMP(a, b, !=, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_LT(a, b) BUSRANGE_GTEST_CMP(a, b, <, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_LE(a, b) BUSRANGE_GTEST_CMP(a, b, <=, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_GT(a, b) BUSRANGE_GTEST_CMP(a, b, >, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_GE(a, b) BUSRANGE_GTEST_CMP(a, b, >=, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_TRUE(c) BUSRANGE_GTEST_BOOL(c, true, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_FALSE(c) BUSRANGE_GTEST_BOOL(c, false, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_NEAR(a, b, e) BUSRANGE_GTEST_NEAR(a, b, e, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_DOUBLE_EQ(a, b) BUSRANGE_GTEST_DOUBLE(a, b, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_FLOAT_EQ(a, b) BUSRANGE_GTEST_FLOAT(a, b, BUSRANGE_GTEST_NONFATAL)
#define EXPECT_STREQ(a, b) BUSRANGE_GTEST_STR(a, b, BUSRANGE_GTEST_NONFATAL)
#define ASSERT_EQ(a, b) BUSRANGE_GTEST_CMP(a, b, ==, BUSRANGE_GTEST_FATAL)
#define ASSERT_NE(a, b) BUSRANGE_GTEST_CMP(a, b, !=, BUSRANGE_GTEST_FATAL)
#define ASSERT_LT(a, b) BUSRANGE_GTEST_CMP(a, b, <, BUSRANGE_GTEST_FATAL)
#define ASSERT_LE(a, b) BUSRANGE_GTEST_CMP(a, b, <=, BUSRANGE_GTEST_FATAL)
#define ASSERT_GT(a, b) BUSRANGE_GTEST_CMP(a, b, >, BUSRANGE_GTEST_FATAL)
#define ASSERT_GE(a, b) BUSRANGE_GTEST_CMP(a, b, >=, BUSRANGE_GTEST_FATAL)
#define ASSERT_TRUE(c) BUSRANGE_GTEST_BOOL(c, true, BUSRANGE_GTEST_FATAL)
#define ASSERT_FALSE(c) BUSRANGE_GTEST_BOOL(c, false, BUSRANGE_GTEST_FATAL)
#define ASSERT_NEAR(a, b, e) BUSRANGE_GTEST_NEAR(a, b, e, BUSRANGE_GTEST_FATAL)
#define ASSERT_DOUBLE_EQ(a, b) BUSRANGE_GTEST_DOUBLE(a, b, BUSRANGE_GTEST_FATAL)
#define ASSERT_FLOAT_EQ(a, b) BUSRANGE_GTEST_FLOAT(a, b, BUSRANGE_GTEST_FATAL)
#define ASSERT_STREQ(a, b) BUSRANGE_GTEST_STR(a, b, BUSRANGE_GTEST_FATAL)
