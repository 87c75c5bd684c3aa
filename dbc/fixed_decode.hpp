// A received signal straight into a fixed-point unit, in integers only (issue 13: the M3 has no
// FPU, and the generated decode() goes through float).
//
// The generated unpack() gives a message's raw values. FixedSignal<Meta, F> (Meta: a signal's
// metadata struct, M::Meta::<Signal>) checks a raw value as the generated from_raw() does (the
// J1939 not-available and error values, the DBC's raw range) and rescales it into Fixed<F> of a
// chosen unit with one numerics::AffineRescale built at compile time from the DBC's exact factor
// and offset:
//
//   raw_fixed = round((raw * factor + offset) / unit * 2^F)      (one rounding, to nearest)
//
// `unit`: the SI value of one unit of the Fixed value in the signal's own unit (100 for
// hectoamperes from a signal in A: model/fixed_units.hpp). A value beyond the Fixed range
// saturates and counts in numerics::fixed_saturations().
//
// FixedOutput<Meta, F> is the way back, for a signal sent: a Fixed<F> value in `unit` into the
// raw value, raw = round((value * unit - offset) / factor), held in the DBC's raw range (the
// nearest value the frame can hold, as the generated to_raw() saturates).
#pragma once

#include <cstdint>

#include "dbc/runtime.hpp"
#include "firmware/numerics/fixed.hpp"
#include "firmware/numerics/rescale.hpp"

namespace busrange::dbc {

template <typename Meta, int F>
class FixedSignal {
  static_assert(Meta::kValueType == ValueType::kInteger, "an IEEE float signal has no integer scaling");
  static_assert(Meta::kBitSize <= 36, "a raw value of at most 36 bits (the rescale's product bound)");

 public:
  using Value = numerics::Fixed<F>;
  using RawType = typename Meta::RawType;

  explicit constexpr FixedSignal(double unit)
      : rescale_(Meta::kFactorExact / unit * static_cast<double>(Value::kOne),
                 Meta::kOffsetExact / unit * static_cast<double>(Value::kOne), Meta::kBitSize + 1) {}

  // The factor and offset are representable in this unit (check once, at compile time).
  constexpr bool valid() const { return rescale_.valid(); }

  // The raw value's validity, as the generated from_raw() gives it.
  static constexpr Validity validity(RawType raw) {
    if constexpr (Meta::kHasNotAvailable) {
      if (raw >= Meta::kNotAvailable) return Validity::kNotAvailable;
    }
    if constexpr (Meta::kHasError) {
      if (raw >= Meta::kError) return Validity::kError;
    }
    if (raw < Meta::kRawMin || raw > Meta::kRawMax) return Validity::kOutOfRange;
    return Validity::kValid;
  }

  // The value in the unit, whatever the validity (a caller uses it only when kValid).
  __attribute__((always_inline)) constexpr Value value(RawType raw) const {
    return Value::from_raw(numerics::fixed_detail::saturate(rescale_.inlined(static_cast<std::int64_t>(raw))));
  }

 private:
  numerics::AffineRescale rescale_;
};

template <typename Meta, int F>
class FixedOutput {
  static_assert(Meta::kValueType == ValueType::kInteger, "an IEEE float signal has no integer scaling");

 public:
  using Value = numerics::Fixed<F>;
  using RawType = typename Meta::RawType;

  explicit constexpr FixedOutput(double unit)
      : rescale_(unit / Meta::kFactorExact / static_cast<double>(Value::kOne), -Meta::kOffsetExact / Meta::kFactorExact,
                 32) {}

  constexpr bool valid() const { return rescale_.valid(); }

  constexpr RawType raw(Value v) const {
    const std::int64_t r = rescale_(static_cast<std::int64_t>(v.raw()));
    const auto lo = static_cast<std::int64_t>(Meta::kRawMin);
    const auto hi = static_cast<std::int64_t>(Meta::kRawMax);
    return static_cast<RawType>(r < lo ? lo : (r > hi ? hi : r));
  }

 private:
  numerics::AffineRescale rescale_;
};

}  // namespace busrange::dbc
