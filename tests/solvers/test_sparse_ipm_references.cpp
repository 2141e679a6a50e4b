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

TEST(ReferenceCases, TheLearnedModelsSparseAndDenseProductsGiveTheSameAnswer) {
  // The factorisation multiplies with At = A + L and Bt = B + M over their nonzeros when each is
  // at most half full (the quadrotor's), else densely. 1e-300 in every entry of L and M changes
  // nothing that a double can hold in the answer, but fills At and Bt: the dense products then run
  // on the same problem, and the two answers must agree with each other and with cvxopt.
  for (const auto& ref : test::load_reference_cases("quad")) {
    const Eigen::MatrixXd At = ref.problem.A + ref.step.L;
    const Eigen::MatrixXd Bt = ref.problem.B + ref.step.M;
    ASSERT_LE(2 * (At.array() != 0).count(), At.size()) << ref.name << ": the case no longer tests the sparse path";
    ASSERT_LE(2 * (Bt.array() != 0).count(), Bt.size()) << ref.name;
    StepData filled = ref.step;
    filled.L.array() += 1e-300;
    filled.M.array() += 1e-300;
    SparseIpmSolver sparse, dense;
    ASSERT_TRUE(sparse.setup(ref.problem).ok());
    ASSERT_TRUE(dense.setup(ref.problem).ok());
    ASSERT_TRUE(sparse.update(ref.step).ok());
    ASSERT_TRUE(dense.update(filled).ok());
    ASSERT_EQ(sparse.solve(), SolveStatus::Solved) << ref.name;
    ASSERT_EQ(dense.solve(), SolveStatus::Solved) << ref.name;
    EXPECT_LT(test::relative_difference(sparse.solution().u0(), dense.solution().u0()), 1e-7) << ref.name;
    EXPECT_LT(test::relative_difference(dense.solution().u0(), ref.u0), 1e-6) << ref.name;
    EXPECT_NEAR(sparse.solution().objective, dense.solution().objective,
                1e-8 * std::max(1.0, std::abs(ref.objective))) << ref.name;
    EXPECT_LE(std::abs(sparse.info().iterations - dense.info().iterations), 1) << ref.name;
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
