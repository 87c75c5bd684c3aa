// numerics/scalar.hpp: from_count, the int64 -> float conversion without the soft helper.
#include "firmware/numerics/scalar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace busrange::numerics {
namespace {

// Within one float ulp of the exact value (computed in long double, which holds 64 bits),
// correctly rounded below 2^32 (one conversion), and double's conversion unchanged.
TEST(FromCount, FloatWithinOneUlpOfTheExactValue) {
  const std::int64_t edges[] = {0, 1, -1, 4294967295LL, 4294967296LL, -4294967296LL, -4294967297LL,
                                (1LL << 41) + 12345, 3000000000000LL, -3000000000001LL, (1LL << 24) + 1,
                                9000000000000000000LL, -9000000000000000000LL};
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> any(-(1LL << 50), 1LL << 50);
  std::uniform_int_distribution<std::int64_t> small(-(1LL << 33), 1LL << 33);
  std::vector<std::int64_t> values(std::begin(edges), std::end(edges));
  for (int i = 0; i < 100000; ++i) values.push_back(i % 2 ? any(rng) : small(rng));
  for (const std::int64_t v : values) {
    const float got = from_count<float>(v);
    const long double exact = static_cast<long double>(v);
    const float nearest = static_cast<float>(v);
    const long double ulp = std::nextafter(std::fabs(nearest), INFINITY) - std::fabs(nearest);
    ASSERT_LE(std::fabs(static_cast<long double>(got) - exact), ulp) << v;
    if (v > -(1LL << 32) && v < (1LL << 32)) ASSERT_EQ(got, nearest) << v;  // one conversion
    ASSERT_EQ(from_count<double>(v), static_cast<double>(v));
  }
}

}  // namespace
}  // namespace busrange::numerics
