#pragma once
// The solvers measured by embedded_cost.cpp: capacity N <= 60, the quadrotor's rows. Their cores
// are compiled in their own files (embedded_cost_double.cpp, _float.cpp), so solve() is a real
// function that callgrind can count, as it would be in an application.
#include "lbmpc/embedded/fixed_ipm_solver.hpp"

namespace lbmpc::bench {
inline constexpr int kMaxHorizon = 60;
using Capacity = detail::Capacity<kMaxHorizon, 20, 6, 36>;
using FixedDouble = embedded::FixedIpmSolver<double, 10, 3, kMaxHorizon, 20, 6, 36>;
using FixedFloat = embedded::FixedIpmSolver<float, 10, 3, kMaxHorizon, 20, 6, 36>;
}  // namespace lbmpc::bench

extern template class lbmpc::detail::IpmCore<double, 10, 3, lbmpc::bench::Capacity>;
extern template class lbmpc::detail::IpmCore<float, 10, 3, lbmpc::bench::Capacity>;
