// The double core of the compile-time-sized test solver (fixed_solvers.hpp).
#include "fixed_solvers.hpp"

template class lbmpc::detail::IpmCore<double, 10, 3, lbmpc::test::Capacity>;
