// solve() and update() allocate nothing: every heap allocation (malloc and operator new) is counted over 1000-step closed
// loops (hover with a varying oracle, and steps) in every warm-start mode, for the fixed-size
// (quadrotor) and the dynamic-size engines of the sparse solver, and for the dense active-set solver.
#include <gtest/gtest.h>

#include <cmath>

#include <new>

#include "fixed_solvers.hpp"
#include "lbmpc/quadrotor.hpp"
#include "support/closed_loops.hpp"
#include "lbmpc/auto_solver.hpp"
#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/learning/ekf_oracle.hpp"
#include "lbmpc/learning/rls_oracle.hpp"
#include "lbmpc/safe_controller.hpp"
#include "lbmpc/solver.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "support/crafted_problems.hpp"
#include "support/alloc_counter.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

SolverOptions ipm_options(WarmStart mode) {
  SolverOptions options;
  options.ipm.warm_start = mode;
  return options;
}

SolverOptions active_set_options(ActiveSetWarmStart mode) {
  SolverOptions options;
  options.kind = SolverKind::DenseActiveSet;
  options.active_set.warm_start = mode;
  return options;
}

std::size_t closed_loop_allocations(const Problem& p, StepData step, const SolverOptions& options,
                                    bool steps_reference, int* failures) {
  std::unique_ptr<QpSolver> solver_ptr;
  EXPECT_TRUE(make_solver(p, options, solver_ptr).ok());
  QpSolver& solver = *solver_ptr;
  Eigen::VectorXd x = step.x_hat, next = x;
  Eigen::VectorXd hold = step.xstar.col(0), left = hold;
  if (steps_reference) left(4) = -1.0;
  const StepData base = step;
  *failures = 0;
  test::start_counting_allocations();
  for (int k = 0; k < 1000; ++k) {
    test::set_varying_oracle(step, base, k);
    test::set_steps_reference(step, k, left, hold);
    step.x_hat = x;
    if (!solver.update(step).ok()) ++*failures;
    if (solver.solve() != SolveStatus::Solved) ++*failures;
    next.noalias() = p.A * x;
    next.noalias() += p.B * solver.solution().u.col(0);
    next += p.s;
    x.swap(next);
  }
  return test::stop_counting_allocations();
}

TEST(NoAllocation, CounterSeesAllocations) {
  test::start_counting_allocations();
  Eigen::VectorXd v(100);  // Eigen allocates with std::malloc
  const std::size_t eigen_count = test::stop_counting_allocations();
  test::start_counting_allocations();
  std::vector<int> w(10);  // operator new
  const std::size_t new_count = test::stop_counting_allocations();
  EXPECT_EQ(eigen_count, 1u);  // the guard is live for both kinds
  EXPECT_EQ(new_count, 1u);
  EXPECT_EQ(v.size() + static_cast<Eigen::Index>(w.size()), 110);
}

TEST(NoAllocation, QuadrotorClosedLoop) {
  const Problem p = quadrotor::problem(15);
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  step.x_hat = quadrotor::hover_state(-1.0);
  step.set_constant_reference(quadrotor::hover_state(-1.0));
  for (WarmStart mode : {WarmStart::Cold, WarmStart::Shifted, WarmStart::Previous}) {
    int failures = 0;
    EXPECT_EQ(closed_loop_allocations(p, step, ipm_options(mode), true, &failures), 0u) << static_cast<int>(mode);
    EXPECT_EQ(failures, 0);
  }
}

// Polishing (IpmSettings::polish) allocates nothing either: a step where it runs (tests/data, a
// weakly active row at N = 120), solved repeatedly inside the counting scope.
TEST(NoAllocation, PolishedSolve) {
  const Problem p = quadrotor::problem(120);
  const StepData step =
      read_step_file(std::string(LBMPC_TEST_DATA_DIR) + "/disturbed_weakly_active_N120_k1388.json", p.dims);
  SparseIpmSolver ipm;
  ASSERT_TRUE(ipm.setup(p).ok());
  int polished = 0;
  test::start_counting_allocations();
  for (int k = 0; k < 5; ++k) {
    (void)ipm.update(step);
    polished += ipm.solve() == SolveStatus::Solved && ipm.info().polished;
  }
  EXPECT_EQ(test::stop_counting_allocations(), 0u);
  EXPECT_EQ(polished, 5);
}

