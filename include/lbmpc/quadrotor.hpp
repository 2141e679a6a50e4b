#pragma once
/// \file quadrotor.hpp
/// The built-in quadrotor instance of the paper (the data of quad_N5.bin, compiled into the
/// library) and the reference data of its scenarios (docs/scenarios.md).
#include <random>

#include "lbmpc/learning/oracle.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::quadrotor {

inline constexpr int kStates = 10;       ///< n
inline constexpr int kInputs = 3;        ///< m
inline constexpr double kPeriod = 0.025; ///< sampling period dT, seconds

/// The paper's instance for horizon N >= 1: stage blocks of quad_N5.bin repeated, terminal set
/// unchanged (j = 1).
Problem problem(int N);
/// L1 weight of the soft variant's rows (soft_problem): about ten times the 90th percentile (1042)
/// of the largest multiplier of a state or terminal row over the sampled hard QPs at N = 5 where
/// one binds (design::suggest_soft_weight with its defaults: 2000 samples, seed 1; docs/problem.md,
/// "Soft constraints"). On the disturbed loops the largest such multiplier is 45; the soft answer
/// is the hard one wherever the multipliers stay below this weight
/// (tests/solvers/test_soft_quadrotor.cpp).
inline constexpr double kSoftL1 = 1e4;
/// L2 weight of the soft variant's rows: none (the exact penalty alone).
inline constexpr double kSoftL2 = 0;
/// The soft variant of problem(N): every state row (Fx) and every terminal row that acts on the
/// state soft, with weights kSoftL1, kSoftL2; the input rows and the terminal rows on theta alone
/// stay hard. Where problem(N) is infeasible it violates the state rows as little as the weights
/// allow instead of having no answer.
Problem soft_problem(int N);
/// Sets L, M, t of `step` to the constant oracle of lbmpc-qp.md, scaled by `factor` (1: constant).
void set_constant_oracle(StepData& step, double factor = 1.0);
/// The hover state at altitude `z` (north-east-down: z = -2 is 2 m above ground).
Eigen::VectorXd hover_state(double z);
/// A random hover target (the soak's, the disturbed loops' and the `random` flight's): x in
/// [-1.5, 1.5], y in [-2, 2], z in [-2.5, -0.5] m (NED), other states 0; three draws of `rng`.
Eigen::VectorXd random_target(std::mt19937& rng);

/// What the vehicle's estimator learned (quadrotor.md): 13 entries of [L M t] — offsets of vx,
/// pitch_rate, vy, roll_rate, z, vz; L(3,2), L(3,3), M(3,0), L(7,6), L(7,7), M(7,1); M(9,2) —
/// with its bounds: A/B corrections within 5 % of the nominal entry, M(9,2) within 15 % (1.5 % in
/// the positive, less-thrust direction), offsets within dT * 1 m/s^2 (velocities), dT * 1 rad/s^2
/// (rates) and 0.5 dT^2 * 1 m/s^2 (z). Priors zero (no learning yet).
ParameterStructure learning_structure();
/// The constant oracle of lbmpc-qp.md (times `factor`) as values of `learning_structure()`, in
/// its order: writing them gives the same L, M, t as `set_constant_oracle`.
Eigen::VectorXd constant_oracle_values(double factor = 1.0);
/// Names of the 10 states, for logs: "x", "vx", "pitch", "pitch_rate", "y", ... "vz".
const char* state_name(int index);
/// Names of the 3 inputs: "pitch_cmd", "roll_cmd", "thrust".
const char* input_name(int index);

}  // namespace lbmpc::quadrotor
