// The automatic solver: its unconstrained path against an independent dense solve of the
// equality-only problem, its answers against cvxopt references and the sparse interior point along
// the closed loops, its factorisation cache, its theta search, and its calibration.
#include <gtest/gtest.h>

#include <cmath>

#include "lbmpc/auto_solver.hpp"
#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "support/closed_loops.hpp"
#include "support/crafted_problems.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

SolverOptions auto_options(AutoConstrained constrained = AutoConstrained::SparseIpm) {
  SolverOptions options;
  options.kind = SolverKind::Auto;
  options.automatic.constrained = constrained;
  return options;
}

// Largest violation of the terminal rows F_xTheta xb_j + F_theta theta <= f_xTheta.
double terminal_violation(const Problem& p, const Solution& sol) {
  const Eigen::VectorXd rows =
      p.terminal.F_xTheta * sol.xb.col(p.dims.j - 1) + p.terminal.F_theta * sol.theta - p.terminal.f_xTheta;
  return rows.size() ? rows.maxCoeff() : -1.0;
}

TEST(AutoSolver, UnconstrainedPathMatchesADenseSolveOfTheEqualityOnlyProblem) {
  // Random sizes take the dynamic-size path; nothing is active, so the unconstrained minimiser is
  // the QP's optimum, and test::unconstrained_inputs computes it independently (dense KKT).
  struct Size { int n, m, N, j; };
  for (const Size size : {Size{5, 2, 8, 3}, Size{4, 1, 12, 12}, Size{7, 3, 3, 1}}) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const Problem p = test::random_loose_problem(size.n, size.m, size.N, size.j, seed);
      const StepData step = test::random_step(p, seed + 10);
      AutoSolver solver;
      ASSERT_TRUE(solver.setup(p, auto_options()).ok());
      ASSERT_TRUE(solver.update(step).ok());
      ASSERT_EQ(solver.solve(), SolveStatus::Solved);
      EXPECT_EQ(solver.last_path(), AutoPath::Unconstrained) << "n " << size.n << " seed " << seed;
      const Eigen::MatrixXd u = test::unconstrained_inputs(p, step);
      EXPECT_LT(test::relative_difference(solver.solution().u, u), 1e-9) << "n " << size.n << " seed " << seed;
      EXPECT_LE(test::max_constraint_violation(p, step, solver.solution()), 0.0);
      EXPECT_EQ(solver.info().iterations, 0);

      // the interior point on the same QP: same inputs, predictions and objective
      SparseIpmSolver ipm;
      ASSERT_TRUE(ipm.setup(p).ok());
      ASSERT_TRUE(ipm.update(step).ok());
      ASSERT_EQ(ipm.solve(), SolveStatus::Solved);
      const Solution& a = solver.solution();
      const Solution& b = ipm.solution();
      EXPECT_LT(test::relative_difference(a.c, b.c), 1e-6);
      EXPECT_LT(test::relative_difference(a.xt, b.xt), 1e-6);
      EXPECT_LT(test::relative_difference(a.xb, b.xb), 1e-6);
      EXPECT_NEAR(a.objective, b.objective, 1e-6 * std::max(1.0, std::abs(b.objective)));
      EXPECT_EQ(solver.info().objective, a.objective);
    }
  }
}