// The automatic solver: its unconstrained path (fixed-size quadrotor blocks and dynamic ones), the
// factorisation redone every step by the varying oracle, the theta search after a reset, and both
// constrained solvers behind it.
TEST(NoAllocation, AutoSolverClosedLoop) {
  for (AutoConstrained constrained : {AutoConstrained::SparseIpm, AutoConstrained::DenseActiveSet,
                                      AutoConstrained::Calibrate}) {
    const Problem p = quadrotor::problem(15);
    StepData step = StepData::zeros(p.dims);
    quadrotor::set_constant_oracle(step);
    step.x_hat = quadrotor::hover_state(-1.0);
    step.set_constant_reference(quadrotor::hover_state(-1.0));
    SolverOptions options;
    options.kind = SolverKind::Auto;
    options.automatic.constrained = constrained;
    int failures = 0;
    EXPECT_EQ(closed_loop_allocations(p, step, options, true, &failures), 0u) << static_cast<int>(constrained);
    EXPECT_EQ(failures, 0);
  }
  const Problem p = test::random_loose_problem(5, 2, 8, 3, 7);
  SolverOptions options;
  options.kind = SolverKind::Auto;
  options.automatic.constrained = AutoConstrained::SparseIpm;
  int failures = 0;
  EXPECT_EQ(closed_loop_allocations(p, test::random_step(p, 8), options, false, &failures), 0u);
  EXPECT_EQ(failures, 0);
  // no theta candidate after reset_warm_start: the barrier search for theta runs
  AutoSolver solver;
  ASSERT_TRUE(solver.setup(p, options).ok());
  const StepData step = test::random_step(p, 8);
  test::start_counting_allocations();
  for (int k = 0; k < 100; ++k) {
    (void)solver.update(step);
    solver.reset_warm_start();
    if (solver.solve() != SolveStatus::Solved) ++failures;
  }
  EXPECT_EQ(test::stop_counting_allocations(), 0u);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(solver.last_path(), AutoPath::Unconstrained);
}

// The single-precision engine allocates nothing per step either.
TEST(NoAllocation, SinglePrecisionClosedLoop) {
  const Problem p = quadrotor::problem(15);
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  step.x_hat = quadrotor::hover_state(-1.0);
  step.set_constant_reference(quadrotor::hover_state(-1.0));
  SolverOptions options = ipm_options(WarmStart::Shifted);
  options.ipm = IpmSettings::single_precision();
  options.ipm.warm_start = WarmStart::Shifted;
  options.ipm_precision = Precision::Single;
  int failures = 0;
  EXPECT_EQ(closed_loop_allocations(p, step, options, true, &failures), 0u);
  EXPECT_EQ(failures, 0);
}

// The disturbed loop's target jumps take the Riccati active set's batch start (many rows join at
// once, then drops), and the band after them its hot start: neither allocates.
TEST(NoAllocation, AutoSolverOnTheJumpsOfTheDisturbedLoop) {
  const int N = 30;
  const Problem p = quadrotor::problem(N);
  const std::vector<StepData> steps = test::disturbed_steps(N, 130, 1);
  SolverOptions options;
  options.kind = SolverKind::Auto;
  AutoSolver solver;
  ASSERT_TRUE(solver.setup(p, options).ok());
  int failures = 0, batch_rows = 0, hot_start_rows = 0;
  test::start_counting_allocations();
  for (const StepData& step : steps) {
    if (!solver.update(step).ok()) ++failures;
    if (solver.solve() != SolveStatus::Solved) ++failures;
    batch_rows += solver.riccati_stats().batch_rows;
    hot_start_rows += solver.riccati_stats().hot_start_rows;
  }
  EXPECT_EQ(test::stop_counting_allocations(), 0u);
  EXPECT_EQ(failures, 0);
  EXPECT_GT(batch_rows, 20);
  EXPECT_GT(hot_start_rows, 100);
}

