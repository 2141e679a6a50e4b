#pragma once
// Small crafted LBMPC problems for the reliability tests: a double integrator (position, velocity;
// dt = 0.1) with a box on the state (|x| <= 5, |v| <= 5) and the input (|u| <= 1) and a tracking
// terminal set at j = N: |x - theta| <= 0.1, |v| <= 0.1, |theta| <= 2.
#include "lbmpc/problem.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::test {

/// The feasible base problem (horizon N).
Problem double_integrator(int N = 30);
/// Step data at x_hat = (position, velocity), reference position `target`, no learning.
StepData double_integrator_step(const Problem& p, double position, double velocity, double target = 0.0);

/// Infeasible variants, each for the base step at (-4, 2.5):
/// the last stage's state box demands x >= 3 while the terminal set allows at most 2.1;
Problem state_box_contradicting_terminal_set(int N = 30);
/// stage 3's input rows demand u <= -0.5 and u >= 0.6.
Problem contradicting_input_rows(int N = 30);

}  // namespace lbmpc::test
