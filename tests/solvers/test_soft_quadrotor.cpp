// The soft quadrotor (quadrotor::soft_problem, docs/problem.md): where the hard problem is feasible
// its answer is the hard one; where it is not, every solver still answers, the same answer, and the
// closed loop never falls back; its L1 weight is what the design's sampling suggests.
#include <gtest/gtest.h>

#include <memory>

#include "lbmpc/auto_solver.hpp"
#include "lbmpc/design/soft_weights.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "support/closed_loops.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

std::vector<SolverOptions> all_solvers() {
  std::vector<SolverOptions> solvers(3);
  solvers[0].kind = SolverKind::Auto;
  solvers[1].kind = SolverKind::SparseIpm;
  solvers[2].kind = SolverKind::DenseActiveSet;
  return solvers;
}

// The disturbed loop at N = 5, seed 2: 204 of its 2000 steps are infeasible with the rows hard
// (each flown by the fallback). Soft, all three solvers answer every step, with the same u0.
TEST(SoftQuadrotor, TheDisturbedLoopAtN5NeverFallsBack) {
  ScenarioSettings s;
  s.scenario = Scenario::Disturbed;
  s.N = 5;
  s.steps = 2000;
  s.seed = 2;
  const std::vector<ScenarioResult> hard = run_scenario_with(s, {all_solvers()[0]});
  s.soft = true;
  const std::vector<ScenarioResult> soft = run_scenario_with(s, all_solvers());
  EXPECT_GT(hard[0].fallbacks, 100);
  EXPECT_GT(hard[0].state_violations, 50);
  for (const ScenarioResult& r : soft) {
    SCOPED_TRACE(std::string(to_string(r.solver)));
    EXPECT_EQ(r.failures, 0);
    EXPECT_EQ(r.fallbacks, 0);
    EXPECT_GT(r.softened_steps, 0);
    EXPECT_LT(r.max_u0_difference, 1e-6);
    EXPECT_LT(r.state_violations, hard[0].state_violations);
  }
  EXPECT_EQ(soft[0].handed_over_steps, 0);  // auto answers every step on its Riccati paths
}

// The recorded steps of the hard loop at N = 5 (seed 1: 767 of 2000 infeasible): where the hard
// problem is solved, the soft answer is the hard one to 1e-8 (all three solvers) and nothing is softened; where it is
// infeasible, the soft problem is solved with some slack.
TEST(SoftQuadrotor, TheSoftAnswerIsTheHardOneWhereverTheHardProblemIsFeasible) {
  const int N = 5;
  const std::vector<StepData> steps = test::disturbed_steps(N, 2000, 1);
  for (SolverKind kind : {SolverKind::Auto, SolverKind::SparseIpm, SolverKind::DenseActiveSet}) {
    SCOPED_TRACE(std::string(to_string(kind)));
    SolverOptions options;
    options.kind = kind;
    std::unique_ptr<QpSolver> hard, soft;
    ASSERT_TRUE(make_solver(quadrotor::problem(N), options, hard).ok());
    ASSERT_TRUE(make_solver(quadrotor::soft_problem(N), options, soft).ok());
    int feasible = 0, infeasible = 0, differ = 0, unsolved = 0;
    double worst = 0;
    for (const StepData& step : steps) {
      ASSERT_TRUE(hard->update(step).ok());
      ASSERT_TRUE(soft->update(step).ok());
      const bool solved = hard->solve() == SolveStatus::Solved;
      unsolved += soft->solve() != SolveStatus::Solved;
      if (solved) {
        ++feasible;
        worst = std::max(worst, test::relative_difference(soft->solution().u0(), hard->solution().u0()));
        differ += soft->info().softened;
      } else {
        ++infeasible;
        differ += !soft->info().softened;
      }
    }
    EXPECT_EQ(unsolved, 0);
    EXPECT_GT(infeasible, 500);
    EXPECT_GT(feasible, 1000);
    EXPECT_EQ(differ, 0);
    EXPECT_LT(worst, 1e-8);
    RecordProperty(std::string(to_string(kind)) + "_largest_u0_difference", test::format_number(worst));
  }
}

// The steps the hard loop at N = 5 visits (seeds 2 and 4: its fallback flies 204 and 52 of them, the states
// drift to where stage 0's position rows, which no input moves, are violated): auto's Riccati
// active set answers every soft step itself, capping the rows no input moves and uncapping those
// its hot start shifted onto such a state once they hold, with the dense solver's u0.
TEST(SoftQuadrotor, TheRiccatiActiveSetAnswersEveryStepOfTheHardLoopsStates) {
  const int N = 5;
  const Problem p = quadrotor::soft_problem(N);
  for (unsigned seed : {2u, 4u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const std::vector<StepData> steps = test::disturbed_steps(N, 2000, seed);
    AutoSolver automatic;
    ASSERT_TRUE(automatic.setup(p, SolverOptions{}).ok());
    SolverOptions dense_options;
    dense_options.kind = SolverKind::DenseActiveSet;
    std::unique_ptr<QpSolver> dense;
    ASSERT_TRUE(make_solver(p, dense_options, dense).ok());
    int handed_over = 0, softened = 0;
    double worst = 0;
    for (const StepData& step : steps) {
      ASSERT_TRUE(automatic.update(step).ok());
      ASSERT_TRUE(dense->update(step).ok());
      ASSERT_EQ(automatic.solve(), SolveStatus::Solved);
      ASSERT_EQ(dense->solve(), SolveStatus::Solved);
      handed_over += automatic.last_path() != AutoPath::Unconstrained && automatic.last_path() != AutoPath::RiccatiActiveSet;
      softened += automatic.info().softened;
      worst = std::max(worst, test::relative_difference(automatic.solution().u0(), dense->solution().u0()));
    }
    EXPECT_EQ(handed_over, 0);
    EXPECT_GT(softened, 10);
    EXPECT_LT(worst, 1e-6);
  }
}

// quadrotor::kSoftL1 is the design's suggestion (ten times the 90th percentile of the sampled
// multipliers where a state or terminal row binds) for the built-in problem at N = 5, and the
// penalty it gives is exact on the samples.
TEST(SoftQuadrotor, TheBuiltInWeightIsTheDesignsSuggestion) {
  design::SoftWeightSettings settings;
  settings.samples = 5000;
  const design::SoftWeightSuggestion s = design::suggest_soft_weight(quadrotor::problem(5), settings);
  EXPECT_GT(s.solved, 200);
  EXPECT_GT(s.binding, 20);
  EXPECT_GT(quadrotor::kSoftL1, 0.5 * s.l1);
  EXPECT_LT(quadrotor::kSoftL1, 2.0 * s.l1);
  EXPECT_GE(s.exact_fraction, 0.99);
  EXPECT_GE(s.largest_multiplier, s.p90_multiplier);
  EXPECT_EQ(quadrotor::kSoftL2, 0.0);
  const Problem p = quadrotor::soft_problem(5);
  EXPECT_EQ(p.soft_row_count(), 5 * 20 + 30);  // every state row, the 30 terminal rows on the state
  EXPECT_TRUE(p.validate().ok());
}

}  // namespace
}  // namespace lbmpc
