// The double cores of the compile-time-sized test solvers (fixed_solvers.hpp).
#include "fixed_solvers.hpp"

template class lbmpc::detail::IpmCore<double, 10, 3, lbmpc::test::Capacity>;
template class lbmpc::detail::LqActiveSet<double, 10, 3, lbmpc::test::Capacity, 93>;
template class lbmpc::detail::LqActiveSet<double, 10, 3, lbmpc::test::Capacity, 93, true>;
template class lbmpc::detail::IpmCore<double, 10, 3, lbmpc::test::SoftCapacity>;
template class lbmpc::detail::LqActiveSet<double, 10, 3, lbmpc::test::SoftCapacity, 128>;
