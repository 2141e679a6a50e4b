// The sparse interior-point solver against independent references: cvxopt solutions of random
// LBMPC instances (active stage and terminal constraints, varied n, m, N, j), of the quadrotor at
// N = 5, 30, 60, and infeasible instances (tests/data/generate_references.py).
#include <gtest/gtest.h>

#include "lbmpc/sparse_ipm.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

using test::ReferenceCase;

void expect_matches(const ReferenceCase& ref, const IpmSettings& settings) {
  SparseIpmSolver solver;
  ASSERT_TRUE(solver.setup(ref.problem, settings).ok());
  ASSERT_TRUE(solver.update(ref.step).ok());
  const SolveStatus status = solver.solve();
  ASSERT_EQ(status, SolveStatus::Solved) << ref.name << " after " << solver.info().iterations << " iterations";
  const Solution& sol = solver.solution();
  EXPECT_LT(test::relative_difference(sol.u0(), ref.u0), 1e-6) << ref.name;
  EXPECT_LT(test::relative_difference(sol.c, ref.c), 1e-6) << ref.name;
  EXPECT_NEAR(sol.objective, ref.objective, 1e-6 * std::max(1.0, std::abs(ref.objective))) << ref.name;
  // theta is not unique (it has no cost): check only that the solution is feasible, terminal rows included
  EXPECT_LT(test::max_constraint_violation(ref.problem, ref.step, sol), 1e-7) << ref.name;
  EXPECT_LE(solver.info().iterations, 30) << ref.name;
}

class ReferenceCases : public ::testing::TestWithParam<std::string> {};

TEST_P(ReferenceCases, AgreeWithCvxopt) {
  const auto cases = test::load_reference_cases(GetParam());
  ASSERT_FALSE(cases.empty());
  int with_terminal_active = 0;
  for (const auto& ref : cases) {
    ASSERT_EQ(ref.status, "solved") << ref.name;
    expect_matches(ref, IpmSettings{});
    with_terminal_active += ref.terminal_active > 0;
  }
  if (GetParam() == "random") EXPECT_GE(with_terminal_active, 10);  // the set really tests the terminal rows
}

INSTANTIATE_TEST_SUITE_P(Sets, ReferenceCases, ::testing::Values("random", "quad"));

TEST(ReferenceCases, AgreeWhenWarmStartedFromAnotherSolution) {
  // A warm start from an unrelated problem's solution must still reach the same optimum.
  for (const auto& ref : test::load_reference_cases("quad")) {
    IpmSettings settings;
    settings.warm_start = WarmStart::Shifted;
    SparseIpmSolver solver;
    ASSERT_TRUE(solver.setup(ref.problem, settings).ok());
    StepData other = ref.step;
    other.x_hat *= 0.5;
    ASSERT_TRUE(solver.update(other).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved);
    ASSERT_TRUE(solver.update(ref.step).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved) << ref.name;
    EXPECT_LT(test::relative_difference(solver.solution().u0(), ref.u0), 1e-6) << ref.name;
    EXPECT_NEAR(solver.solution().objective, ref.objective, 1e-6 * std::max(1.0, std::abs(ref.objective)));
  }
}

TEST(ReferenceCases, InfeasibleInstancesAreReportedInBoundedIterations) {
  const auto cases = test::load_reference_cases("infeasible");
  ASSERT_GE(cases.size(), 4u);
  for (const auto& ref : cases) {
    ASSERT_EQ(ref.status, "primal_infeasible");
    SparseIpmSolver solver;
    ASSERT_TRUE(solver.setup(ref.problem).ok());
    ASSERT_TRUE(solver.update(ref.step).ok());
    EXPECT_EQ(solver.solve(), SolveStatus::PrimalInfeasible) << ref.name << ": " << to_string(solver.info().status);
    EXPECT_LT(solver.info().iterations, solver.settings().max_iterations) << ref.name;
  }
}

}  // namespace
}  // namespace lbmpc
