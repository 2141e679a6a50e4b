// Reliability of both solvers on crafted problems: every status is reachable, infeasible problems
// (state boxes against the terminal set, x_hat far outside the state box, contradicting rows) are
// reported as such, hard feasible ones are solved, and budgets stop a solve after one iteration.
#include <gtest/gtest.h>

#include <algorithm>

#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "support/crafted_problems.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

struct Outcome {
  SolveStatus status;
  SolveInfo info;
  Solution solution;
};

Outcome solve_with(SolverKind kind, const Problem& p, const StepData& step, SolverOptions options = {}) {
  options.kind = kind;
  std::unique_ptr<QpSolver> solver;
  EXPECT_TRUE(make_solver(p, options, solver).ok());
  EXPECT_TRUE(solver->update(step).ok());
  const SolveStatus status = solver->solve();
  return {status, solver->info(), solver->solution()};
}

class BothSolvers : public ::testing::TestWithParam<SolverKind> {};

TEST_P(BothSolvers, HardFeasibleProblemsAreSolvedAndAgree) {
  // Braking from 2.5 or 2.9 m/s at most 1 m/s^2 takes 25-29 of the 30 stages; the reference pulls
  // the other way, so the input saturates for most of the horizon.
  const Problem p = test::double_integrator();
  for (double v : {2.5, 2.9}) {
    const StepData step = test::double_integrator_step(p, -4, v, 4);
    const Outcome a = solve_with(GetParam(), p, step);
    const Outcome ref = solve_with(GetParam() == SolverKind::SparseIpm ? SolverKind::DenseActiveSet : SolverKind::SparseIpm, p, step);
    ASSERT_EQ(a.status, SolveStatus::Solved) << v;
    ASSERT_EQ(ref.status, SolveStatus::Solved) << v;
    EXPECT_LT(test::relative_difference(a.solution.c, ref.solution.c), 1e-6) << v;
    EXPECT_LT(test::max_constraint_violation(p, step, a.solution), 1e-7) << v;
  }
}

TEST_P(BothSolvers, InfeasibleProblemsAreReported) {
  const Problem p = test::double_integrator();
  const StepData step = test::double_integrator_step(p, -4, 2.5);
  EXPECT_EQ(solve_with(GetParam(), test::state_box_contradicting_terminal_set(), step).status,
            SolveStatus::PrimalInfeasible);
  EXPECT_EQ(solve_with(GetParam(), test::contradicting_input_rows(), step).status, SolveStatus::PrimalInfeasible);
  // x_hat far outside the velocity box: no input in [-1, 1] brings xb_1 back inside.
  EXPECT_EQ(solve_with(GetParam(), p, test::double_integrator_step(p, 0, 50)).status, SolveStatus::PrimalInfeasible);
  // and the quadrotor's weakly infeasible state (tests/data) as well
  for (const auto& ref : test::load_reference_cases("infeasible"))
    EXPECT_EQ(solve_with(GetParam(), ref.problem, ref.step).status, SolveStatus::PrimalInfeasible) << ref.name;
}

TEST_P(BothSolvers, EveryStatusIsReachable) {
  const Problem p = test::double_integrator();
  const StepData hard = test::double_integrator_step(p, -4, 2.9, 4);
  SolverOptions options;
  options.kind = GetParam();
  std::unique_ptr<QpSolver> solver;
  ASSERT_TRUE(make_solver(p, options, solver).ok());
  EXPECT_EQ(solver->solve(), SolveStatus::NotRun);  // no step data yet
  EXPECT_EQ(solve_with(GetParam(), p, hard).status, SolveStatus::Solved);
  SolverOptions capped;
  capped.ipm.max_iterations = 1;
  capped.active_set.max_iterations = 1;
  capped.automatic.max_riccati_changes = 1;  // auto: hand the step over to the capped solver
  EXPECT_EQ(solve_with(GetParam(), p, hard, capped).status, SolveStatus::MaxIterations);
  EXPECT_EQ(solve_with(GetParam(), test::state_box_contradicting_terminal_set(), hard).status,
            SolveStatus::PrimalInfeasible);
  SolverOptions timed;
  timed.ipm.time_limit_us = 1e-3;
  timed.active_set.time_limit_us = 1e-3;
  EXPECT_EQ(solve_with(GetParam(), p, hard, timed).status, SolveStatus::TimeLimit);
  // Numerical failure: weights so large that the condensed gradient overflows (dense), or a state
  // estimate whose residuals overflow (sparse). Both pass validation: they are finite and SPD.
  Problem huge = p;
  huge.Qt *= 1e300;
  huge.Qtf *= 1e300;
  // (Auto is pinned to the interior point behind it, whose failure mode is the second.)
  SolverOptions behind_auto;
  behind_auto.automatic.constrained = AutoConstrained::SparseIpm;
  const Outcome failure = GetParam() == SolverKind::DenseActiveSet
                              ? solve_with(GetParam(), huge, test::double_integrator_step(p, 1e10, 0))
                              : solve_with(GetParam(), p, test::double_integrator_step(p, 1e200, 0), behind_auto);
  EXPECT_EQ(failure.status, SolveStatus::NumericalFailure);
}

