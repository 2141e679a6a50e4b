#pragma once
// The solvers measured by embedded_cost.cpp: capacity N <= 60, the quadrotor's rows; the
// interior point alone and the automatic solver. Their cores
// are compiled in their own files (embedded_cost_double.cpp, _float.cpp), so solve() is a real
// function that callgrind can count, as it would be in an application.
#include "lbmpc/embedded/fixed_auto_solver.hpp"
#include "lbmpc/embedded/fixed_ipm_solver.hpp"

namespace lbmpc::bench {
inline constexpr int kMaxHorizon = 60;
using Capacity = detail::Capacity<kMaxHorizon, 20, 6, 36>;
using FixedDouble = embedded::FixedIpmSolver<double, 10, 3, kMaxHorizon, 20, 6, 36>;
using FixedFloat = embedded::FixedIpmSolver<float, 10, 3, kMaxHorizon, 20, 6, 36>;
// The automatic solvers up to N = 30: their default working set, (N + 1) 3 rows, has a
// (N + 1) 3 square factor, which Eigen refuses inside an object above 128 KB (N = 60 in float).
inline constexpr int kMaxAutoHorizon = 30;
using AutoCapacity = detail::Capacity<kMaxAutoHorizon, 20, 6, 36>;
using FixedAutoDouble = embedded::FixedAutoSolver<double, 10, 3, kMaxAutoHorizon, 20, 6, 36>;
using FixedAutoFloat = embedded::FixedAutoSolver<float, 10, 3, kMaxAutoHorizon, 20, 6, 36>;
inline constexpr int kMaxWorkingSet = (kMaxAutoHorizon + 1) * 3;
}  // namespace lbmpc::bench

extern template class lbmpc::detail::IpmCore<double, 10, 3, lbmpc::bench::Capacity>;
extern template class lbmpc::detail::IpmCore<float, 10, 3, lbmpc::bench::Capacity>;
extern template class lbmpc::detail::LqActiveSet<double, 10, 3, lbmpc::bench::AutoCapacity, lbmpc::bench::kMaxWorkingSet>;
extern template class lbmpc::detail::LqActiveSet<float, 10, 3, lbmpc::bench::AutoCapacity, lbmpc::bench::kMaxWorkingSet>;
