// EstimatorUnits: the estimator's unit of each kind of quantity (its SI value), per scalar.
//
// Floating point (double, float): SI throughout, every factor 1, so those builds compute
// exactly what they always did.
//
// Fixed point (Q14.18, +-8,192): no one unit set holds both a tick and a day. The tick's
// quantities are in the model's units (model/fixed_units.hpp: daV, hA, kW, 0.1 Ohm, and
// power x seconds = kJ); the trip's sums and the range in a second set, coherent with time
// in binary kiloseconds (kKilo = 1,024: a whole metre or second is exact):
//   energy 1.024 MJ (a 450 kWh pack is 1,582)  distance 1,024 m (8,388 km)  trip time 1,024 s (97 days)
//   power kW (the model's)                     speed m/s                    consumption kJ/m
//   charge hA x 1,024 s (102,400 A s: a 1,100 Ah pack is 38.7)
// so that the range's formulas (E = P t, range = E / rate, E = capacity x the OCV's integral
// in daV) hold unchanged in either set. Each quantity's range and resolution:
// docs/numerics.md, "The estimator in fixed point".
#pragma once

#include <type_traits>

#include "firmware/estimator/signals.hpp"
#include "firmware/model/fixed_units.hpp"
#include "firmware/numerics/divisor.hpp"
#include "firmware/numerics/fixed_coulomb_counter.hpp"
#include "firmware/numerics/scalar.hpp"
#include "firmware/vehicle/vehicle_params.hpp"

