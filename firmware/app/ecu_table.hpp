// The ECU's estimator from the generated table (generated/config/ecu_config.hpp), built at
// compile time: a constexpr object that EcuApp copies into place. The compiler converts every
// double of the vehicle file and the configuration into the scalar, so no double arithmetic
// (soft-float helpers on the single-precision M4F) runs at power-up; the values are the ones the
// same conversions give at run time on the host (IEEE, round to nearest, no contraction).
#pragma once

#include <cstdint>

#include "config/ecu_config.hpp"
#include "firmware/app/ecu_app.hpp"
#include "firmware/model/fixed_regen.hpp"

namespace busrange::app {

// `network`: the regen block's (PIML); it must be a constant of static storage. None: PBM.
// S: the app's scalar (float; FixedScalar, whose settings are also converted into its units).
template <typename S = Scalar>
constexpr AppEstimatorT<S> table_estimator(model::RegenNetworkRef<S> network = {}) {
  return AppEstimatorT<S>(generated::kEcuVehicle, dbc_estimator_config(generated::kEcuConfig),
                          model::RegenBlock<S>(estimator::model_params<S>(generated::kEcuVehicle), network));
}
// The fixed estimator with the bundled network's integer kernel (PIML, model/fixed_regen.hpp).
constexpr FixedAppEstimator fixed_piml_table_estimator() {
  return FixedAppEstimator(generated::kEcuVehicle, dbc_estimator_config(generated::kEcuConfig),
                           model::fixed_piml_regen(model::in_fixed_units(generated::kEcuVehicle)));
}

// Est_Version's ParamHash of the table: loaded_hash() as the run-time constructor computes it.
inline constexpr std::uint32_t kTableParamHash =
    estimator::loaded_hash(generated::kEcuVehicle, dbc_estimator_config(generated::kEcuConfig));

}  // namespace busrange::app
