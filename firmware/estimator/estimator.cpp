// Explicit instantiations: the estimator compiles for both scalars on host and ECU.
#include "firmware/estimator/estimator.hpp"

namespace busrange::estimator {
template class Estimator<double>;
template class Estimator<float>;
}  // namespace busrange::estimator