TEST(AutoSolver, AgreesWithCvxoptReferencesWithEitherConstrainedSolver) {
  int all_drops = 0;
  for (const char* set : {"random", "quad"}) {
    for (AutoConstrained constrained : {AutoConstrained::SparseIpm, AutoConstrained::DenseActiveSet}) {
      int unconstrained = 0, riccati = 0, terminal = 0, drops = 0;
      for (const auto& ref : test::load_reference_cases(set)) {
        if (ref.status != "solved") continue;
        AutoSolver solver;
        ASSERT_TRUE(solver.setup(ref.problem, auto_options(constrained)).ok()) << ref.name;
        ASSERT_TRUE(solver.update(ref.step).ok()) << ref.name;
        ASSERT_EQ(solver.solve(), SolveStatus::Solved) << ref.name;
        const Solution& sol = solver.solution();
        EXPECT_LT(test::relative_difference(sol.c, ref.c), 1e-6) << ref.name;
        EXPECT_NEAR(sol.objective, ref.objective, 1e-6 * std::max(1.0, std::abs(ref.objective))) << ref.name;
        EXPECT_LT(test::max_constraint_violation(ref.problem, ref.step, sol), 1e-7) << ref.name;
        if (solver.last_path() == AutoPath::Unconstrained) ++unconstrained;
        if (solver.last_path() == AutoPath::RiccatiActiveSet) ++riccati;
        if (solver.last_path() == AutoPath::RiccatiActiveSet) drops += solver.riccati_drops();
        // binding terminal rows are kept in the Riccati working set with theta, no hand-over
        EXPECT_EQ(solver.riccati_outcome(), RiccatiOutcome::Solved) << ref.name;
        if (solver.riccati_stats().active_terminal_rows > 0) ++terminal;
      }
      // every Riccati path is exercised by the reference sets: unconstrained, stage rows active,
      // terminal rows active with theta in the working set (random cases; the quadrotor's
      // terminal set never binds in them)
      if (std::string(set) == "random") EXPECT_GT(terminal, 0) << set;
      EXPECT_GT(riccati, 0) << set;
      RecordProperty(std::string("drops_") + set, drops);
      if (std::string(set) == "quad") EXPECT_GT(unconstrained, 0) << set;
    }
  }
}

TEST(AutoSolver, RiccatiActiveSetSolvesLongSaturations) {
  // Braking from 1.5-2.9 m/s at most 1 m/s^2 saturates the input for most of the 30 stages
  // while the reference pulls the other way; the dual method adds (and drops) many rows. With
  // enough changes allowed it must finish on its own and agree with both other solvers; with
  // too few it must hand over and still give the same answer. The terminal set is widened so
  // that only stage rows bind (binding terminal rows are left to the constrained solver, below).
  // One row at a time (no batch start) the changes are exactly the adds and drops; with the batch
  // start most rows join at once, and the answer is the same.
  Problem p = test::double_integrator();
  p.terminal.f_xTheta.array() += 100.0;
  for (double v : {1.5, 2.5, 2.9}) {
    const StepData step = test::double_integrator_step(p, -4, v, 4);
    SolverOptions generous = auto_options();
    generous.automatic.max_riccati_changes = 1000;
    generous.automatic.riccati_batch_rows = 0;
    SolverOptions stingy = generous;
    stingy.automatic.max_riccati_changes = 3;
    SolverOptions batched = generous;
    batched.automatic.riccati_batch_rows = SolverOptions{}.automatic.riccati_batch_rows;
    AutoSolver riccati, handed_over, batch;
    ASSERT_TRUE(riccati.setup(p, generous).ok());
    ASSERT_TRUE(handed_over.setup(p, stingy).ok());
    ASSERT_TRUE(batch.setup(p, batched).ok());
    SparseIpmSolver ipm;
    DenseActiveSetSolver dense;
    ASSERT_TRUE(ipm.setup(p).ok());
    ASSERT_TRUE(dense.setup(p).ok());
    for (QpSolver* solver : std::initializer_list<QpSolver*>{&riccati, &handed_over, &batch, &ipm, &dense}) {
      ASSERT_TRUE(solver->update(step).ok());
      ASSERT_EQ(solver->solve(), SolveStatus::Solved) << v;
    }
    EXPECT_EQ(riccati.last_path(), AutoPath::RiccatiActiveSet) << v << " outcome " << static_cast<int>(riccati.riccati_outcome());
    EXPECT_GT(riccati.info().iterations, 10) << v;
    EXPECT_EQ(riccati.riccati_stats().batch_rows, 0) << v;
    EXPECT_EQ(handed_over.last_path(), AutoPath::SparseIpm) << v;
    EXPECT_EQ(handed_over.riccati_outcome(), RiccatiOutcome::TooManyChanges) << v;
    // the rows active at the end are the rows added minus those dropped
    int active = 0;
    for (int i = 0; i < p.dims.N; ++i)
      for (Eigen::Index r = 0; r < p.stages[i].fu.size(); ++r)
        active += (p.stages[i].Fu.row(r) * riccati.solution().u.col(i))(0) > p.stages[i].fu(r) - 1e-9;
    EXPECT_EQ(riccati.info().iterations, active + 2 * riccati.riccati_drops()) << v;  // changes = adds + drops
    EXPECT_EQ(batch.last_path(), AutoPath::RiccatiActiveSet) << v;
    EXPECT_GT(batch.riccati_stats().batch_rows, active / 2) << v;
    EXPECT_LT(batch.info().iterations, riccati.info().iterations / 2) << v;
    EXPECT_EQ(batch.riccati_stats().active_rows, active) << v;
    for (const QpSolver* solver : std::initializer_list<const QpSolver*>{&riccati, &handed_over, &batch}) {
      EXPECT_LT(test::relative_difference(solver->solution().c, dense.solution().c), 1e-7) << v;
      EXPECT_LT(test::relative_difference(solver->solution().c, ipm.solution().c), 1e-6) << v;
      EXPECT_LT(test::max_constraint_violation(p, step, solver->solution()), 1e-7) << v;
      EXPECT_NEAR(solver->solution().objective, dense.solution().objective,
                  1e-8 * std::max(1.0, std::abs(dense.solution().objective))) << v;
    }
  }
}

