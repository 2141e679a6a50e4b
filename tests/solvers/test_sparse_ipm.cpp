// The sparse interior-point solver: an independent dense KKT solve where nothing is active (small
// random problems through the dynamic-size engine, the quadrotor through the fixed-size one at
// N = 5..240), statuses, warm starts and misuse errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

StepData hover_step(const Problem& p) {
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  step.x_hat = quadrotor::hover_state(-2.0);
  step.set_constant_reference(quadrotor::hover_state(-1.0));
  return step;
}

TEST(SparseIpm, MatchesDenseKktWhenNothingIsActive) {
  struct Size { int n, m, N, j; };
  unsigned seed = 1;
  for (const Size s : {Size{2, 1, 1, 1}, Size{3, 2, 4, 2}, Size{4, 1, 8, 8}, Size{5, 3, 6, 3}, Size{6, 2, 12, 1}}) {
    const Problem p = test::random_loose_problem(s.n, s.m, s.N, s.j, seed++);
    const StepData step = test::random_step(p, seed++);
    SparseIpmSolver solver;
    ASSERT_TRUE(solver.setup(p).ok());
    ASSERT_TRUE(solver.update(step).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved) << "n=" << s.n << " m=" << s.m << " N=" << s.N;
    const Eigen::MatrixXd u = test::unconstrained_inputs(p, step);
    EXPECT_LT(test::relative_difference(solver.solution().u, u), 1e-7) << "n=" << s.n << " N=" << s.N;
  }
}

TEST(SparseIpm, QuadrotorHoverMatchesDenseKktAtEveryHorizon) {
  for (int N : {5, 10, 15, 30, 60, 120, 240}) {
    const Problem p = quadrotor::problem(N);
    const StepData step = hover_step(p);
    SparseIpmSolver solver;
    ASSERT_TRUE(solver.setup(p).ok());
    ASSERT_TRUE(solver.update(step).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved) << "N=" << N;
    const Eigen::MatrixXd u = test::unconstrained_inputs(p, step);
    EXPECT_LT(test::relative_difference(solver.solution().u.col(0), u.col(0)), 1e-7) << "N=" << N;
    EXPECT_LT(test::relative_difference(solver.solution().u, u), 1e-6) << "N=" << N;
    EXPECT_LT(test::max_constraint_violation(p, step, solver.solution()), 1e-9);
    EXPECT_LE(solver.info().iterations, 12) << "N=" << N;
  }
}

TEST(SparseIpm, SolutionIsConsistentWithTheModels) {
  const Problem p = quadrotor::problem(10);
  StepData step = hover_step(p);
  step.set_constant_reference([] { auto x = quadrotor::hover_state(-1.0); x(4) = -1.0; return x; }());
  SparseIpmSolver solver;
  ASSERT_TRUE(solver.setup(p).ok());
  ASSERT_TRUE(solver.update(step).ok());
  ASSERT_EQ(solver.solve(), SolveStatus::Solved);
  const Solution& s = solver.solution();
  Eigen::VectorXd xt = step.x_hat, xb = step.x_hat;
  for (int k = 0; k < p.dims.N; ++k) {
    const Eigen::VectorXd u = p.K * xb + s.c.col(k);
    EXPECT_LT((u - s.u.col(k)).norm(), 1e-10);
    xt = (p.A + step.L) * xt + (p.B + step.M) * u + p.s + step.t;
    xb = p.A * xb + p.B * u + p.s;
    EXPECT_LT((xt - s.xt.col(k)).norm(), 1e-9);
    EXPECT_LT((xb - s.xb.col(k)).norm(), 1e-9);
  }
  // roll saturates at -35 degrees on the way left
  EXPECT_NEAR(s.u(1, 0), -35.0 * M_PI / 180.0, 1e-7);
}

TEST(SparseIpm, WarmStartFromShiftedSolutionTakesFewerIterations) {
  const Problem p = quadrotor::problem(30);
  StepData step = hover_step(p);
  IpmSettings cold, warm;  // warm: the default (Shifted)
  cold.warm_start = WarmStart::Cold;
  SparseIpmSolver a, b;
  ASSERT_TRUE(a.setup(p, cold).ok());
  ASSERT_TRUE(b.setup(p, warm).ok());
  Eigen::VectorXd x = step.x_hat;
  int cold_iterations = 0, warm_iterations = 0;
  for (int k = 0; k < 40; ++k) {
    step.x_hat = x;
    ASSERT_TRUE(a.update(step).ok());
    ASSERT_TRUE(b.update(step).ok());
    ASSERT_EQ(a.solve(), SolveStatus::Solved);
    ASSERT_EQ(b.solve(), SolveStatus::Solved);
    EXPECT_LT(test::relative_difference(a.solution().u0(), b.solution().u0()), 1e-7);
    if (k > 0) {
      cold_iterations += a.info().iterations;
      warm_iterations += b.info().iterations;
    }
    x = p.A * x + p.B * a.solution().u0() + p.s;
  }
  EXPECT_LT(warm_iterations, cold_iterations);
}

