// The virtual bus's random numbers: PCG32 (O'Neill 2014, XSH-RR 64/32) and variates
// built from it with + - * / only, so a seed gives the same stream with any compiler,
// standard library and libm (std::normal_distribution and friends are not portable).
#pragma once

#include <cstdint>

namespace busrange::sim {

class Pcg32 {
 public:
  explicit Pcg32(std::uint64_t seed, std::uint64_t stream = 0x14057b7ef767814fULL) {
    inc_ = (stream << 1u) | 1u;
    state_ = 0;
    next();
    state_ += seed;
    next();
  }

  std::uint32_t next() {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }

  // Uniform in [0, 1): 32 random bits over 2^32 (exact in double).
  double uniform() { return next() * (1.0 / 4294967296.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool chance(double p) { return uniform() < p; }

  // Standard normal by Irwin-Hall: the sum of 12 uniforms minus 6 has mean 0 and
  // variance 1 exactly; its tails end at +-6 (a sensor's noise never needs more).
  double normal() {
    double sum = 0;
    for (int i = 0; i < 12; ++i) sum += uniform();
    return sum - 6.0;
  }
  double normal(double mean, double std) { return mean + std * normal(); }

  // Count of n trials with probability p each (boarding passengers, a Poisson-like
  // count with mean n p without exp()).
  int binomial(int n, double p) {
    int k = 0;
    for (int i = 0; i < n; ++i) k += chance(p) ? 1 : 0;
    return k;
  }

 private:
  std::uint64_t state_;
  std::uint64_t inc_;
};

}  // namespace busrange::sim