TEST(AutoSolver, KeepsThetaInTheWorkingSetWhenTerminalRowsBind) {
  // Braking to a stop inside the double integrator's terminal set: its rows bind, so no theta fits
  // the stage rows' solution; the terminal rows join the working set with theta (proximal rounds)
  // and the answer must be the interior point's, with no hand-over.
  const Problem p = test::double_integrator();
  const StepData step = test::double_integrator_step(p, -4, 2.5, 4);
  AutoSolver solver;
  SparseIpmSolver ipm;
  DenseActiveSetSolver dense;
  ASSERT_TRUE(solver.setup(p, auto_options()).ok());
  ASSERT_TRUE(ipm.setup(p).ok());
  ASSERT_TRUE(dense.setup(p).ok());
  for (QpSolver* s : std::initializer_list<QpSolver*>{&solver, &ipm, &dense}) {
    ASSERT_TRUE(s->update(step).ok());
    ASSERT_EQ(s->solve(), SolveStatus::Solved);
  }
  EXPECT_EQ(solver.riccati_outcome(), RiccatiOutcome::Solved);
  EXPECT_EQ(solver.last_path(), AutoPath::RiccatiActiveSet);
  EXPECT_GT(solver.riccati_stats().active_terminal_rows, 0);
  EXPECT_GT(solver.riccati_stats().theta_rounds, 0);
  EXPECT_LT(test::relative_difference(solver.solution().c, ipm.solution().c), 1e-6);
  EXPECT_LT(test::relative_difference(solver.solution().c, dense.solution().c), 1e-7);
  EXPECT_NEAR(solver.solution().objective, dense.solution().objective,
              1e-8 * std::max(1.0, std::abs(dense.solution().objective)));
  EXPECT_LT(test::max_constraint_violation(p, step, solver.solution()), 1e-7);
  EXPECT_LT(terminal_violation(p, solver.solution()), 1e-7);
  // the same step again: the hot start begins from that working set and needs no change
  ASSERT_TRUE(solver.update(step).ok());
  ASSERT_EQ(solver.solve(), SolveStatus::Solved);
  EXPECT_GT(solver.riccati_stats().hot_start_rows, 0);
  EXPECT_LT(test::relative_difference(solver.solution().c, dense.solution().c), 1e-7);
}

TEST(AutoSolver, AgreesWithTheSparseSolverAlongTheClosedLoops) {
  struct Case { Scenario scenario; OracleMode oracle; };
  for (const Case c : {Case{Scenario::Hover, OracleMode::Constant}, Case{Scenario::Hover, OracleMode::Varying},
                       Case{Scenario::Steps, OracleMode::Constant}, Case{Scenario::Steps, OracleMode::Varying}}) {
    for (int N : {5, 30}) {
      ScenarioSettings settings;
      settings.scenario = c.scenario;
      settings.oracle = c.oracle;
      settings.N = N;
      settings.steps = 400;
      SolverOptions ipm;
      const auto results = run_scenario_with(settings, {ipm, auto_options(AutoConstrained::Calibrate)});
      const ScenarioResult& a = results[1];
      const std::string label = std::string(to_string(c.scenario)) + " " + std::string(to_string(c.oracle)) +
                                " N = " + std::to_string(N);
      EXPECT_EQ(a.failures, 0) << label;
      EXPECT_LT(a.max_u0_difference, 1e-6) << label;
      EXPECT_EQ(a.input_violations, 0) << label;
    }
  }
}