TEST_P(BothSolvers, TimeLimitStopsAfterOneIterationWithTheBestIterate) {
  // The budget is checked after every iteration, so an expired budget costs at most one iteration.
  const Problem p = test::double_integrator();
  const StepData hard = test::double_integrator_step(p, -4, 2.9, 4);
  SolverOptions timed;
  timed.ipm.time_limit_us = 1e-3;
  timed.active_set.time_limit_us = 1e-3;
  timed.active_set.warm_start = ActiveSetWarmStart::Cold;
  const Outcome o = solve_with(GetParam(), p, hard, timed);
  ASSERT_EQ(o.status, SolveStatus::TimeLimit);
  EXPECT_EQ(o.info.iterations, 1);
  EXPECT_GT(o.info.primal_residual + o.info.dual_residual + o.info.complementarity, 0.0);
  EXPECT_TRUE(o.solution.u.allFinite());
  // A generous budget changes nothing.
  timed.ipm.time_limit_us = timed.active_set.time_limit_us = 1e9;
  EXPECT_EQ(solve_with(GetParam(), p, hard, timed).status, SolveStatus::Solved);
}

INSTANTIATE_TEST_SUITE_P(Solvers, BothSolvers, ::testing::ValuesIn(kAllSolverKinds),
                         [](const auto& info) {
                           switch (info.param) {
                             case SolverKind::SparseIpm: return std::string("Sparse");
                             case SolverKind::DenseActiveSet: return std::string("Dense");
                             case SolverKind::Auto: return std::string("Auto");
                           }
                           return std::string("Unknown");
                         });

TEST(SparseIpmBudget, AStoppedSolveReportsTheResidualsOfTheIterateItReturns) {
  // On MaxIterations the solver returns its best iterate (smallest KKT error relative to the
  // tolerances), not necessarily the last; the reported residuals must be that iterate's. The
  // inequality residual is |G w + s - h| with s >= 0, so it bounds the violation of the returned
  // solution, computed here independently.
  const Problem p = test::double_integrator();
  const StepData hard = test::double_integrator_step(p, -4, 2.9, 4);
  IpmSettings unlimited;
  unlimited.polish = false;
  SparseIpmSolver uncapped;
  ASSERT_TRUE(uncapped.setup(p, unlimited).ok());
  ASSERT_TRUE(uncapped.update(hard).ok());
  ASSERT_EQ(uncapped.solve(), SolveStatus::Solved);
  const int needed = uncapped.info().iterations;
  ASSERT_GE(needed, 5);  // a hard step: several capped solves stop short of it
  for (int cap = 1; cap < std::min(needed, 9); ++cap) {
    IpmSettings settings = unlimited;
    settings.max_iterations = cap;  // polish off: else a capped solve near the optimum is polished to Solved (below)
    SparseIpmSolver solver;
    ASSERT_TRUE(solver.setup(p, settings).ok());
    ASSERT_TRUE(solver.update(hard).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::MaxIterations) << cap;
    EXPECT_EQ(solver.info().iterations, cap);
    EXPECT_LE(test::max_constraint_violation(p, hard, solver.solution()), solver.info().primal_residual + 1e-12)
        << cap;
  }
}

// The same capped solves with polishing on: a cap that stops the iteration near the optimum
// (within 1e3 of the tolerances) is polished, and then it is Solved with the dense active set's
// answer; a cap far from it stays MaxIterations. Either way nothing but a verified optimum is Solved.
TEST(SparseIpmBudget, ACappedSolveNearTheOptimumIsPolishedToTheExactAnswer) {
  const Problem p = test::double_integrator();
  const StepData hard = test::double_integrator_step(p, -4, 2.9, 4);
  DenseActiveSetSolver dense;
  ASSERT_TRUE(dense.setup(p).ok());
  ASSERT_TRUE(dense.update(hard).ok());
  ASSERT_EQ(dense.solve(), SolveStatus::Solved);
  int polished = 0, capped = 0;
  for (int cap = 1; cap <= 8; ++cap) {
    IpmSettings settings;
    settings.max_iterations = cap;
    SparseIpmSolver solver;
    ASSERT_TRUE(solver.setup(p, settings).ok());
    ASSERT_TRUE(solver.update(hard).ok());
    const SolveStatus status = solver.solve();
    if (status == SolveStatus::Solved) {
      ++polished;
      EXPECT_TRUE(solver.info().polished) << cap;
      EXPECT_LT((solver.solution().u0() - dense.solution().u0()).cwiseAbs().maxCoeff(), 1e-9) << cap;
      EXPECT_LE(test::max_constraint_violation(p, hard, solver.solution()), 1e-9) << cap;
    } else {
      ++capped;
      EXPECT_EQ(status, SolveStatus::MaxIterations) << cap;
      EXPECT_FALSE(solver.info().polished) << cap;
    }
  }
  EXPECT_GT(polished, 0);  // the last caps stop near the optimum
  EXPECT_GT(capped, 0);    // the first do not
}

TEST(Settings, TimeLimitIsValidated) {
  IpmSettings s;
  s.time_limit_us = -1;
  EXPECT_NE(s.validate().message.find("time_limit_us"), std::string::npos);
  ActiveSetSettings a;
  a.time_limit_us = std::nan("");
  EXPECT_NE(a.validate().message.find("time_limit_us"), std::string::npos);
}

}  // namespace
}  // namespace lbmpc
