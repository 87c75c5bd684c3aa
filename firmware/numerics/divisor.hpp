// Divisor: x / d for a d set once or seldom, taken every tick.
#pragma once

#include <type_traits>

#include "firmware/numerics/fixed.hpp"

namespace busrange::numerics {

// x / d for a d that is set once or seldom (kJ in a kWh, a parameter, a learnt capacity) and
// divides every tick: a float divides, as the SI code always did (bit for bit); Fixed
// multiplies by d's reciprocal, found when d is set (within one raw step of the quotient, and
// no division a tick: one costs a hundred instructions on the M3).
template <typename T, typename Enable = void>
class Divisor {
 public:
  explicit constexpr Divisor(T d) : d_(d) {}
  constexpr T operator()(T x) const { return x / d_; }

 private:
  T d_;
};
template <typename T>
class Divisor<T, std::enable_if_t<!std::is_floating_point_v<T>>> {
 public:
  explicit constexpr Divisor(T d) : r_(Reciprocal<T::kFractionBits>::of(d)) {}
  constexpr T operator()(T x) const { return r_.times(x); }

 private:
  Reciprocal<T::kFractionBits> r_;
};

}  // namespace busrange::numerics
