// The dense active-set solver against the cvxopt references, the sparse solver, and on its own
// behaviour: warm starts, statuses, the solver interface.
#include <gtest/gtest.h>

#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

using test::ReferenceCase;

void expect_matches(const ReferenceCase& ref, const ActiveSetSettings& settings) {
  DenseActiveSetSolver solver;
  ASSERT_TRUE(solver.setup(ref.problem, settings).ok()) << ref.name;
  ASSERT_TRUE(solver.update(ref.step).ok());
  const SolveStatus status = solver.solve();
  ASSERT_EQ(status, SolveStatus::Solved) << ref.name << ": " << to_string(status) << " after "
                                         << solver.info().iterations << " iterations";
  const Solution& sol = solver.solution();
  EXPECT_LT(test::relative_difference(sol.u0(), ref.u0), 1e-6) << ref.name;
  EXPECT_LT(test::relative_difference(sol.c, ref.c), 1e-6) << ref.name;
  EXPECT_NEAR(sol.objective, ref.objective, 1e-6 * std::max(1.0, std::abs(ref.objective))) << ref.name;
  EXPECT_LT(test::max_constraint_violation(ref.problem, ref.step, sol), 1e-7) << ref.name;
  EXPECT_LE(solver.info().dual_residual, 1e-8 * (1 + std::abs(ref.objective))) << ref.name;
}

class DenseReferenceCases : public ::testing::TestWithParam<std::string> {};

TEST_P(DenseReferenceCases, AgreeWithCvxopt) {
  const auto cases = test::load_reference_cases(GetParam());
  ASSERT_FALSE(cases.empty());
  for (const auto& ref : cases) {
    ASSERT_EQ(ref.status, "solved") << ref.name;
    expect_matches(ref, ActiveSetSettings{});
  }
}

INSTANTIATE_TEST_SUITE_P(Sets, DenseReferenceCases, ::testing::Values("random", "quad"));

TEST(DenseActiveSet, AgreesWithCvxoptFromEveryWarmStart) {
  // A working set left from another state (wrong rows, wrong theta) must not change the answer.
  for (ActiveSetWarmStart mode : {ActiveSetWarmStart::Previous, ActiveSetWarmStart::Shifted}) {
    for (const auto& ref : test::load_reference_cases("quad")) {
      ActiveSetSettings settings;
      settings.warm_start = mode;
      DenseActiveSetSolver solver;
      ASSERT_TRUE(solver.setup(ref.problem, settings).ok());
      StepData other = ref.step;
      other.x_hat *= 0.5;
      other.x_hat(4) = 1.0;
      ASSERT_TRUE(solver.update(other).ok());
      ASSERT_EQ(solver.solve(), SolveStatus::Solved);
      ASSERT_TRUE(solver.update(ref.step).ok());
      ASSERT_EQ(solver.solve(), SolveStatus::Solved) << ref.name;
      EXPECT_LT(test::relative_difference(solver.solution().u0(), ref.u0), 1e-6) << ref.name;
      EXPECT_NEAR(solver.solution().objective, ref.objective, 1e-6 * std::max(1.0, std::abs(ref.objective)));
    }
  }
}

TEST(DenseActiveSet, InfeasibleInstancesAreReported) {
  const auto cases = test::load_reference_cases("infeasible");
  ASSERT_GE(cases.size(), 4u);
  for (const auto& ref : cases) {
    DenseActiveSetSolver solver;
    ASSERT_TRUE(solver.setup(ref.problem).ok());
    ASSERT_TRUE(solver.update(ref.step).ok());
    EXPECT_EQ(solver.solve(), SolveStatus::PrimalInfeasible) << ref.name << ": " << to_string(solver.info().status);
  }
}

TEST(DenseActiveSet, WarmStartAfterASmallChangeTakesFewIterations) {
  // The "left" quadrotor case has about ten active rows; moving x_hat by 1 mm keeps that set.
  for (const auto& ref : test::load_reference_cases("quad_left")) {
    DenseActiveSetSolver solver;
    ASSERT_TRUE(solver.setup(ref.problem).ok());
    ASSERT_TRUE(solver.update(ref.step).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved);
    const int cold_iterations = solver.info().iterations;
    const int active = solver.num_active();
    StepData moved = ref.step;
    moved.x_hat(4) += 1e-3;
    ASSERT_TRUE(solver.update(moved).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved);
    EXPECT_LE(solver.info().iterations, 2) << ref.name << " (cold: " << cold_iterations << ", active " << active << ")";
    EXPECT_GE(cold_iterations, active);  // cold, every active row had to be added
    // and the warm-started answer is the cold one
    DenseActiveSetSolver cold;
    ActiveSetSettings cold_settings;
    cold_settings.warm_start = ActiveSetWarmStart::Cold;
    ASSERT_TRUE(cold.setup(ref.problem, cold_settings).ok());
    ASSERT_TRUE(cold.update(moved).ok());
    ASSERT_EQ(cold.solve(), SolveStatus::Solved);
    EXPECT_LT(test::relative_difference(solver.solution().c, cold.solution().c), 1e-8) << ref.name;
  }
}

