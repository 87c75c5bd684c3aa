// Explicit instantiations: every line of the model compiles for both scalar types on
// the host and on the ECU.
#include "firmware/model/bus_model.hpp"

namespace busrange::model {
template class BusModel<double>;
template class BusModel<float>;
}  // namespace busrange::model

namespace busrange::numerics {
template struct Table1D<float, 32>;  // numerics/lookup_table.hpp
}  // namespace busrange::numerics