namespace busrange::estimator {

template <typename T, typename Enable = void>
struct EstimatorUnits {
  // The tick's (the model's inputs and outputs).
  static constexpr double kVoltage_V = 1.0;
  static constexpr double kCurrent_A = 1.0;
  static constexpr double kPower_W = 1.0;
  static constexpr double kResistance_ohm = 1.0;
  static constexpr double kTickEnergy_J = 1.0;  // power x dt
  // The trip's.
  static constexpr double kEnergy_J = 1.0;
  static constexpr double kDistance_m = 1.0;
  static constexpr double kTime_s = 1.0;
  static constexpr double kCharge_As = 1.0;
  static constexpr double kConsumption_J_m = 1.0;  // kEnergy_J / kDistance_m
  // An age (since a sample, a rest began) is held here, to stay finite.
  static constexpr double kMaxAge_s = 1.0e6;
  // A SoC error is squared as sigma x this: fixed point squares it in percent (0.2 % is
  // 0.04 pp^2, 10,486 raw; as a fraction 4e-6 would be one raw step).
  static constexpr double kSigmaScale = 1.0;
  static constexpr double kMaxVariance = 1.0;  // of a relative quantity (SoH), x kSigmaScale^2
  static constexpr double kHuge = 1.0e9;      // beyond any value it is compared with
};

template <typename T>
struct EstimatorUnits<T, std::enable_if_t<!std::is_floating_point_v<T>>> {
  // A binary kilo: whole metres and seconds are exact in Q14.18 (1 m is 256 raw), so the route
  // look-ahead's 20 m steps add up as the float's do and its passes end on the same ticks.
  static constexpr double kKilo = 1024.0;
  static constexpr double kVoltage_V = 10.0;
  static constexpr double kCurrent_A = 100.0;
  static constexpr double kPower_W = 1e3;
  static constexpr double kResistance_ohm = 0.1;
  static constexpr double kTickEnergy_J = 1e3;
  static constexpr double kEnergy_J = 1.024e6;   // kKilo x kW
  static constexpr double kDistance_m = kKilo;
  static constexpr double kTime_s = kKilo;
  static constexpr double kCharge_As = 1.024e5;  // kKilo x hA
  static constexpr double kConsumption_J_m = 1e3;
  static constexpr double kMaxAge_s = 8000.0;  // 2.2 h: above every time setting (fits_fixed_point)
  static constexpr double kSigmaScale = 100.0;
  static constexpr double kMaxVariance = 8100.0;  // a 90 % sigma
  static constexpr double kHuge = 8000.0;
};

// The estimator takes the vehicle in SI; its bus model runs on it in T's tick units. A float's is
// `si` itself (a reference: no copy of the vehicle on the stack of an ECU that builds its
// estimator at run time); Fixed's a converted copy.
template <typename T>
constexpr decltype(auto) model_params(const VehicleParams& si) {
  if constexpr (std::is_floating_point_v<T>) {
    return (si);
  } else {
    return model::in_fixed_units(si);
  }
}

static_assert(EstimatorUnits<model::ModelFixed>::kVoltage_V == model::FixedUnits::kVoltage_V &&
                  EstimatorUnits<model::ModelFixed>::kCurrent_A == model::FixedUnits::kCurrent_A &&
                  EstimatorUnits<model::ModelFixed>::kPower_W == model::FixedUnits::kPower_W,
              "the estimator's tick units are the model's");
static_assert(static_cast<double>(SignalMonitor<model::ModelFixed>::kMaxAge_s) == EstimatorUnits<model::ModelFixed>::kMaxAge_s &&
                  static_cast<double>(SignalMonitor<float>::kMaxAge_s) == EstimatorUnits<float>::kMaxAge_s,
              "a signal's age is held where every other age is");
static_assert(numerics::CoulombCounter<model::ModelFixed>::kCurrentUnit_A == EstimatorUnits<model::ModelFixed>::kCurrent_A &&
                  numerics::CoulombCounter<model::ModelFixed>::kCapacityUnit_As == EstimatorUnits<model::ModelFixed>::kCharge_As,
              "the fixed Coulomb counter counts in the estimator's units");

// An SI value (a setting, a literal) in T's unit of its kind: in_units<T>(100.0, U::kDistance_m).
// For a float exactly from_double(v): the unit is 1.
template <typename T>
constexpr T in_units(double si, double unit) {
  return numerics::from_double<T>(si / unit);
}
// The same, at least the smallest positive value: a floor under a divisor (1 J of energy is
// below Fixed's 3.9 J step of 1.024 MJ, and would be 0).
template <typename T>
constexpr T in_units_positive(double si, double unit) {
  const T v = in_units<T>(si, unit);
  if constexpr (std::is_floating_point_v<T>) {
    return v;
  } else {
    return v.raw() > 0 ? v : T::from_raw(1);
  }
}
// A bound of the SI code for a float (T(1e7f)); for Fixed the same, held at kHuge.
template <typename T>
constexpr T capped(float si) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(si);
  } else {
    constexpr double kHuge = EstimatorUnits<T>::kHuge;
    const double v = static_cast<double>(si);
    return numerics::from_double<T>(v > kHuge ? kHuge : (v < -kHuge ? -kHuge : v));
  }
}

// The SI value of one unit of each input signal (EstimatorInputs): the tick's units; the
// distance to go in the trip's (1,024 m for Fixed).
template <typename T>
constexpr double signal_unit(Signal s) {
  using U = EstimatorUnits<T>;
  switch (s) {
    case Signal::kBatteryCurrent:
    case Signal::kMotorInverterCurrent:
    case Signal::kAuxInverterCurrent: return U::kCurrent_A;
    case Signal::kBatteryVoltage:
    case Signal::kPackVoltage: return U::kVoltage_V;
    case Signal::kRouteDistanceToGo: return U::kDistance_m;
    case Signal::kVehicleSpeed:
    case Signal::kBatteryTemperature:
    case Signal::kCount: break;
  }
  return 1.0;
}

// A float constant of the SI code (T(1e-3f)) for a float; for Fixed the same SI value in the
// unit: the float builds keep their literals bit for bit.
template <typename T>
constexpr T literal(float si, double unit) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(si);
  } else {
    return numerics::from_double<T>(static_cast<double>(si) / unit);
  }
}

}  // namespace busrange::estimator