TEST(AutoSolver, SolvesTheHardStepsOfTheDisturbedLoopOnTheRiccatiPaths) {
  // After each target jump many rows turn active at once. The hot-started Riccati active set must
  // answer every step itself (no hand-over), agree with the dense active set, and need fewer
  // working-set changes than the same method started from an empty working set; so must the batch
  // start, which at the jumps lets the violated rows join at once: fewer changes again than the
  // hot start with rows joining one at a time.
  const int N = 30;
  const std::vector<StepData> steps = test::disturbed_steps(N, 130, 1);
  const Problem p = quadrotor::problem(N);
  SolverOptions hot = auto_options(), cold = auto_options(), batch = auto_options();
  hot.automatic.riccati_batch_rows = cold.automatic.riccati_batch_rows = 0;
  cold.automatic.riccati_hot_start = false;
  AutoSolver with_hot_start, without, batched;
  DenseActiveSetSolver dense;
  ASSERT_TRUE(with_hot_start.setup(p, hot).ok());
  ASSERT_TRUE(without.setup(p, cold).ok());
  ASSERT_TRUE(batched.setup(p, batch).ok());
  ASSERT_TRUE(dense.setup(p).ok());
  long changes_hot = 0, changes_cold = 0, changes_batched = 0, hot_rows = 0, batch_rows = 0;
  int most_active = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    for (QpSolver* s : std::initializer_list<QpSolver*>{&with_hot_start, &without, &batched, &dense}) {
      ASSERT_TRUE(s->update(steps[k]).ok());
      ASSERT_EQ(s->solve(), SolveStatus::Solved) << k;
    }
    changes_batched += batched.riccati_stats().changes;
    batch_rows += batched.riccati_stats().batch_rows;
    EXPECT_EQ(with_hot_start.riccati_stats().batch_rows, 0);
    for (const AutoSolver* s : {&with_hot_start, &without, &batched}) {
      EXPECT_EQ(s->riccati_outcome(), RiccatiOutcome::Solved) << k;
      const double scale = 1.0 + dense.solution().u.cwiseAbs().maxCoeff();
      EXPECT_LT((s->solution().u - dense.solution().u).cwiseAbs().maxCoeff(), 1e-7 * scale) << k;
      EXPECT_LT(test::max_constraint_violation(p, steps[k], s->solution()), 1e-7) << k;
    }
    changes_hot += with_hot_start.riccati_stats().changes;
    changes_cold += without.riccati_stats().changes;
    hot_rows += with_hot_start.riccati_stats().hot_start_rows;
    EXPECT_EQ(without.riccati_stats().hot_start_rows, 0);
    most_active = std::max(most_active, with_hot_start.riccati_stats().active_rows);
  }
  EXPECT_GT(most_active, 20);  // the jumps are hard: many rows active at once
  EXPECT_GT(hot_rows, 0);
  EXPECT_LT(changes_hot, changes_cold / 3) << changes_hot << " vs " << changes_cold;
  EXPECT_GT(batch_rows, 20);
  EXPECT_LT(changes_batched, changes_hot / 2) << changes_batched << " vs " << changes_hot;
  RecordProperty("changes_batch_start", static_cast<int>(changes_batched));
  RecordProperty("changes_hot_start", static_cast<int>(changes_hot));
  RecordProperty("changes_cold_start", static_cast<int>(changes_cold));
}

TEST(AutoSolver, HandsOverWhenTheWorkingSetOverflows) {
  // A working set of 4 rows cannot hold a jump's active set: the step must go to the interior
  // point (never a write past the workspace) and still give the dense solver's answer.
  const int N = 30;
  const std::vector<StepData> steps = test::disturbed_steps(N, 41, 2);
  const Problem p = quadrotor::problem(N);
  SolverOptions small = auto_options();
  small.automatic.max_riccati_working_set = 4;
  AutoSolver solver;
  DenseActiveSetSolver dense;
  ASSERT_TRUE(solver.setup(p, small).ok());
  ASSERT_TRUE(dense.setup(p).ok());
  int full = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    for (QpSolver* s : std::initializer_list<QpSolver*>{&solver, &dense}) {
      ASSERT_TRUE(s->update(steps[k]).ok());
      ASSERT_EQ(s->solve(), SolveStatus::Solved) << k;
    }
    full += solver.riccati_outcome() == RiccatiOutcome::WorkingSetFull;
    EXPECT_LT(test::relative_difference(solver.solution().u, dense.solution().u), 1e-6) << k;
  }
  EXPECT_GT(full, 0);
}

