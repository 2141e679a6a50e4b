#pragma once
/// \file quadrotor.hpp
/// The built-in quadrotor instance of the paper (the data of quad_N5.bin, compiled into the
/// library) and the reference data of its scenarios (docs/scenarios.md).
#include "lbmpc/problem.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::quadrotor {

inline constexpr int kStates = 10;       ///< n
inline constexpr int kInputs = 3;        ///< m
inline constexpr double kPeriod = 0.025; ///< sampling period dT, seconds

/// The paper's instance for horizon N >= 1: stage blocks of quad_N5.bin repeated, terminal set
/// unchanged (j = 1).
Problem problem(int N);
/// Sets L, M, t of `step` to the constant oracle of lbmpc-qp.md, scaled by `factor` (1: constant).
void set_constant_oracle(StepData& step, double factor = 1.0);
/// The hover state at altitude `z` (north-east-down: z = -2 is 2 m above ground).
Eigen::VectorXd hover_state(double z);

}  // namespace lbmpc::quadrotor
