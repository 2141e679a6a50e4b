// The compile-time-sized cores of the bare-metal test, instantiated once.
#include "firmware_solvers.hpp"

template class lbmpc::detail::IpmCore<float, 10, 3, lbmpc::detail::Capacity<5, 20, 6, 36>>;
template class lbmpc::detail::IpmCore<float, 10, 3, lbmpc::detail::Capacity<15, 20, 6, 36>>;
template class lbmpc::detail::IpmCore<float, 10, 3, lbmpc::detail::Capacity<30, 20, 6, 36>>;