TEST(AutoSolver, NeverCallsAnInfeasibleStepSolved) {
  // Step 1223 of the disturbed loop at N = 5 (seed 1): the short horizon has let the vehicle run
  // too fast to stop inside the position box, and no (c, theta) satisfies the rows. On the way
  // there the proximal terms made the Riccati working set lose accuracy; the final check must
  // catch that and hand the step over, so that auto says PrimalInfeasible as the others do.
  const Problem p = quadrotor::problem(5);
  const StepData step = read_step_file(std::string(LBMPC_TEST_DATA_DIR) + "/disturbed_infeasible_step_N5.json", p.dims);
  for (AutoConstrained constrained : {AutoConstrained::SparseIpm, AutoConstrained::DenseActiveSet}) {
    AutoSolver solver;
    ASSERT_TRUE(solver.setup(p, auto_options(constrained)).ok());
    ASSERT_TRUE(solver.update(step).ok());
    EXPECT_EQ(solver.solve(), SolveStatus::PrimalInfeasible);
    EXPECT_NE(solver.riccati_outcome(), RiccatiOutcome::Solved);
  }
  SparseIpmSolver ipm;
  DenseActiveSetSolver dense;
  ASSERT_TRUE(ipm.setup(p).ok());
  ASSERT_TRUE(dense.setup(p).ok());
  for (QpSolver* s : std::initializer_list<QpSolver*>{&ipm, &dense}) {
    ASSERT_TRUE(s->update(step).ok());
    EXPECT_EQ(s->solve(), SolveStatus::PrimalInfeasible);
  }
}

TEST(AutoSolver, TakesTheUnconstrainedPathNearHoverAndTheRiccatiActiveSetWhenRollSaturates) {
  const Problem p = quadrotor::problem(30);
  AutoSolver solver;
  ASSERT_TRUE(solver.setup(p, auto_options()).ok());
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  Eigen::VectorXd hold = quadrotor::hover_state(-1.0), left = hold;
  left(4) = -1.0;
  Eigen::VectorXd x = hold;
  int saturated_steps = 0, unconstrained_after_saturation = 0;
  for (int k = 0; k < 160; ++k) {
    test::set_steps_reference(step, k, left, hold);
    step.x_hat = x;
    ASSERT_TRUE(solver.update(step).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved) << k;
    if (solver.last_path() != AutoPath::Unconstrained) {
      ++saturated_steps;
      EXPECT_EQ(solver.last_path(), AutoPath::RiccatiActiveSet) << k;  // no hand-over needed
      // rows added, or the shifted working set of the last step was already the right one
      EXPECT_GT(solver.info().iterations + solver.riccati_stats().hot_start_rows, 0) << k;
    } else if (saturated_steps > 0) {
      ++unconstrained_after_saturation;
      EXPECT_LE(terminal_violation(p, solver.solution()), 0.0) << k;
    }
    x = p.A * x + p.B * solver.solution().u0() + p.s;
  }
  EXPECT_GT(saturated_steps, 0);
  EXPECT_GT(unconstrained_after_saturation, 50);  // back to the cheap path once the move is done
  EXPECT_EQ(solver.unconstrained_solves() + solver.constrained_solves(), 160);
  // constant oracle: one Riccati factorisation for the whole run
  EXPECT_EQ(solver.unconstrained_factorizations(), 1);
}

TEST(AutoSolver, RefactorsOnlyWhenTheOracleChanges) {
  const Problem p = quadrotor::problem(10);
  AutoSolver solver;
  ASSERT_TRUE(solver.setup(p, auto_options()).ok());
  StepData base = StepData::zeros(p.dims), step = base;
  quadrotor::set_constant_oracle(base);
  step = base;
  step.x_hat = quadrotor::hover_state(-1.0);
  step.set_constant_reference(quadrotor::hover_state(-1.0));
  for (int k = 0; k < 20; ++k) {
    if (k >= 10) test::set_varying_oracle(step, base, k);
    step.x_hat(8) = -1.0 + 0.001 * k;  // the state moves every step; the factorisation does not care
    ASSERT_TRUE(solver.update(step).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved);
    EXPECT_EQ(solver.last_path(), AutoPath::Unconstrained) << k;
    EXPECT_EQ(solver.unconstrained_factorizations(), k < 10 ? 1 : k - 8) << k;
    // and the cached factorisation gives the answer a fresh solver computes
    AutoSolver fresh;
    ASSERT_TRUE(fresh.setup(p, auto_options()).ok());
    ASSERT_TRUE(fresh.update(step).ok());
    ASSERT_EQ(fresh.solve(), SolveStatus::Solved);
    EXPECT_LT(test::relative_difference(solver.solution().u, fresh.solution().u), 1e-12) << k;
  }
}

