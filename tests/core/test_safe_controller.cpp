// The safe controller: the fallback inputs it applies when a solve fails, their feasibility, the
// projection onto the input rows, and the randomised soak loop.
#include <gtest/gtest.h>

#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/safe_controller.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "support/crafted_problems.hpp"

namespace lbmpc {
namespace {

bool inside_inputs(const Problem& p, const Eigen::VectorXd& u) {
  return ((p.stages[0].Fu * u - p.stages[0].fu).array() <= 1e-9).all();
}

// These tests inject failures through the interior point's settings, so they name it (the default
// solver is Auto).
const SolverOptions kIpm{SolverKind::SparseIpm};

void make_solves_fail(SafeController& c, bool fail) {
  IpmSettings s;
  s.max_iterations = fail ? 1 : 50;
  // the cap injects the failure; a polish could still turn a capped solve near the optimum into
  // an exact Solved one (IpmSettings::polish), so it is off here
  s.polish = !fail;
  if (fail) s.warm_start = WarmStart::Cold;  // a warm start can also answer without an iteration
  ASSERT_TRUE(dynamic_cast<SparseIpmSolver&>(c.solver()).update_settings(s).ok());
}

TEST(SafeController, FallsBackToTheShiftedPlanThenToTheNominalFeedback) {
  const int N = 10;
  const Problem p = test::double_integrator(N);
  SafeController c;
  ASSERT_TRUE(c.setup(p, kIpm).ok());
  StepData step = test::double_integrator_step(p, 1, 0.5, 4);
  ASSERT_TRUE(c.update(step).ok());
  ASSERT_EQ(c.compute(), ControlSource::Solver);
  const Solution plan = c.solver().solution();
  EXPECT_EQ(c.input(), plan.u.col(0));
  make_solves_fail(c, true);
  // The plant follows the nominal model, so the state is the plan's prediction and the shifted
  // plan gives exactly the planned inputs.
  for (int k = 1; k < N; ++k) {
    step.x_hat = plan.xb.col(k - 1);
    ASSERT_TRUE(c.update(step).ok());
    ASSERT_EQ(c.compute(), ControlSource::ShiftedPlan) << k;
    EXPECT_EQ(c.steps_since_solution(), k);
    EXPECT_LT((c.input() - plan.u.col(k)).cwiseAbs().maxCoeff(), 1e-12) << k;
    EXPECT_FALSE(c.projected());
  }
  // The plan is used up: nominal feedback K x + c_{N-1}, kept inside the input rows.
  step.x_hat = plan.xb.col(N - 1);
  ASSERT_TRUE(c.update(step).ok());
  ASSERT_EQ(c.compute(), ControlSource::NominalFeedback);
  Eigen::VectorXd expected = p.K * step.x_hat + plan.c.col(N - 1);
  if (!c.projected()) EXPECT_LT((c.input() - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(inside_inputs(p, c.input()));
  // A success resets the count.
  make_solves_fail(c, false);
  ASSERT_EQ(c.compute(), ControlSource::Solver);
  EXPECT_EQ(c.steps_since_solution(), 0);
}

// Soft rows (docs/problem.md): a step the hard problem cannot solve is answered with slack, and
// that answer is applied, reported as Softened; only a true failure falls back.
TEST(SafeController, AppliesASoftenedAnswerAndFallsBackOnlyOnAFailure) {
  const Problem p = quadrotor::soft_problem(5);
  const StepData infeasible =
      read_step_file(std::string(LBMPC_TEST_DATA_DIR) + "/disturbed_infeasible_N5_k1827.json", p.dims);
  for (SolverKind kind : kAllSolverKinds) {
    SCOPED_TRACE(std::string(to_string(kind)));
    SafeController hard, soft;
    SolverOptions options;
    options.kind = kind;
    ASSERT_TRUE(hard.setup(p.hardened(), options).ok());
    ASSERT_TRUE(soft.setup(p, options).ok());
    ASSERT_TRUE(hard.update(infeasible).ok());
    ASSERT_TRUE(soft.update(infeasible).ok());
    EXPECT_EQ(hard.compute(), ControlSource::NominalFeedback);  // no plan yet: the fallback
    EXPECT_TRUE(hard.fell_back());
    EXPECT_EQ(soft.compute(), ControlSource::Softened);
    EXPECT_FALSE(soft.fell_back());
    EXPECT_EQ(soft.steps_since_solution(), 0);
    EXPECT_EQ(soft.input(), soft.solver().solution().u.col(0));
    EXPECT_GT(soft.solver().info().max_slack, 0.01);
    EXPECT_EQ(to_string(ControlSource::Softened), "softened");
  }
}

TEST(SafeController, NominalFeedbackPolicyAndProjection) {
  const Problem p = test::double_integrator(10);
  SafeControllerSettings settings;
  settings.policy = FallbackPolicy::NominalFeedback;
  SafeController c;
  ASSERT_TRUE(c.setup(p, kIpm, settings).ok());
  // No plan yet and an infeasible estimate (50 m/s against a 5 m/s box): K x_hat = -75, which the
  // controller projects onto |u| <= 1.
  ASSERT_TRUE(c.update(test::double_integrator_step(p, 0, 50)).ok());
  EXPECT_EQ(c.compute(), ControlSource::NominalFeedback);
  EXPECT_EQ(c.solver().info().status, SolveStatus::PrimalInfeasible);
  EXPECT_TRUE(c.projected());
  EXPECT_NEAR(c.input()(0), -1.0, 1e-9);
  EXPECT_TRUE(inside_inputs(p, c.input()));
  // With a plan, the first failure goes straight to the nominal feedback.
  ASSERT_TRUE(c.update(test::double_integrator_step(p, 1, 0)).ok());
  ASSERT_EQ(c.compute(), ControlSource::Solver);
  const Eigen::VectorXd c_last = c.solver().solution().c.col(9);
  make_solves_fail(c, true);
  ASSERT_TRUE(c.update(test::double_integrator_step(p, 0.5, 0)).ok());
  EXPECT_EQ(c.compute(), ControlSource::NominalFeedback);
  Eigen::Vector2d x(0.5, 0);
  EXPECT_NEAR(c.input()(0), (p.K * x + c_last)(0), 1e-12);
}

TEST(SafeController, NonFiniteSolverOutputNeverReachesTheInput) {
  // A state estimate whose residuals overflow: the sparse solver reports a numerical failure with
  // NaN in its iterate; the applied input is still finite and feasible.
  const Problem p = test::double_integrator(10);
  SafeController c;
  ASSERT_TRUE(c.setup(p, kIpm).ok());
  ASSERT_TRUE(c.update(test::double_integrator_step(p, 1e200, 0)).ok());
  EXPECT_NE(c.compute(), ControlSource::Solver);
  EXPECT_TRUE(c.input().allFinite());
  EXPECT_TRUE(inside_inputs(p, c.input()));
}

TEST(SafeController, RejectsAnEmptyInputSet) {
  Problem p = test::double_integrator(10);
  p.stages[0].fu << -0.5, -0.6;  // u <= -0.5 and u >= 0.6
  SafeController c;
  const Error e = c.setup(p, kIpm);
  EXPECT_FALSE(e.ok());
  EXPECT_NE(e.message.find("stages[0].Fu"), std::string::npos) << e.message;
  SafeControllerSettings bad;
  bad.input_tolerance = -1;
  EXPECT_NE(c.setup(test::double_integrator(10), SolverOptions{}, bad).message.find("input_tolerance"),
            std::string::npos);
  EXPECT_EQ(SafeController().update(StepData{}).code, ErrorCode::NotSetUp);
}

TEST(SafeController, InjectedFailuresKeepTheNominalPlantInsideItsConstraints) {
  // Six of every seven solves fail (iteration cap 1); the shifted plan is feasible for the nominal
  // model, so the applied inputs and the resulting states satisfy every stage row.
  const Problem p = test::double_integrator(30);
  SafeController c;
  ASSERT_TRUE(c.setup(p, kIpm).ok());
  StepData step = test::double_integrator_step(p, -4, 2.5, 4);
  Eigen::VectorXd x = step.x_hat;
  int fallbacks = 0;
  for (int k = 0; k < 300; ++k) {
    step.set_constant_reference(Eigen::Vector2d((k / 60) % 2 ? -1.5 : 1.5, 0));
    step.x_hat = x;
    make_solves_fail(c, k % 7 != 0);
    ASSERT_TRUE(c.update(step).ok());
    if (c.compute() != ControlSource::Solver) ++fallbacks;
    ASSERT_TRUE(inside_inputs(p, c.input())) << k;
    x = p.A * x + p.B * c.input() + p.s;
    ASSERT_LE((p.stages[0].Fx * x - p.stages[0].fx).maxCoeff(), 1e-9) << k;
  }
  EXPECT_GE(fallbacks, 250);
}

TEST(Soak, RandomisedLoopWithNoiseRunsCleanWithBothSolvers) {
  for (SolverKind kind : kAllSolverKinds) {
    SoakSettings s;
    s.N = 15;
    s.steps = 2000;
    s.solver.kind = kind;
    const ScenarioResult r = run_soak(s);
    EXPECT_EQ(r.failures, 0) << to_string(kind);
    EXPECT_EQ(r.fallbacks, 0) << to_string(kind);
    EXPECT_EQ(r.input_violations, 0) << to_string(kind);
    // the references really moved the vehicle around
    double spread = 0;
    for (const auto& x : r.x) spread = std::max(spread, std::abs(x(4)));
    EXPECT_GT(spread, 0.5) << to_string(kind);
  }
}

TEST(Soak, EveryInputStaysFeasibleWhenEverySolveRunsOutOfTime) {
  SoakSettings s;
  s.N = 10;
  s.steps = 300;
  s.solver.kind = SolverKind::SparseIpm;
  s.solver.ipm.time_limit_us = 1e-3;  // every solve stops after one iteration
  const ScenarioResult r = run_soak(s);
  EXPECT_EQ(r.failures, 300);
  EXPECT_EQ(r.fallbacks, 300);
  EXPECT_EQ(r.input_violations, 0);
  for (const auto& x : r.x) EXPECT_TRUE(x.allFinite());
}

TEST(Soak, RejectsBadSettings) {
  SoakSettings s;
  s.disturbance_fraction = 2;
  EXPECT_THROW(run_soak(s), InputError);
  s = {};
  s.hold_steps = 0;
  EXPECT_THROW(run_soak(s), InputError);
}

}  // namespace
}  // namespace lbmpc