// Soft rows (docs/problem.md) on the steps where the hard problem is infeasible (the disturbed loop
// at N = 5, seed 1, k = 1200..1500): every solver, through the SafeController that applies the
// softened answers, and the compile-time-sized automatic solver in double and float from
// construction to destruction, allocate nothing while the bounded multipliers, the caps and the
// eliminated slacks run.
TEST(NoAllocation, SoftRowsOnTheInfeasibleStepsOfTheDisturbedLoop) {
  const int N = 5;
  const Problem p = quadrotor::soft_problem(N);
  const std::vector<StepData> recorded = test::disturbed_steps(N, 1500, 1);
  const std::vector<StepData> steps(recorded.begin() + 1200, recorded.end());
  std::vector<SolverOptions> solvers(5);
  solvers[1].kind = solvers[2].kind = SolverKind::SparseIpm;
  solvers[2].ipm.warm_start = WarmStart::Shifted;
  solvers[3].kind = solvers[4].kind = SolverKind::DenseActiveSet;
  solvers[4].active_set.warm_start = ActiveSetWarmStart::Shifted;
  for (const SolverOptions& options : solvers) {
    SCOPED_TRACE(std::string(to_string(options.kind)));
    SafeController controller;
    ASSERT_TRUE(controller.setup(p, options).ok());
    int failures = 0, softened = 0;
    test::start_counting_allocations();
    for (const StepData& step : steps) {
      if (!controller.update(step).ok()) ++failures;
      const ControlSource source = controller.compute();
      failures += controller.fell_back();
      softened += source == ControlSource::Softened;
    }
    EXPECT_EQ(test::stop_counting_allocations(), 0u);
    EXPECT_EQ(failures, 0);
    EXPECT_GT(softened, 50);
  }
  const auto fixed = [&](auto& solver, const embedded::FixedAutoSettings& settings) {
    using Solver = std::remove_reference_t<decltype(solver)>;
    int failures = 0, softened = 0;
    test::start_counting_allocations();
    Solver* s = new (&solver) Solver;
    if (!s->setup(p, settings).ok()) ++failures;
    for (const StepData& step : steps) {
      if (!s->update(step).ok()) ++failures;
      if (s->solve() != SolveStatus::Solved) ++failures;
      softened += s->info().softened;
    }
    s->~Solver();
    EXPECT_EQ(test::stop_counting_allocations(), 0u);
    EXPECT_EQ(failures, 0);
    EXPECT_GT(softened, 50);
  };
  alignas(test::FixedAutoSoftDouble) static unsigned char double_storage[sizeof(test::FixedAutoSoftDouble)];
  alignas(test::FixedAutoSoftFloat) static unsigned char float_storage[sizeof(test::FixedAutoSoftFloat)];
  fixed(*reinterpret_cast<test::FixedAutoSoftDouble*>(double_storage), embedded::FixedAutoSettings{});
  fixed(*reinterpret_cast<test::FixedAutoSoftFloat*>(float_storage), embedded::FixedAutoSettings::single_precision());
}

// The compile-time-sized solver allocates nothing at all: construction (into static storage),
// setup, 1000 updates and solves of a steps loop with a varying oracle, and destruction.
template <class Solver, class Settings>
void fixed_solver_allocates_nothing(const Settings& settings) {
  const Problem p = quadrotor::problem(30);
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  const StepData base = step;
  Eigen::VectorXd x = quadrotor::hover_state(-1.0), next = x, hold = x, left = x;
  left(4) = -1.0;
  alignas(Solver) static unsigned char storage[sizeof(Solver)];
  int failures = 0;
  test::start_counting_allocations();
  Solver* solver = new (storage) Solver;
  if (!solver->setup(p, settings).ok()) ++failures;
  for (int k = 0; k < 1000; ++k) {
    test::set_varying_oracle(step, base, k);
    test::set_steps_reference(step, k, left, hold);
    step.x_hat = x;
    if (!solver->update(step).ok()) ++failures;
    if (solver->solve() != SolveStatus::Solved) ++failures;
    next.noalias() = p.A * x;
    next.noalias() += p.B * solver->solution().u.col(0).template cast<double>();
    next += p.s;
    x.swap(next);
  }
  solver->~Solver();
  EXPECT_EQ(test::stop_counting_allocations(), 0u);
  EXPECT_EQ(failures, 0);
}

TEST(NoAllocation, FixedSizeSolverFromConstructionToDestruction) {
  IpmSettings settings;
  settings.warm_start = WarmStart::Shifted;
  fixed_solver_allocates_nothing<test::FixedDouble>(settings);
  IpmSettings single = IpmSettings::single_precision();
  single.warm_start = WarmStart::Shifted;
  fixed_solver_allocates_nothing<test::FixedFloat>(single);
}

// The automatic one: its Riccati paths and, on the steps they hand over, the interior point.
TEST(NoAllocation, FixedSizeAutoSolverFromConstructionToDestruction) {
  fixed_solver_allocates_nothing<test::FixedAutoDouble>(embedded::FixedAutoSettings{});
  fixed_solver_allocates_nothing<test::FixedAutoFloat>(embedded::FixedAutoSettings::single_precision());
  fixed_solver_allocates_nothing<test::FixedAutoLeanDouble>(embedded::FixedAutoSettings{});
}

TEST(NoAllocation, DynamicSizeClosedLoop) {
  const Problem p = test::random_loose_problem(5, 2, 8, 3, 7);
  StepData step = test::random_step(p, 8);
  for (WarmStart mode : {WarmStart::Cold, WarmStart::Shifted}) {
    int failures = 0;
    EXPECT_EQ(closed_loop_allocations(p, step, ipm_options(mode), false, &failures), 0u) << static_cast<int>(mode);
    EXPECT_EQ(failures, 0);
  }
}

