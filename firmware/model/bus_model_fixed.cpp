// The explicit instantiations in fixed point: every line of the model and its blocks compiles
// for Q14.18 with the core's warnings, on the host and on the ECU (fixed_units.hpp), also the
// members the model step does not call (the battery's OCV inverse for the rest correction).
#include "firmware/model/fixed_units.hpp"

#include "firmware/numerics/fixed_coulomb_counter.hpp"
#include "firmware/numerics/lookup_table.hpp"

namespace busrange::model {
template class BusModel<ModelFixed>;
template class Battery<ModelFixed>;
template class Driveline<ModelFixed>;
template class ElectricMachine<ModelFixed>;
template class RoadLoad<ModelFixed>;
template class RegenEfficiencyTable<ModelFixed>;
template class RegenBlock<ModelFixed>;
}  // namespace busrange::model

namespace busrange::numerics {
template struct Table1D<model::ModelFixed, kOcvTableCapacity>;
template class FixedCoulombCounter<model::ModelFixed::kFractionBits>;
}  // namespace busrange::numerics
