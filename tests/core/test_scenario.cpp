// The reference closed loops of lbmpc-qp.md on the built-in quadrotor.
#include <gtest/gtest.h>

#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"

namespace lbmpc {
namespace {

TEST(Scenario, HoverDescendsToTheReferenceWithoutFailures) {
  ScenarioSettings s;
  s.solver.kind = SolverKind::SparseIpm;  // the iteration counts below are the interior point's
  s.N = 10;
  s.steps = 600;
  const ScenarioResult r = run_scenario(s);
  EXPECT_EQ(r.failures, 0);
  ASSERT_EQ(r.solve_us.size(), 600u);
  // the learned model's offset makes the nominal plant settle a little below the 1 m reference
  EXPECT_NEAR(r.final_z, -1.0, 0.05);
  EXPECT_LT(r.x.front()(8), -1.9);
  // the default warm start: from the second step on, hover's shifted solution is polished to the
  // answer at the first iterate (0 iterations); a cold start takes two or more every step
  EXPECT_LT(r.mean_iterations, 0.5);
  s.solver.ipm.warm_start = WarmStart::Cold;
  EXPECT_GT(run_scenario(s).mean_iterations, 1.0);
  EXPECT_LE(r.median_us, r.p99_us);
  EXPECT_LE(r.p99_us, r.max_us);
}

TEST(Scenario, StepsSaturateRollAndRespectTheInputBox) {
  ScenarioSettings s;
  s.scenario = Scenario::Steps;
  s.N = 10;
  s.steps = 320;
  const ScenarioResult r = run_scenario(s);
  EXPECT_EQ(r.failures, 0);
  const Problem p = quadrotor::problem(10);
  double most_negative_roll = 0;
  for (const auto& u : r.u0) {
    EXPECT_LE((p.stages[0].Fu * u - p.stages[0].fu).maxCoeff(), 1e-7);
    most_negative_roll = std::min(most_negative_roll, u(1));
  }
  EXPECT_NEAR(most_negative_roll, -35.0 * M_PI / 180.0, 1e-6);  // roll command saturates
  // y reaches the 1 m left target before the reference switches back at step 80, and 0 by step
  // 160. The plant is the nominal model while the cost uses the learned one (the constant oracle
  // has pitch/roll-rate offsets), so y settles about 7 cm past each target.
  EXPECT_NEAR(r.x[79](4), -1.0, 0.1);
  EXPECT_NEAR(r.x[159](4), 0.0, 0.1);
  EXPECT_NEAR(r.x[239](4), -1.0, 0.1);
}

TEST(Scenario, VaryingOracleRunsClean) {
  ScenarioSettings s;
  s.oracle = OracleMode::Varying;
  s.N = 5;
  s.steps = 200;
  s.solver.ipm.warm_start = WarmStart::Shifted;
  EXPECT_EQ(run_scenario(s).failures, 0);
}

TEST(Scenario, AllSolversAgreeOnEveryStepOfTheStepsLoop) {
  ScenarioSettings s;
  s.scenario = Scenario::Steps;
  s.oracle = OracleMode::Varying;
  s.N = 10;
  s.steps = 240;
  std::vector<SolverOptions> solvers;
  for (SolverKind kind : kAllSolverKinds) solvers.push_back(SolverOptions{kind, {}, {}});
  const auto results = run_scenario_with(s, solvers);
  ASSERT_EQ(results.size(), solvers.size());
  for (std::size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].solver, solvers[i].kind);
    EXPECT_EQ(results[i].failures, 0) << to_string(results[i].solver);
    EXPECT_LT(results[i].max_u0_difference, 1e-6) << to_string(results[i].solver);
    EXPECT_GE(results[i].max_iterations, results[i].mean_iterations);
    EXPECT_EQ(results[i].x[200], results[0].x[200]);  // all solved the same states
  }
  EXPECT_EQ(results[0].max_u0_difference, 0.0);
  // The dense solver driving the loop alone gives the same trajectory.
  s.solver.kind = SolverKind::DenseActiveSet;
  const ScenarioResult dense = run_scenario(s);
  EXPECT_EQ(dense.solver, SolverKind::DenseActiveSet);
  EXPECT_LT((dense.x.back() - results[0].x.back()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Scenario, TimingStatsUseNearestRank) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  const TimingStats t = timing_stats(v);
  EXPECT_DOUBLE_EQ(t.median, 50.5);
  EXPECT_DOUBLE_EQ(t.p99, 99);
  EXPECT_DOUBLE_EQ(t.max, 100);
  EXPECT_DOUBLE_EQ(t.mean, 50.5);
}

TEST(Scenario, NamesRoundTrip) {
  EXPECT_EQ(scenario_from_string("steps"), Scenario::Steps);
  EXPECT_EQ(oracle_mode_from_string("varying"), OracleMode::Varying);
  EXPECT_FALSE(scenario_from_string("loop").has_value());
}

}  // namespace
}  // namespace lbmpc