TEST(NoAllocation, DenseActiveSetClosedLoop) {
  // The steps reference makes the working set change; N = 40 makes the dense vectors longer than
  // small-size stack buffers would cover.
  for (int N : {15, 40}) {
    const Problem p = quadrotor::problem(N);
    StepData step = StepData::zeros(p.dims);
    quadrotor::set_constant_oracle(step);
    step.x_hat = quadrotor::hover_state(-1.0);
    step.set_constant_reference(quadrotor::hover_state(-1.0));
    for (ActiveSetWarmStart mode : {ActiveSetWarmStart::Cold, ActiveSetWarmStart::Previous, ActiveSetWarmStart::Shifted}) {
      int failures = 0;
      EXPECT_EQ(closed_loop_allocations(p, step, active_set_options(mode), true, &failures), 0u)
          << "N = " << N << ", mode " << static_cast<int>(mode);
      EXPECT_EQ(failures, 0);
    }
  }
  const Problem p = test::random_loose_problem(5, 2, 8, 3, 7);
  int failures = 0;
  EXPECT_EQ(closed_loop_allocations(p, test::random_step(p, 8), active_set_options(ActiveSetWarmStart::Previous),
                                    false, &failures), 0u);
  EXPECT_EQ(failures, 0);
}

TEST(NoAllocation, SafeControllerWithFailuresAndProjections) {
  // Two of every three solves hit an iteration cap of 1, so the fallback runs; the estimate jumps
  // far outside the velocity box every 50 steps, so the projection runs too.
  for (SolverKind kind : kAllSolverKinds) {
    const Problem p = test::double_integrator(20);
    SolverOptions options;
    options.kind = kind;
    SafeController controller;
    ASSERT_TRUE(controller.setup(p, options).ok());
    IpmSettings ipm_ok, ipm_fail;
    ipm_fail.max_iterations = 1;
    ActiveSetSettings as_ok, as_fail;
    as_fail.max_iterations = 1;
    as_fail.warm_start = ActiveSetWarmStart::Cold;  // warm, one working-set change often suffices
    StepData step = test::double_integrator_step(p, -2, 1, 1.5);
    Eigen::VectorXd x = step.x_hat, next = x;
    int fallbacks = 0, projections = 0;
    test::start_counting_allocations();
    for (int k = 0; k < 1000; ++k) {
      const bool fail = k % 3 != 0;
      if (kind == SolverKind::SparseIpm)
        (void)dynamic_cast<SparseIpmSolver&>(controller.solver()).update_settings(fail ? ipm_fail : ipm_ok);
      else if (kind == SolverKind::Auto)
        (void)dynamic_cast<AutoSolver&>(controller.solver()).update_settings(fail ? ipm_fail : ipm_ok,
                                                                            fail ? as_fail : as_ok);
      else
        (void)dynamic_cast<DenseActiveSetSolver&>(controller.solver()).update_settings(fail ? as_fail : as_ok);
      step.x_hat = x;
      if (k % 50 == 49) step.x_hat(1) = 40;
      if (!controller.update(step).ok()) break;
      controller.compute();
      fallbacks += controller.fell_back();
      if (controller.projected()) ++projections;
      next.noalias() = p.A * x;
      next.noalias() += p.B * controller.input();
      next += p.s;
      x.swap(next);
    }
    EXPECT_EQ(test::stop_counting_allocations(), 0u) << to_string(kind);
    // the dense solver often needs no working-set change; auto solves unconstrained steps exactly
    EXPECT_GE(fallbacks, kind == SolverKind::Auto ? 5 : 20) << to_string(kind);
    EXPECT_GT(projections, 10) << to_string(kind);
  }
}

// The oracles learn every control step beside the solver: observe() and write() allocate nothing.
TEST(NoAllocation, OraclesObserveAndWrite) {
  const Problem problem = quadrotor::problem(5);
  RlsOracle rls(quadrotor::learning_structure(), problem.A, problem.B, problem.s);
  EkfOracle ekf(quadrotor::learning_structure(), problem.A, problem.B, problem.s);
  StepData step = StepData::zeros(problem.dims);
  Eigen::VectorXd x = quadrotor::hover_state(-1.0), next = x, u = Eigen::VectorXd::Zero(3);
  for (Oracle* oracle : {static_cast<Oracle*>(&rls), static_cast<Oracle*>(&ekf)}) {
    test::start_counting_allocations();
    for (int k = 0; k < 1000; ++k) {
      u << 0.01 * std::sin(0.1 * k), 0.02 * std::cos(0.07 * k), 14.0 + std::sin(0.05 * k);
      next(9) = x(9) + 0.001 * std::sin(0.3 * k) + 0.02;  // drives estimates into their bounds too
      next(2) = x(2) + 0.001 * std::cos(0.2 * k);
      oracle->observe(Transition{x, u, next});
      oracle->write(step);
      x.swap(next);
    }
    EXPECT_EQ(test::stop_counting_allocations(), 0u) << oracle->name();
    EXPECT_GT(oracle->clip_count(), 0) << oracle->name();
  }
}

}  // namespace
}  // namespace lbmpc
