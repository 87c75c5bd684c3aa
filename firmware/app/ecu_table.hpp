// The ECU's estimator from the generated table (generated/config/ecu_config.hpp), built at
// compile time: a constexpr object that EcuApp copies into place. The compiler converts every
// double of the vehicle file and the configuration into the scalar, so no double arithmetic
// (soft-float helpers on the single-precision M4F) runs at power-up; the values are the ones the
// same conversions give at run time on the host (IEEE, round to nearest, no contraction).
#pragma once

#include <cstdint>

#include "config/ecu_config.hpp"
#include "firmware/app/ecu_app.hpp"

namespace busrange::app {

// `network`: the regen block's (PIML); it must be a constant of static storage. None: PBM.
constexpr AppEstimator table_estimator(model::RegenNetworkRef<Scalar> network = {}) {
  return AppEstimator(generated::kEcuVehicle, dbc_estimator_config(generated::kEcuConfig),
                      model::RegenBlock<Scalar>(generated::kEcuVehicle, network));
}

// Est_Version's ParamHash of the table: loaded_hash() as the run-time constructor computes it.
inline constexpr std::uint32_t kTableParamHash =
    estimator::loaded_hash(generated::kEcuVehicle, dbc_estimator_config(generated::kEcuConfig));

}  // namespace busrange::app
