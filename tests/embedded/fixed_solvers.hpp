#pragma once
// The compile-time-sized solvers of the core tests. Their cores are instantiated once each in
// fixed_double.cpp and fixed_float.cpp (separate files build in parallel), as an application
// would instantiate its own sizes; `extern template` keeps other files from instantiating them.
#include "lbmpc/embedded/fixed_auto_solver.hpp"
#include "lbmpc/embedded/fixed_ipm_solver.hpp"

namespace lbmpc::test {
// The quadrotor (n = 10, m = 3) up to N = 30, with its 20 + 6 rows per stage and 36 terminal rows.
using Capacity = detail::Capacity<30, 20, 6, 36>;
using FixedDouble = embedded::FixedIpmSolver<double, 10, 3, 30, 20, 6, 36>;
using FixedFloat = embedded::FixedIpmSolver<float, 10, 3, 30, 20, 6, 36>;
// The automatic solvers of the same capacities; their working set holds (30 + 1) 3 = 93 rows.
using FixedAutoDouble = embedded::FixedAutoSolver<double, 10, 3, 30, 20, 6, 36>;
using FixedAutoFloat = embedded::FixedAutoSolver<float, 10, 3, 30, 20, 6, 36>;
// Without the interior point (HandOver::None): the Riccati paths with their own copy of the problem.
using FixedAutoLeanDouble = embedded::FixedAutoSolver<double, 10, 3, 30, 20, 6, 36, 93, 0, embedded::HandOver::None>;
// With soft rows (docs/problem.md): the soft quadrotor up to N = 30 has 30 x 20 state rows and 30
// terminal rows on the state soft (636 leaves room for the 6 on theta); a working set of 128 rows.
using SoftCapacity = detail::Capacity<30, 20, 6, 36, 636>;
using FixedAutoSoftDouble = embedded::FixedAutoSolver<double, 10, 3, 30, 20, 6, 36, 128, 636>;
using FixedAutoSoftFloat = embedded::FixedAutoSolver<float, 10, 3, 30, 20, 6, 36, 128, 636>;
}  // namespace lbmpc::test

extern template class lbmpc::detail::IpmCore<double, 10, 3, lbmpc::test::Capacity>;
extern template class lbmpc::detail::IpmCore<float, 10, 3, lbmpc::test::Capacity>;
extern template class lbmpc::detail::LqActiveSet<double, 10, 3, lbmpc::test::Capacity, 93>;
extern template class lbmpc::detail::LqActiveSet<float, 10, 3, lbmpc::test::Capacity, 93>;
extern template class lbmpc::detail::LqActiveSet<double, 10, 3, lbmpc::test::Capacity, 93, true>;
extern template class lbmpc::detail::IpmCore<double, 10, 3, lbmpc::test::SoftCapacity>;
extern template class lbmpc::detail::IpmCore<float, 10, 3, lbmpc::test::SoftCapacity>;
extern template class lbmpc::detail::LqActiveSet<double, 10, 3, lbmpc::test::SoftCapacity, 128>;
extern template class lbmpc::detail::LqActiveSet<float, 10, 3, lbmpc::test::SoftCapacity, 128>;
