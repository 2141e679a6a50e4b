// The double cores measured by embedded_cost.cpp.
#include "embedded_cost_solvers.hpp"

template class lbmpc::detail::IpmCore<double, 10, 3, lbmpc::bench::Capacity>;
template class lbmpc::detail::LqActiveSet<double, 10, 3, lbmpc::bench::AutoCapacity, lbmpc::bench::kMaxWorkingSet>;