TEST(DenseActiveSet, IterationCapGivesMaxIterations) {
  const auto cases = test::load_reference_cases("quad_left");
  ASSERT_FALSE(cases.empty());
  ActiveSetSettings settings;
  settings.max_iterations = 2;
  settings.warm_start = ActiveSetWarmStart::Cold;
  DenseActiveSetSolver solver;
  ASSERT_TRUE(solver.setup(cases[0].problem, settings).ok());
  ASSERT_TRUE(solver.update(cases[0].step).ok());
  EXPECT_EQ(solver.solve(), SolveStatus::MaxIterations);
  EXPECT_EQ(solver.info().iterations, 2);
  EXPECT_GT(solver.info().primal_residual, 0.0);
}

TEST(DenseActiveSet, AgreesWithTheSparseSolverAlongTheStepsClosedLoop) {
  // Both solvers solve the same states of the steps scenario (the sparse solver drives the loop);
  // the roll command saturates, so the working set changes many times.
  const int N = 15;
  const Problem problem = quadrotor::problem(N);
  SparseIpmSolver sparse;
  ASSERT_TRUE(sparse.setup(problem).ok());
  DenseActiveSetSolver dense;
  ASSERT_TRUE(dense.setup(problem).ok());
  StepData step = StepData::zeros(problem.dims);
  quadrotor::set_constant_oracle(step);
  Eigen::VectorXd x = quadrotor::hover_state(-1.0);
  Eigen::VectorXd left = x;
  left(4) = -1.0;
  double largest = 0;
  int max_active = 0;
  for (int k = 0; k < 200; ++k) {
    quadrotor::set_constant_oracle(step, 1.0 + 0.2 * std::sin(0.05 * k));
    step.set_constant_reference((k / 80) % 2 == 0 ? left : quadrotor::hover_state(-1.0));
    step.x_hat = x;
    ASSERT_TRUE(sparse.update(step).ok());
    ASSERT_TRUE(dense.update(step).ok());
    ASSERT_EQ(sparse.solve(), SolveStatus::Solved) << k;
    ASSERT_EQ(dense.solve(), SolveStatus::Solved) << k;
    largest = std::max(largest, (sparse.solution().u0() - dense.solution().u0()).cwiseAbs().maxCoeff());
    max_active = std::max(max_active, dense.num_active());
    x = problem.A * x + problem.B * sparse.solution().u0() + problem.s;
  }
  EXPECT_LT(largest, 1e-6);
  EXPECT_GE(max_active, 3);  // constraints really were active
}

TEST(DenseActiveSet, IsUsableThroughTheSolverInterface) {
  const auto cases = test::load_reference_cases("quad_far");
  ASSERT_FALSE(cases.empty());
  for (SolverKind kind : kAllSolverKinds) {
    SolverOptions options;
    options.kind = kind;
    std::unique_ptr<QpSolver> solver;
    ASSERT_TRUE(make_solver(cases[0].problem, options, solver).ok());
    EXPECT_EQ(solver->kind(), kind);
    EXPECT_EQ(solver_kind_from_string(to_string(kind)), kind);
    ASSERT_TRUE(solver->update(cases[0].step).ok());
    ASSERT_EQ(solver->solve(), SolveStatus::Solved) << to_string(kind);
    EXPECT_LT(test::relative_difference(solver->solution().u0(), cases[0].u0), 1e-6) << to_string(kind);
  }
  EXPECT_FALSE(solver_kind_from_string("qpoases").has_value());
}

TEST(DenseActiveSet, RejectsMisuseAndBadSettings) {
  DenseActiveSetSolver solver;
  const Problem p = quadrotor::problem(5);
  EXPECT_EQ(solver.update(StepData::zeros(p.dims)).code, ErrorCode::NotSetUp);
  EXPECT_EQ(solver.solve(), SolveStatus::NotRun);
  ActiveSetSettings bad;
  bad.theta_regularization = 0;
  Error e = solver.setup(p, bad);
  EXPECT_EQ(e.code, ErrorCode::InvalidSettings);
  EXPECT_NE(e.message.find("theta_regularization"), std::string::npos);
  bad = {};
  bad.max_iterations = 0;
  EXPECT_NE(solver.setup(p, bad).message.find("max_iterations"), std::string::npos);
  ASSERT_TRUE(solver.setup(p).ok());
  EXPECT_EQ(solver.solve(), SolveStatus::NotRun);
  StepData step = StepData::zeros(p.dims);
  step.L(0, 0) = std::numeric_limits<double>::infinity();
  e = solver.update(step);
  EXPECT_NE(e.message.find("L"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace lbmpc
