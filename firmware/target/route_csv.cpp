#include "firmware/target/route_csv.hpp"

namespace busrange::target {
namespace {

constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
constexpr int kMaxDigits = 15;
constexpr int kMaxPow10 = 22;

bool is_digit(char c) { return c >= '0' && c <= '9'; }
// istream >> double skips the white space of isspace (blanks, tabs, '\r', '\v', '\f').
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f' || c == '\n'; }

}  // namespace

bool parse_decimal(const char*& p, const char* end, double& value) {
  while (p < end && is_space(*p)) ++p;
  const char* q = p;
  bool negative = false;
  if (q < end && (*q == '+' || *q == '-')) negative = *q++ == '-';
  std::uint64_t mantissa = 0;
  int digits = 0;          // significant digits in mantissa
  int zeros = 0;           // zeros after the last nonzero digit, not yet in mantissa
  int exponent = 0;        // value = mantissa * 10^exponent
  bool any = false;
  bool fraction = false;
  for (; q < end; ++q) {
    if (*q == '.' && !fraction) {
      fraction = true;
      continue;
    }
    if (!is_digit(*q)) break;
    any = true;
    if (fraction) --exponent;
    if (*q == '0') {
      if (digits > 0) ++zeros;
      continue;
    }
    // A nonzero digit: the pending zeros go in first.
    digits += zeros + 1;
    if (digits > kMaxDigits) return false;
    for (; zeros > 0; --zeros) mantissa *= 10u;
    mantissa = mantissa * 10u + static_cast<std::uint64_t>(*q - '0');
  }
  if (!any) return false;
  exponent += zeros;  // trailing zeros: a power of ten
  if (q < end && (*q == 'e' || *q == 'E')) {
    const char* e = q + 1;
    bool e_negative = false;
    if (e < end && (*e == '+' || *e == '-')) e_negative = *e++ == '-';
    if (e < end && is_digit(*e)) {
      int x = 0;
      for (; e < end && is_digit(*e); ++e) {
        if (x > 1000) return false;
        x = x * 10 + (*e - '0');
      }
      exponent += e_negative ? -x : x;
      q = e;
    }
  }
  double v = static_cast<double>(mantissa);  // exact: below 10^15 < 2^53
  if (mantissa != 0u) {
    if (exponent > kMaxPow10 || exponent < -kMaxPow10) return false;
    v = exponent >= 0 ? v * kPow10[exponent] : v / kPow10[-exponent];
  }
  value = negative ? -v : v;
  p = q;
  return true;
}

Status add_route_line(const char* line, std::size_t length, std::uint32_t line_number, RouteLoad& load,
                      estimator::RouteSample<float>& sample, bool& is_point) {
  is_point = false;
  if (length == 0 || line[0] == '#') return Status::kOk;
  const char* p = line;
  const char* const end = line + length;
  estimator::RoutePoint point{};
  // ss >> distance >> c1 >> speed >> c2 >> grade: '>> char' skips blanks too.
  const auto comma = [&p, end]() {
    while (p < end && is_space(*p)) ++p;
    if (p == end || *p != ',') return false;
    ++p;
    return true;
  };
  if (!(parse_decimal(p, end, point.distance_m) && comma() && parse_decimal(p, end, point.speed_m_s) && comma() &&
        parse_decimal(p, end, point.grade))) {
    return line_number == 1 ? Status::kOk : Status::kParseError;  // a header line
  }
  // RouteProfile::add's checks and order of results.
  if (load.points == estimator::kRouteCapacity) return Status::kFull;
  if (!(point.speed_m_s >= 0.0 && point.speed_m_s < 100.0) || !(point.grade > -1.0 && point.grade < 1.0) ||
      !(point.distance_m >= 0.0 && point.distance_m < 1.0e7) || (load.points > 0 && !(point.distance_m > load.last_m))) {
    return Status::kInvalidArgument;
  }
  if (load.points == 0) load.first_m = point.distance_m;
  load.last_m = point.distance_m;
  ++load.points;
  // estimator::to_samples's conversion: the same float as busrange-ecu's.
  sample = {static_cast<float>(point.distance_m - load.first_m), static_cast<float>(point.speed_m_s),
            static_cast<float>(point.grade)};
  is_point = true;
  return Status::kOk;
}

}  // namespace busrange::target
