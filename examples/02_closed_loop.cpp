// Example 02: a closed loop with a safe controller and a learned model that changes every step.
//
// The "steps" manoeuvre of the paper on the quadrotor (N = 30): hovering at 1 m altitude, the
// reference moves 1 m left (y = x[4] = -1) for steps 0..79, then back to y = 0 until step 199.
// Every step the learner's model (the oracle L, M, t) changes: the constant oracle times
// 1 + 0.2 sin(2 pi k / 100). A `SafeController` solves the QP and, should a solve fail, falls
// back to the last solved plan, so there is always a safe input to apply. The plant is the
// nominal model x+ = A x + B u + s.
//
// Prints y after step 79 and at the end, and how many steps used the fallback. Exits 1 if any
// solve failed or if y after step 79 (80 inputs to the left) is not within 0.1 of -1.
//
// Python twin: 02_closed_loop.py.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <lbmpc/quadrotor.hpp>
#include <lbmpc/safe_controller.hpp>

int main() {
  const int kSteps = 200;      // closed-loop steps (25 ms each: 5 s)
  const int kLeftSteps = 80;   // steps 0..79 go left

  const lbmpc::Problem problem = lbmpc::quadrotor::problem(30);

  // The controller owns its solver; any SolverKind works (SparseIpm is the default).
  lbmpc::SolverOptions options;
  options.kind = lbmpc::SolverKind::SparseIpm;
  lbmpc::SafeController controller;
  lbmpc::throw_if_error(controller.setup(problem, options));

  // Size the step data once; below, every step overwrites it in place (no allocation).
  lbmpc::StepData step = lbmpc::StepData::zeros(problem.dims);
  const Eigen::VectorXd hold = lbmpc::quadrotor::hover_state(-1.0);  // hover at 1 m
  Eigen::VectorXd left = hold;
  left(4) = -1.0;  // y = -1: 1 m left in north-east-down axes

  Eigen::VectorXd x = hold;  // the plant's state, starting at the hover point
  int failures = 0, fallbacks = 0;
  double y_after_79 = 0;
  for (int k = 0; k < kSteps; ++k) {
    // What the learner and the estimator would provide this step.
    lbmpc::quadrotor::set_constant_oracle(step, 1.0 + 0.2 * std::sin(2.0 * std::numbers::pi * k / 100.0));
    step.x_hat = x;
    step.set_constant_reference(k < kLeftSteps ? left : hold);

    // Solve and choose a safe input.
    lbmpc::throw_if_error(controller.update(step));
    const lbmpc::ControlSource source = controller.compute();
    if (controller.solver().info().status != lbmpc::SolveStatus::Solved) ++failures;
    if (source != lbmpc::ControlSource::Solver) ++fallbacks;

    // Apply it to the plant (here: the nominal model).
    x = problem.A * x + problem.B * controller.input() + problem.s;
    if (k == kLeftSteps - 1) y_after_79 = x(4);
  }

  std::printf("y after step 79 = %.6f\n", y_after_79);
  std::printf("final y         = %.6f\n", x(4));
  std::printf("failed solves   = %d\n", failures);
  std::printf("fallbacks       = %d\n", fallbacks);
  if (failures > 0) {
    std::printf("FAILED: %d solves did not solve\n", failures);
    return 1;
  }
  if (std::abs(y_after_79 + 1.0) > 0.1) {
    std::printf("FAILED: y after step 79 is not within 0.1 of -1\n");
    return 1;
  }
  return 0;
}