TEST(AutoSolver, FindsAThetaInsideTheTerminalSetWhateverTheCandidate) {
  const Problem p = quadrotor::problem(5);
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  step.x_hat = quadrotor::hover_state(-1.0);
  step.x_hat(8) = -1.05;
  step.set_constant_reference(quadrotor::hover_state(-1.0));
  AutoSolver solver;
  ASSERT_TRUE(solver.setup(p, auto_options()).ok());
  // no candidate (first solve, and after reset_warm_start): the barrier search must find one
  for (int round = 0; round < 2; ++round) {
    ASSERT_TRUE(solver.update(step).ok());
    ASSERT_EQ(solver.solve(), SolveStatus::Solved);
    ASSERT_EQ(solver.last_path(), AutoPath::Unconstrained);
    EXPECT_LT(terminal_violation(p, solver.solution()), 0.0);  // strictly inside: margin for later steps
    solver.reset_warm_start();
  }
}

StepData hover_step(const Problem& p, double z) {
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  step.x_hat = quadrotor::hover_state(z);
  step.set_constant_reference(quadrotor::hover_state(-1.0));
  return step;
}

void expect_consistent(const AutoCalibration& a) {
  EXPECT_TRUE(a.dense_available);
  EXPECT_GT(a.sparse_ipm_us, 0);
  EXPECT_GT(a.dense_refactor_us, 0);
  EXPECT_GT(a.dense_cached_us, 0);
  // dense is chosen only when it measured at most dense_preference x the interior point's time
  EXPECT_EQ(a.dense_when_oracle_changes, a.dense_refactor_us <= 0.7 * a.sparse_ipm_us);
  EXPECT_EQ(a.dense_when_oracle_constant, a.dense_cached_us <= 0.7 * a.sparse_ipm_us);
}

TEST(AutoSolver, CalibrationMeasuresAndChooses) {
  const Problem p = quadrotor::problem(5);
  const StepData step = hover_step(p, -1.5);
  AutoSolver at_setup;
  ASSERT_TRUE(at_setup.setup(p, auto_options(AutoConstrained::Calibrate), &step).ok());
  expect_consistent(at_setup.calibration());

  // without a calibration step it runs at the first update
  AutoSolver lazy;
  ASSERT_TRUE(lazy.setup(p, auto_options(AutoConstrained::Calibrate)).ok());
  EXPECT_EQ(lazy.calibration().sparse_ipm_us, 0);
  ASSERT_TRUE(lazy.update(step).ok());
  expect_consistent(lazy.calibration());
  ASSERT_EQ(lazy.solve(), SolveStatus::Solved);

  // an infeasible step (x_hat = 0 is on the ground, below the box) cannot calibrate; the next
  // feasible step does
  AutoSolver retried;
  const StepData zero = StepData::zeros(p.dims);
  ASSERT_TRUE(retried.setup(p, auto_options(AutoConstrained::Calibrate), &zero).ok());
  EXPECT_FALSE(retried.calibration().dense_available);
  ASSERT_TRUE(retried.update(step).ok());
  expect_consistent(retried.calibration());

  // N m = 360 > max_dense_variables = 300: no dense solver, nothing to calibrate
  AutoSolver long_horizon;
  SolverOptions options = auto_options(AutoConstrained::Calibrate);
  options.automatic.max_dense_variables = 300;
  const Problem p120 = quadrotor::problem(120);
  ASSERT_TRUE(long_horizon.setup(p120, options).ok());
  ASSERT_TRUE(long_horizon.update(hover_step(p120, -1.5)).ok());
  EXPECT_FALSE(long_horizon.calibration().dense_available);
  EXPECT_EQ(long_horizon.calibration().sparse_ipm_us, 0);
  ASSERT_EQ(long_horizon.solve(), SolveStatus::Solved);
  EXPECT_NE(long_horizon.last_path(), AutoPath::DenseActiveSet);

  // a calibration step of the wrong size is an error naming its field
  StepData wrong = StepData::zeros(quadrotor::problem(6).dims);
  AutoSolver bad;
  const Error e = bad.setup(p, auto_options(AutoConstrained::Calibrate), &wrong);
  EXPECT_FALSE(e.ok());
  EXPECT_NE(e.message.find("xstar"), std::string::npos) << e.message;
}

