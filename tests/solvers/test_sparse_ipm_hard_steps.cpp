// The interior point on the hard steps of the disturbed loop (issue #16): steps at N = 240 where it
// used to end NumericalFailure with the iterate at the optimum (the dual residual stalled at
// 1e-6..1e-5 once barrier weights reached 1e15 and more), and a short disturbed loop through every
// warm-start mode. The reference is auto with the dense active set for the steps with active rows:
// exact active-set answers, no code shared with the interior point.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "lbmpc/auto_solver.hpp"
#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace lbmpc {
namespace {

constexpr WarmStart kWarmStarts[] = {WarmStart::Cold, WarmStart::Shifted, WarmStart::Previous};

std::string data_file(const std::string& name) { return std::string(LBMPC_TEST_DATA_DIR) + "/" + name; }

SolverOptions active_set_reference() {
  SolverOptions options;
  options.kind = SolverKind::Auto;
  options.automatic.constrained = AutoConstrained::DenseActiveSet;
  return options;
}

// The active-set reference's answer to one step.
Solution exact_answer(const Problem& p, const StepData& step) {
  AutoSolver reference;
  EXPECT_TRUE(reference.setup(p, active_set_reference()).ok());
  EXPECT_TRUE(reference.update(step).ok());
  EXPECT_EQ(reference.solve(), SolveStatus::Solved);
  return reference.solution();
}

double max_abs_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// The default starts warm (Shifted); the references here start every solve cold.
IpmSettings cold_settings() {
  IpmSettings settings;
  settings.warm_start = WarmStart::Cold;
  return settings;
}

// A warm solver that started cold must have solved its step as the cold solver did: the same
// iterations, u0 to the bit.
void expect_solved_as_cold(const SparseIpmSolver& warm, const SparseIpmSolver& cold) {
  EXPECT_EQ(warm.info().iterations, cold.info().iterations);
  EXPECT_EQ(max_abs_difference(warm.solution().u0(), cold.solution().u0()), 0.0);
}

// Each file is one recorded step (seed 1) and the step before it, which the warm starts start from.
// Before the fix: k = 257 failed cold and with WarmStart::Previous, k = 910 failed cold.
TEST(SparseIpmHardSteps, SolvesTheStepsAtN240WhereTheDualResidualStalled) {
  const Problem p = quadrotor::problem(240);
  AutoSolver reference;
  ASSERT_TRUE(reference.setup(p, active_set_reference()).ok());
  for (const std::string step_name : {"disturbed_ipm_stall_N240_k257", "disturbed_ipm_stall_N240_k910"}) {
    const StepData step = read_step_file(data_file(step_name + ".json"), p.dims);
    const StepData before = read_step_file(data_file(step_name + "_prev.json"), p.dims);
    ASSERT_TRUE(reference.update(step).ok());
    ASSERT_EQ(reference.solve(), SolveStatus::Solved) << step_name;
    const Solution& exact = reference.solution();
    for (const WarmStart warm_start : kWarmStarts) {
      SCOPED_TRACE(step_name + " warm start " + std::to_string(static_cast<int>(warm_start)));
      IpmSettings settings;
      settings.warm_start = warm_start;
      SparseIpmSolver ipm;
      ASSERT_TRUE(ipm.setup(p, settings).ok());
      if (warm_start != WarmStart::Cold) {
        ASSERT_TRUE(ipm.update(before).ok());
        ASSERT_EQ(ipm.solve(), SolveStatus::Solved);
      }
      ASSERT_TRUE(ipm.update(step).ok());
      ASSERT_EQ(ipm.solve(), SolveStatus::Solved);
      EXPECT_LT(max_abs_difference(ipm.solution().u0(), exact.u0()), 1e-6);
      EXPECT_LT(std::abs(ipm.solution().objective - exact.objective), 1e-9 * (1 + std::abs(exact.objective)));
    }
  }
}

// A warm start only after a solve of at most 8 iterations (issue 38's fourth round): after a
// longer one the active set is moving, and the next solve starts cold. The step before the
// first stall above (k = 256) takes more than 8; a warm solver that solved it must then solve
// k = 257 exactly as a cold solver does (the same iterations, the same u0 to the bit).
TEST(SparseIpmHardSteps, AfterASolveOfMoreThanEightIterationsTheNextStartsCold) {
  const Problem p = quadrotor::problem(240);
  const StepData step = read_step_file(data_file("disturbed_ipm_stall_N240_k257.json"), p.dims);
  const StepData before = read_step_file(data_file("disturbed_ipm_stall_N240_k257_prev.json"), p.dims);
  SparseIpmSolver cold;
  ASSERT_TRUE(cold.setup(p, cold_settings()).ok());
  ASSERT_TRUE(cold.update(step).ok());
  ASSERT_EQ(cold.solve(), SolveStatus::Solved);
  for (const WarmStart warm_start : {WarmStart::Shifted, WarmStart::Previous}) {
    IpmSettings settings;
    settings.warm_start = warm_start;
    SparseIpmSolver warm;
    ASSERT_TRUE(warm.setup(p, settings).ok());
    ASSERT_TRUE(warm.update(before).ok());
    ASSERT_EQ(warm.solve(), SolveStatus::Solved);
    ASSERT_GT(warm.info().iterations, 8);
    ASSERT_TRUE(warm.update(step).ok());
    ASSERT_EQ(warm.solve(), SolveStatus::Solved);
    expect_solved_as_cold(warm, cold);
  }
}

// A gap target out of reach of double precision: the iteration ends (cap or factorisation), and the
// acceptable iterate answers, Solved and exact to the acceptable gap; without an acceptable tier the
// same solve is not Solved.
TEST(SparseIpmHardSteps, AnAcceptableIterateAnswersWhenTheGapTargetIsOutOfReach) {
  const Problem p = quadrotor::problem(240);
  const StepData step = read_step_file(data_file("disturbed_ipm_stall_N240_k910.json"), p.dims);
  const Solution exact = exact_answer(p, step);
  IpmSettings settings;
  settings.eps_mu = 1e-30;
  settings.max_iterations = 40;
  settings.polish = false;  // the acceptable tier alone (polishing would make the answer exact)
  SparseIpmSolver ipm;
  ASSERT_TRUE(ipm.setup(p, settings).ok());
  ASSERT_TRUE(ipm.update(step).ok());
  ASSERT_EQ(ipm.solve(), SolveStatus::Solved);
  EXPECT_LT(ipm.info().iterations, 40 + 1);
  EXPECT_LT(max_abs_difference(ipm.solution().u0(), exact.u0()), 1e-4);
  EXPECT_LT(std::abs(ipm.solution().objective - exact.objective), 1e-9 * (1 + std::abs(exact.objective)));

  settings.eps_mu_acceptable = 1e-30;
  ASSERT_TRUE(ipm.setup(p, settings).ok());
  ASSERT_TRUE(ipm.update(step).ok());
  EXPECT_NE(ipm.solve(), SolveStatus::Solved);
}

// A step with a weakly active row (N = 120, seed 3, k = 1388: slack and multiplier of a row both
// about 1e-6 at the last iterate): the iterate's u0 is off by about that much; polished, the rows
// it finds active are held as equalities and the answer is the active set's, to rounding.
TEST(SparseIpmHardSteps, PolishingGivesTheExactAnswerOnAWeaklyActiveStep) {
  const Problem p = quadrotor::problem(120);
  const StepData step = read_step_file(data_file("disturbed_weakly_active_N120_k1388.json"), p.dims);
  const Solution exact = exact_answer(p, step);
  for (const bool polish : {false, true}) {
    SCOPED_TRACE(polish ? "polished" : "not polished");
    IpmSettings settings;
    settings.polish = polish;
    SparseIpmSolver ipm;
    ASSERT_TRUE(ipm.setup(p, settings).ok());
    ASSERT_TRUE(ipm.update(step).ok());
    ASSERT_EQ(ipm.solve(), SolveStatus::Solved);
    EXPECT_EQ(ipm.info().polished, polish);
    const double u0_error = max_abs_difference(ipm.solution().u0(), exact.u0());
    if (polish) {
      EXPECT_LT(u0_error, 1e-10);
      EXPECT_LT((ipm.solution().u - exact.u).cwiseAbs().maxCoeff(), 1e-9);
      EXPECT_LE(ipm.info().primal_residual, 1e-8);
      EXPECT_LT(std::abs(ipm.solution().objective - exact.objective), 1e-10 * (1 + std::abs(exact.objective)));
    } else {
      EXPECT_GT(u0_error, 1e-7);  // the step still exercises what polishing is for
    }
  }
}

// Polishing never turns a wrong guess into an answer: on steps where the iterate is far from the
// optimum (an iteration cap of 3) the polished point fails the test of Solved and the solve still
// ends MaxIterations, with the best iterate's residuals; and infeasible steps stay infeasible.
TEST(SparseIpmHardSteps, PolishingRejectsAPointThatIsNotOptimal) {
  const Problem p = quadrotor::problem(240);
  const StepData step = read_step_file(data_file("disturbed_ipm_stall_N240_k910.json"), p.dims);
  IpmSettings settings;
  settings.max_iterations = 3;
  SparseIpmSolver ipm;
  ASSERT_TRUE(ipm.setup(p, settings).ok());
  ASSERT_TRUE(ipm.update(step).ok());
  EXPECT_EQ(ipm.solve(), SolveStatus::MaxIterations);
  EXPECT_FALSE(ipm.info().polished);
  EXPECT_GT(ipm.info().dual_residual + ipm.info().primal_residual, 1e-6);

  const Problem p5 = quadrotor::problem(5);
  const StepData infeasible = read_step_file(data_file("disturbed_infeasible_step_N5.json"), p5.dims);
  SparseIpmSolver ipm5;
  ASSERT_TRUE(ipm5.setup(p5).ok());
  ASSERT_TRUE(ipm5.update(infeasible).ok());
  EXPECT_EQ(ipm5.solve(), SolveStatus::PrimalInfeasible);
  EXPECT_FALSE(ipm5.info().polished);
}

// A feasible step: from 2 m down to hover at 1 m, constant oracle.
StepData descent_to_hover(const Problem& p) {
  StepData hover = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(hover);
  hover.x_hat = quadrotor::hover_state(-2.0);
  hover.set_constant_reference(quadrotor::hover_state(-1.0));
  return hover;
}

// Warm starts come from the last solve only: after an infeasible step the next solve starts cold
// (the same iterations and answer as a cold solver), not from the solution before it.
TEST(SparseIpmHardSteps, AWarmStartNeverComesFromBeforeAnUnsolvedStep) {
  const Problem p = quadrotor::problem(5);
  const StepData infeasible = read_step_file(data_file("disturbed_infeasible_step_N5.json"), p.dims);
  const StepData hover = descent_to_hover(p);
  SparseIpmSolver cold;
  ASSERT_TRUE(cold.setup(p, cold_settings()).ok());
  ASSERT_TRUE(cold.update(hover).ok());
  ASSERT_EQ(cold.solve(), SolveStatus::Solved);
  for (const WarmStart warm_start : {WarmStart::Shifted, WarmStart::Previous}) {
    IpmSettings settings;
    settings.warm_start = warm_start;
    SparseIpmSolver warm;
    ASSERT_TRUE(warm.setup(p, settings).ok());
    ASSERT_TRUE(warm.update(hover).ok());
    ASSERT_EQ(warm.solve(), SolveStatus::Solved);
    ASSERT_TRUE(warm.update(infeasible).ok());
    ASSERT_EQ(warm.solve(), SolveStatus::PrimalInfeasible);
    ASSERT_TRUE(warm.update(hover).ok());
    ASSERT_EQ(warm.solve(), SolveStatus::Solved);
    expect_solved_as_cold(warm, cold);
  }
}

// A step of the disturbed loop at N = 5 (seed 2, k = 1827, the one-step terminal set of issue #17)
// with no feasible point, which the dense active set proves. The interior point's iterates do not
// diverge there: from iteration 5 on they stay at a point of least infeasibility, where the
// certificate holds at 1e-4 but never at eps_infeasible (1e-6); before the stall rule every warm
// start ran to the cap (50 iterations, MaxIterations). It must be proved infeasible, early.
TEST(SparseIpmHardSteps, AnInfeasibleStepWhoseIteratesStallIsProvedInfeasible) {
  const Problem p = quadrotor::problem(5);
  const StepData infeasible = read_step_file(data_file("disturbed_infeasible_N5_k1827.json"), p.dims);
  DenseActiveSetSolver dense;
  ASSERT_TRUE(dense.setup(p).ok());
  ASSERT_TRUE(dense.update(infeasible).ok());
  ASSERT_EQ(dense.solve(), SolveStatus::PrimalInfeasible);
  const StepData hover = descent_to_hover(p);
  for (const WarmStart warm_start : kWarmStarts) {
    IpmSettings settings;
    settings.warm_start = warm_start;
    SparseIpmSolver ipm;
    ASSERT_TRUE(ipm.setup(p, settings).ok());
    ASSERT_TRUE(ipm.update(hover).ok());
    ASSERT_EQ(ipm.solve(), SolveStatus::Solved);
    ASSERT_TRUE(ipm.update(infeasible).ok());
    EXPECT_EQ(ipm.solve(), SolveStatus::PrimalInfeasible) << to_string(ipm.info().status);
    EXPECT_LT(ipm.info().iterations, 25) << static_cast<int>(warm_start);
  }
}

// A warm start after an infeasible step tests that step's certificate first (issue 38). The
// disturbed loop at N = 5 (seed 1) leaves its hard problem without a feasible point on two
// stretches (from k = 1223 and from k = 1252, as recorded by `lbmpc scenario`). At every step the
// warm-started interior point must return what the dense active set proves, prove most infeasible
// steps that follow an infeasible one without an iteration (a cold start never does), and solve
// the steps after a stretch as the reference does.
TEST(SparseIpmHardSteps, AnInfeasibleStretchIsProvedByTheLastStepsCertificate) {
  const Problem p = quadrotor::problem(5);
  IpmSettings warm_settings;  // the default, written out: the test is about it
  warm_settings.warm_start = WarmStart::Shifted;
  SparseIpmSolver cold, warm;
  ASSERT_TRUE(cold.setup(p, cold_settings()).ok());
  ASSERT_TRUE(warm.setup(p, warm_settings).ok());
  DenseActiveSetSolver dense;
  ASSERT_TRUE(dense.setup(p).ok());
  int infeasible = 0, after_infeasible = 0, proved_at_once = 0, cold_at_once = 0, mismatches = 0;
  int solved_after_stretch = 0;
  double worst_u0 = 0;
  SolveStatus last = SolveStatus::Solved;
  ScenarioSettings loop;
  loop.scenario = Scenario::Disturbed;
  loop.N = 5;
  loop.steps = 1300;
  loop.seed = 1;
  loop.solver = active_set_reference();
  loop.on_step_data = [&](int, const StepData& step) {
    ASSERT_TRUE(dense.update(step).ok());
    ASSERT_TRUE(cold.update(step).ok());
    ASSERT_TRUE(warm.update(step).ok());
    const SolveStatus truth = dense.solve();
    ASSERT_TRUE(truth == SolveStatus::Solved || truth == SolveStatus::PrimalInfeasible) << to_string(truth);
    const SolveStatus cold_status = cold.solve(), warm_status = warm.solve();
    mismatches += (cold_status != truth) + (warm_status != truth);
    if (truth == SolveStatus::PrimalInfeasible) {
      ++infeasible;
      cold_at_once += cold.info().iterations == 0;
      if (last == SolveStatus::PrimalInfeasible) {
        ++after_infeasible;
        proved_at_once += warm_status == SolveStatus::PrimalInfeasible && warm.info().iterations == 0;
      }
    } else if (warm_status == SolveStatus::Solved) {
      worst_u0 = std::max(worst_u0, max_abs_difference(warm.solution().u0(), dense.solution().u0()));
      solved_after_stretch += last == SolveStatus::PrimalInfeasible;
    }
    last = truth;
  };
  run_scenario(loop);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GE(after_infeasible, 40);
  EXPECT_GE(proved_at_once, 0.9 * after_infeasible) << after_infeasible;
  EXPECT_EQ(cold_at_once, 0) << infeasible;
  EXPECT_GE(solved_after_stretch, 1);
  EXPECT_LT(worst_u0, 1e-6);
}

// The early polish's gates do not grow with the horizon (issue 38): the hover loop's gap is a sum
// over its rows, 8 times as many at N = 240 as at N = 30, and a gap test relative to the objective
// held the polish back for one more iteration there (3.86 against 2.94 a solve). Cold starts,
// the sparse interior point flying the loop.
TEST(SparseIpmHardSteps, TheHoverLoopTakesNoMoreIterationsAtN240ThanAtN30) {
  double mean_iterations[2] = {0, 0};
  const int horizons[2] = {30, 240};
  for (int i = 0; i < 2; ++i) {
    ScenarioSettings loop;
    loop.scenario = Scenario::Hover;
    loop.N = horizons[i];
    loop.steps = 300;
    loop.solver.kind = SolverKind::SparseIpm;
    const ScenarioResult result = run_scenario(loop);
    ASSERT_EQ(result.failures, 0) << horizons[i];
    mean_iterations[i] = result.mean_iterations;
  }
  EXPECT_LE(mean_iterations[1], mean_iterations[0] + 0.25) << mean_iterations[0];
  EXPECT_LE(mean_iterations[0], 3.0);
}

// The cold start is centred (lambda = kColdProduct / s, every product s lambda the same; issue 38's
// fourth round): on the disturbed loop at N = 30 (seed 1, 400 steps, the interior point flying
// it cold) it takes 3.72 iterations a solve, where multipliers of 1 took 4.33.
TEST(SparseIpmHardSteps, TheCentredColdStartTakesFewerIterationsOnTheDisturbedLoop) {
  ScenarioSettings loop;
  loop.scenario = Scenario::Disturbed;
  loop.N = 30;
  loop.steps = 400;
  loop.seed = 1;
  loop.solver.kind = SolverKind::SparseIpm;
  loop.solver.ipm = cold_settings();
  const ScenarioResult result = run_scenario(loop);
  EXPECT_EQ(result.failures, 0);
  EXPECT_LE(result.mean_iterations, 4.0);
  EXPECT_GE(result.mean_iterations, 2.0);  // the loop still has hard steps: not a trivial pass
}

// A short disturbed loop (four target jumps) flown by the active-set reference; every step is also
// solved by the interior point in every warm-start mode, warm starts carried from step to step as
// in flight. Every solve must succeed and agree with the reference.
TEST(SparseIpmHardSteps, ADisturbedLoopIsSolvedInEveryWarmStartModeAndAgreesWithTheActiveSet) {
  constexpr int N = 30;
  const Problem p = quadrotor::problem(N);
  SparseIpmSolver ipm[3];
  for (int i = 0; i < 3; ++i) {
    IpmSettings settings;
    settings.warm_start = kWarmStarts[i];
    ASSERT_TRUE(ipm[i].setup(p, settings).ok());
  }
  AutoSolver reference;
  ASSERT_TRUE(reference.setup(p, active_set_reference()).ok());
  int failures[3] = {0, 0, 0}, reference_failures = 0, steps = 0;
  double worst_u0[3] = {0, 0, 0};
  ScenarioSettings loop;
  loop.scenario = Scenario::Disturbed;
  loop.oracle = OracleMode::Varying;
  loop.N = N;
  loop.steps = 160;
  loop.seed = 3;
  loop.solver = active_set_reference();
  loop.on_step_data = [&](int, const StepData& step) {
    ++steps;
    if (!reference.update(step).ok() || reference.solve() != SolveStatus::Solved) {
      ++reference_failures;
      return;
    }
    for (int i = 0; i < 3; ++i) {
      if (!ipm[i].update(step).ok() || ipm[i].solve() != SolveStatus::Solved) {
        ++failures[i];
        continue;
      }
      worst_u0[i] = std::max(worst_u0[i], max_abs_difference(ipm[i].solution().u0(), reference.solution().u0()));
    }
  };
  const ScenarioResult result = run_scenario(loop);
  EXPECT_EQ(steps, loop.steps);
  EXPECT_EQ(result.failures, 0);
  EXPECT_EQ(reference_failures, 0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(failures[i], 0) << "warm start " << i;
    EXPECT_LT(worst_u0[i], 1e-6) << "warm start " << i;
  }
}

// The early polish and the guarded warm start on a short disturbed loop (four target jumps, the
// varying oracle), against the active-set reference: with the early polish (the default) every
// step is solved as exactly as without it, in fewer iterations; the Shifted warm start takes
// the cold path where the targets jump (the warm point's dual residual is then of the cold one's
// size) and elsewhere needs at most half the cold start's iterations at the median.
TEST(SparseIpmHardSteps, TheEarlyPolishAndTheGuardedWarmStartKeepTheAnswersAndSaveIterations) {
  constexpr int N = 30;
  const Problem p = quadrotor::problem(N);
  enum { kCold, kColdNoEarlyPolish, kShifted, kSolvers };
  SparseIpmSolver ipm[kSolvers];
  for (int i = 0; i < kSolvers; ++i) {
    IpmSettings settings;
    settings.early_polish = i != kColdNoEarlyPolish;
    settings.warm_start = i == kShifted ? WarmStart::Shifted : WarmStart::Cold;
    ASSERT_TRUE(ipm[i].setup(p, settings).ok());
  }
  AutoSolver reference;
  ASSERT_TRUE(reference.setup(p, active_set_reference()).ok());
  int failures[kSolvers] = {}, iterations[kSolvers] = {}, attempts[kSolvers] = {};
  double worst_u0[kSolvers] = {};
  int jumps = 0, jumps_no_worse = 0;
  std::vector<int> cold_elsewhere, warm_elsewhere;
  ScenarioSettings loop;
  loop.scenario = Scenario::Disturbed;
  loop.oracle = OracleMode::Varying;
  loop.N = N;
  loop.steps = 160;
  loop.seed = 2;
  loop.solver = active_set_reference();
  loop.on_step_data = [&](int k, const StepData& step) {
    ASSERT_TRUE(reference.update(step).ok());
    ASSERT_EQ(reference.solve(), SolveStatus::Solved);
    for (int i = 0; i < kSolvers; ++i) {
      if (!ipm[i].update(step).ok() || ipm[i].solve() != SolveStatus::Solved) {
        ++failures[i];
        continue;
      }
      iterations[i] += ipm[i].info().iterations;
      attempts[i] += ipm[i].info().polish_attempts;
      worst_u0[i] = std::max(worst_u0[i], max_abs_difference(ipm[i].solution().u0(), reference.solution().u0()));
    }
    const int cold = ipm[kCold].info().iterations, warm = ipm[kShifted].info().iterations;
    if (k > 0 && k % 40 == 0) {
      ++jumps;
      jumps_no_worse += warm <= cold;
    } else if (k > 0) {
      cold_elsewhere.push_back(cold);
      warm_elsewhere.push_back(warm);
    }
  };
  run_scenario(loop);
  for (int i = 0; i < kSolvers; ++i) {
    EXPECT_EQ(failures[i], 0) << "solver " << i;
    EXPECT_LT(worst_u0[i], 1e-7) << "solver " << i;
  }
  EXPECT_GT(attempts[kCold], 0);
  EXPECT_LT(iterations[kCold], 0.8 * iterations[kColdNoEarlyPolish]);
  EXPECT_EQ(jumps, 3);
  EXPECT_EQ(jumps_no_worse, jumps);
  const auto median = [](std::vector<int> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  EXPECT_LE(2 * median(warm_elsewhere), median(cold_elsewhere));
}

}  // namespace
}  // namespace lbmpc
