// The float cores measured by embedded_cost.cpp.
#include "embedded_cost_solvers.hpp"

template class lbmpc::detail::IpmCore<float, 10, 3, lbmpc::bench::Capacity>;
template class lbmpc::detail::LqActiveSet<float, 10, 3, lbmpc::bench::AutoCapacity, lbmpc::bench::kMaxWorkingSet>;