TEST(SparseIpm, IterationCapGivesMaxIterations) {
  const Problem p = quadrotor::problem(5);
  IpmSettings s;
  s.max_iterations = 1;
  // without the polish: hover has no active row, and a polish of the capped iterate (no row held:
  // the unconstrained QP's answer) passes the test of Solved, as it should
  s.polish = false;
  SparseIpmSolver solver;
  ASSERT_TRUE(solver.setup(p, s).ok());
  ASSERT_TRUE(solver.update(hover_step(p)).ok());
  EXPECT_EQ(solver.solve(), SolveStatus::MaxIterations);
  EXPECT_EQ(solver.info().iterations, 1);
  EXPECT_GT(solver.info().dual_residual + solver.info().complementarity, 0.0);
}

TEST(SparseIpm, StateOutsideTheFeasibleSetIsPrimalInfeasible) {
  const Problem p = quadrotor::problem(5);
  StepData step = hover_step(p);
  step.x_hat(4) = 2.5;  // 2.5 m right while flying right at 9 m/s: the 3 m box cannot be kept
  step.x_hat(5) = 9.0;
  SparseIpmSolver solver;
  ASSERT_TRUE(solver.setup(p).ok());
  ASSERT_TRUE(solver.update(step).ok());
  EXPECT_EQ(solver.solve(), SolveStatus::PrimalInfeasible);
  EXPECT_LT(solver.info().iterations, solver.settings().max_iterations);
}

TEST(SparseIpm, WeaklyInfeasibleStateIsPrimalInfeasible) {
  // Found by a random sweep of quadrotor states: no input sequence keeps the constraints, but only
  // by 1e-3 (cvxopt LP: largest common slack -9.1e-4). Its iterates diverge fast; the solver must
  // still end with the certificate, not at the iteration cap.
  const Problem p = quadrotor::problem(10);
  const StepData step = read_step_file(std::string(LBMPC_TEST_DATA_DIR) + "/quad_weakly_infeasible_step_N10.json", p.dims);
  SparseIpmSolver solver;
  ASSERT_TRUE(solver.setup(p).ok());
  ASSERT_TRUE(solver.update(step).ok());
  EXPECT_EQ(solver.solve(), SolveStatus::PrimalInfeasible) << to_string(solver.info().status);
  EXPECT_LT(solver.info().iterations, solver.settings().max_iterations);
}

TEST(SparseIpm, MisuseIsAnErrorNotAStatus) {
  SparseIpmSolver solver;
  const Problem p = quadrotor::problem(5);
  StepData step = hover_step(p);
  EXPECT_EQ(solver.update(step).code, ErrorCode::NotSetUp);
  EXPECT_EQ(solver.solve(), SolveStatus::NotRun);
  ASSERT_TRUE(solver.setup(p).ok());
  EXPECT_EQ(solver.solve(), SolveStatus::NotRun);  // no step data yet
  step.x_hat(3) = std::numeric_limits<double>::quiet_NaN();
  const Error e = solver.update(step);
  EXPECT_EQ(e.code, ErrorCode::InvalidValue);
  EXPECT_NE(e.message.find("step.x_hat[3]"), std::string::npos) << e.message;
  step = hover_step(p);
  step.xstar.resize(10, 4);
  EXPECT_EQ(solver.update(step).code, ErrorCode::InvalidDimensions);
  IpmSettings bad;
  bad.eps_dual = -1;
  EXPECT_EQ(solver.update_settings(bad).code, ErrorCode::InvalidSettings);
  Problem broken = p;
  broken.R(0, 1) = 5;
  EXPECT_EQ(solver.setup(broken).code, ErrorCode::InvalidValue);
}

TEST(SparseIpm, GivenUstarOverridesTheLeastSquaresReference) {
  const Problem p = quadrotor::problem(5);
  StepData step = hover_step(p);
  // the least-squares steady input of the hover reference is the hover thrust (14.01 N, corrected
  // by the learned thrust gain); shift the given references by a little pitch and thrust
  step.has_ustar = true;
  step.ustar.setZero();
  step.ustar.row(0).setConstant(0.01);
  step.ustar.row(2).setConstant(13.5);
  SparseIpmSolver a;
  ASSERT_TRUE(a.setup(p).ok());
  ASSERT_TRUE(a.update(step).ok());
  ASSERT_EQ(a.solve(), SolveStatus::Solved);
  const Eigen::MatrixXd u = test::unconstrained_inputs(p, step);
  EXPECT_LT(test::relative_difference(a.solution().u, u), 1e-6);
  step.has_ustar = false;
  ASSERT_TRUE(a.update(step).ok());
  ASSERT_EQ(a.solve(), SolveStatus::Solved);
  EXPECT_GT(test::relative_difference(a.solution().u, u), 1e-3);  // the default reference differs
}

}  // namespace
}  // namespace lbmpc