TEST(AutoSolver, WithoutTheUnconstrainedPathItIsTheConstrainedSolver) {
  const Problem p = quadrotor::problem(5);
  const StepData step = hover_step(p, -1.0);
  SolverOptions options = auto_options(AutoConstrained::DenseActiveSet);
  options.automatic.unconstrained_first = false;
  AutoSolver solver;
  ASSERT_TRUE(solver.setup(p, options).ok());
  ASSERT_TRUE(solver.update(step).ok());
  ASSERT_EQ(solver.solve(), SolveStatus::Solved);
  EXPECT_EQ(solver.last_path(), AutoPath::DenseActiveSet);
  EXPECT_EQ(solver.unconstrained_factorizations(), 0);
}

// Auto's interior point starts warm (its default, Shifted) only on a hand-over that follows a
// hand-over: its last solution is then the last step's. After a step that a Riccati path answered,
// that solution is older, and the hand-over starts cold (issue 38). Checked against a second
// interior point fed the same hand-overs, reset where a Riccati path answered in between: the same
// statuses, iterations and u0 to the bit. Two loops: the disturbed one at N = 5 (infeasible
// stretches, proved by the last step's certificate), and steps with no Riccati change allowed (every
// step with an active row handed over; between them, unconstrained steps). On these two loops an
// interior point that is not reset gives the same answers too (the warm start's guard refuses the
// older solution): the reset makes the rule hold where the guard would not.
TEST(AutoSolver, TheInteriorPointStartsWarmOnlyAfterAHandOverOfTheStepBefore) {
  struct Case { Scenario scenario; int N; int steps; int max_riccati_changes; };
  for (const Case c : {Case{Scenario::Disturbed, 5, 1300, 200}, Case{Scenario::Steps, 10, 320, 0}}) {
    const Problem p = quadrotor::problem(c.N);
    SolverOptions options = auto_options();
    options.automatic.max_riccati_changes = c.max_riccati_changes;
    AutoSolver solver;
    ASSERT_TRUE(solver.setup(p, options).ok());
    IpmSettings cold_settings;
    cold_settings.warm_start = WarmStart::Cold;
    SparseIpmSolver mirror, cold;
    ASSERT_TRUE(mirror.setup(p).ok());
    ASSERT_TRUE(cold.setup(p, cold_settings).ok());
    bool last_handed_over = false;
    int after_riccati = 0, after_hand_over = 0, warm_saved = 0;
    ScenarioSettings loop;
    loop.scenario = c.scenario;
    loop.N = c.N;
    loop.steps = c.steps;
    loop.seed = 1;
    loop.solver = options;  // the flight itself without a timed calibration: the same steps every run
    loop.on_step_data = [&](int k, const StepData& step) {
      ASSERT_TRUE(solver.update(step).ok());
      const SolveStatus status = solver.solve();
      const bool handed_over = solver.last_path() == AutoPath::SparseIpm;
      if (handed_over) {
        if (!last_handed_over) mirror.reset_warm_start();
        ASSERT_TRUE(mirror.update(step).ok());
        ASSERT_TRUE(cold.update(step).ok());
        EXPECT_EQ(mirror.solve(), status) << k;
        (void)cold.solve();
        EXPECT_EQ(solver.info().iterations, mirror.info().iterations) << k;
        if (status == SolveStatus::Solved)
          EXPECT_EQ((solver.solution().u0() - mirror.solution().u0()).cwiseAbs().maxCoeff(), 0.0) << k;
        if (last_handed_over) {
          ++after_hand_over;
          warm_saved += mirror.info().iterations < cold.info().iterations;
        } else {
          ++after_riccati;
          EXPECT_EQ(solver.info().iterations, cold.info().iterations) << k;  // a cold start
        }
      }
      last_handed_over = handed_over;
    };
    run_scenario(loop);
    EXPECT_GE(after_riccati, 2) << c.N;
    EXPECT_GE(after_hand_over, 10) << c.N;
    EXPECT_GE(warm_saved, after_hand_over / 2) << c.N << " " << after_hand_over;  // the warm start is used
  }
}

