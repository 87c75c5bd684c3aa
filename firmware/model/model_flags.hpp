// Flags the model raises when it had to limit something. One bit each; a step's
// flags are OR-ed into ModelOutputs::flags.
#pragma once

#include <cstdint>

namespace busrange::model {

enum ModelFlag : std::uint16_t {
  kTorqueLimited = 1u << 0,        // the request exceeded the torque/power envelope
  kOverSpeed = 1u << 1,            // motor above its maximum speed: no torque
  kDischargeLimited = 1u << 2,     // battery power clamped to its discharge limit
  kChargeLimited = 1u << 3,        // regen clamped to the battery's charge limit
  kVoltageLimited = 1u << 4,       // the limit came from min/max pack voltage
  kDiscriminantLimited = 1u << 5,  // eq. 14 had no real solution: P > V_OC^2 / 4 R0
  kFrictionBraking = 1u << 6,      // part of the braking went to the friction brakes
  kSocClampedLow = 1u << 7,        // SoC hit 0
  kSocClampedHigh = 1u << 8,       // SoC hit 1
  kInputInvalid = 1u << 9,         // a NaN or out-of-domain input was replaced
};

}  // namespace busrange::model
