// The explicit instantiation in fixed point: every line of the model compiles for Q16.16
// with the core's warnings, on the host and on the ECU (fixed_units.hpp).
#include "firmware/model/fixed_units.hpp"

#include "firmware/numerics/fixed_coulomb_counter.hpp"

namespace busrange::model {
template class BusModel<ModelFixed>;
}  // namespace busrange::model

namespace busrange::numerics {
template class FixedCoulombCounter<18>;
}  // namespace busrange::numerics