// The reset step by step: an infeasible step twice (handed over; the second time the interior
// point's certificate from the first proves it without an iteration), a hover step (answered by
// a Riccati path), the infeasible step again. Without the reset, the first step's certificate
// would prove that last one at once too; with it, the interior point solves it as from cold.
TEST(AutoSolver, AStepAnsweredByTheRiccatiPathsEndsTheInteriorPointsWarmStart) {
  const Problem p = quadrotor::problem(5);
  const StepData infeasible =
      read_step_file(std::string(LBMPC_TEST_DATA_DIR) + "/disturbed_infeasible_step_N5.json", p.dims);
  const StepData hover = hover_step(p, -1.5);
  IpmSettings cold_settings;
  cold_settings.warm_start = WarmStart::Cold;
  SparseIpmSolver cold;
  ASSERT_TRUE(cold.setup(p, cold_settings).ok());
  ASSERT_TRUE(cold.update(infeasible).ok());
  ASSERT_EQ(cold.solve(), SolveStatus::PrimalInfeasible);
  ASSERT_GT(cold.info().iterations, 0);
  AutoSolver solver;
  ASSERT_TRUE(solver.setup(p, auto_options()).ok());
  const auto solve = [&](const StepData& step) {
    EXPECT_TRUE(solver.update(step).ok());
    return solver.solve();
  };
  ASSERT_EQ(solve(infeasible), SolveStatus::PrimalInfeasible);
  EXPECT_EQ(solver.last_path(), AutoPath::SparseIpm);
  EXPECT_EQ(solver.info().iterations, cold.info().iterations);
  ASSERT_EQ(solve(infeasible), SolveStatus::PrimalInfeasible);
  EXPECT_EQ(solver.info().iterations, 0);  // the last step's certificate: a warm hand-over
  ASSERT_EQ(solve(hover), SolveStatus::Solved);
  EXPECT_FALSE(is_hand_over(solver.last_path()));
  ASSERT_EQ(solve(infeasible), SolveStatus::PrimalInfeasible);
  EXPECT_EQ(solver.last_path(), AutoPath::SparseIpm);
  EXPECT_EQ(solver.info().iterations, cold.info().iterations);  // cold again
}

TEST(AutoSolver, RejectsMisuseAndBadSettings) {
  AutoSolver solver;
  const Problem p = quadrotor::problem(5);
  StepData step = StepData::zeros(p.dims);
  EXPECT_EQ(solver.update(step).code, ErrorCode::NotSetUp);
  EXPECT_EQ(solver.solve(), SolveStatus::NotRun);
  struct Bad { const char* field; void (*set)(AutoSettings&); };
  for (const Bad bad : {Bad{"row_tolerance", [](AutoSettings& s) { s.row_tolerance = -1; }},
                        Bad{"row_tolerance", [](AutoSettings& s) { s.row_tolerance = NAN; }},
                        Bad{"dense_preference", [](AutoSettings& s) { s.dense_preference = 0; }},
                        Bad{"calibration_solves", [](AutoSettings& s) { s.calibration_solves = 0; }},
                        Bad{"max_dense_variables", [](AutoSettings& s) { s.max_dense_variables = -1; }},
                        Bad{"constrained", [](AutoSettings& s) { s.constrained = static_cast<AutoConstrained>(7); }}}) {
    SolverOptions options = auto_options();
    bad.set(options.automatic);
    const Error e = solver.setup(p, options);
    EXPECT_EQ(e.code, ErrorCode::InvalidSettings) << bad.field;
    EXPECT_NE(e.message.find(bad.field), std::string::npos) << e.message;
  }
  // a bad step names its field, as for the other solvers
  ASSERT_TRUE(solver.setup(p, auto_options()).ok());
  step.x_hat(3) = NAN;
  const Error e = solver.update(step);
  EXPECT_FALSE(e.ok());
  EXPECT_NE(e.message.find("x_hat"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace lbmpc
