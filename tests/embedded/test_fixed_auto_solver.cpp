// The compile-time-sized automatic solver against AutoSolver (the same Riccati paths with storage
// sized at setup, the interior point as its constrained solver): over closed loops (steps with a
// varying oracle, hover) its solutions and paths agree with AutoSolver's in double, and its u0 to
// 1e-3 relative in float; a working set that overflows the compile-time capacity hands the step
// over to the interior point, which still solves it; and what does not fit is refused with the
// field named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "fixed_solvers.hpp"
#include "lbmpc/auto_solver.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "loops.hpp"  // firmware/: the board's closed loops
#include "support/closed_loops.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

// static storage: the solvers are hundreds of kilobytes
test::FixedAutoDouble fixed_double;
test::FixedAutoFloat fixed_float;
test::FixedAutoSoftDouble soft_double;
test::FixedAutoSoftFloat soft_float;

SolverOptions auto_options(bool single) {
  SolverOptions options;
  options.kind = SolverKind::Auto;
  options.automatic.constrained = AutoConstrained::SparseIpm;  // the fixed solver's only hand-over
  if (single) options.automatic.row_tolerance = 1e-5;
  return options;
}

bool same_path(embedded::FixedAutoPath fixed, AutoPath host) {
  switch (fixed) {
    case embedded::FixedAutoPath::None: return host == AutoPath::None;
    case embedded::FixedAutoPath::Unconstrained: return host == AutoPath::Unconstrained;
    case embedded::FixedAutoPath::RiccatiActiveSet: return host == AutoPath::RiccatiActiveSet;
    case embedded::FixedAutoPath::InteriorPoint: return host == AutoPath::SparseIpm;
  }
  return false;
}

struct LoopFigures {
  double worst = 0;      // largest relative difference of u, xt, xb and objective (double), of u0 (float)
  int unsolved = 0;      // solves of either solver that did not end Solved
  int path_differs = 0;  // steps where the two took different paths (double only)
  int riccati = 0;       // steps the fixed solver answered on its Riccati paths
  int handed_over = 0;   // steps it handed to the interior point
};

// A 300-step loop of the steps reference (varying oracle) or of hover (constant oracle), flown on
// AutoSolver's inputs.
template <class Fixed>
LoopFigures closed_loop(Fixed& fixed, const Problem& p, bool single, bool steps) {
  AutoSolver host;
  EXPECT_TRUE(host.setup(p, auto_options(false)).ok());
  const embedded::FixedAutoSettings settings =
      single ? embedded::FixedAutoSettings::single_precision() : embedded::FixedAutoSettings{};
  EXPECT_TRUE(fixed.setup(p, settings).ok());
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  const StepData base = step;
  Eigen::VectorXd x = quadrotor::hover_state(-1.0), hold = x, left = x;
  left(4) = -1.0;
  step.xstar.colwise() = hold;
  LoopFigures f;
  for (int k = 0; k < 300; ++k) {
    if (steps) {
      test::set_varying_oracle(step, base, k);
      test::set_steps_reference(step, k, left, hold);
    }
    step.x_hat = x;
    EXPECT_TRUE(host.update(step).ok());
    EXPECT_TRUE(fixed.update(step).ok());
    f.unsolved += host.solve() != SolveStatus::Solved;
    f.unsolved += fixed.solve() != SolveStatus::Solved;
    const Solution& d = host.solution();
    const auto& s = fixed.solution();
    if (single) {
      f.worst = std::max(f.worst, test::largest_relative_difference(s.u.col(0), d.u.col(0)));
    } else {
      using test::largest_relative_difference;
      f.worst = std::max({f.worst, largest_relative_difference(s.u, d.u), largest_relative_difference(s.xt, d.xt),
                          largest_relative_difference(s.xb, d.xb),
                          std::abs(s.objective - d.objective) / std::max(1.0, std::abs(d.objective))});
      f.path_differs += !same_path(fixed.last_path(), host.last_path());
    }
    const bool handed_over = fixed.last_path() == embedded::FixedAutoPath::InteriorPoint;
    f.handed_over += handed_over;
    f.riccati += !handed_over;
    x = p.A * x + p.B * d.u.col(0) + p.s;
  }
  return f;
}

TEST(FixedAutoSolver, SameAnswersAndPathsAsAutoSolver) {
  for (int N : {5, 30}) {
    const Problem p = quadrotor::problem(N);
    for (bool steps : {true, false}) {
      SCOPED_TRACE("N = " + std::to_string(N) + (steps ? ", steps" : ", hover"));
      const LoopFigures d = closed_loop(fixed_double, p, false, steps);
      EXPECT_EQ(d.unsolved, 0);
      EXPECT_EQ(d.path_differs, 0);
      EXPECT_LE(d.worst, 1e-9);
      EXPECT_GT(d.riccati, 250);  // the paths under test did run
      const LoopFigures f = closed_loop(fixed_float, p, true, steps);
      EXPECT_EQ(f.unsolved, 0);
      EXPECT_LE(f.worst, 1e-3);
      EXPECT_GT(f.riccati, 250);
      const std::string key = "N" + std::to_string(N) + (steps ? "_steps" : "_hover");
      RecordProperty(key + "_double", test::format_number(d.worst));  // --gtest_output=xml shows them
      RecordProperty(key + "_float_u0", test::format_number(f.worst));
      RecordProperty(key + "_float_handed_over", f.handed_over);
    }
  }
}

// The recorded steps of a disturbed loop (learning on, noise, target jumps every 40 steps): the
// jumps take the batch start, the band after them the hot start. With the host's batch threshold
// the fixed solver must take the same path as AutoSolver at every step, with the same batches and
// the same answer; with its own (lower: FixedAutoSettings::riccati_batch_rows) the same answer,
// with more rows joining in batches.
TEST(FixedAutoSolver, SameAnswersAndPathsOnTheJumpsOfTheDisturbedLoop) {
  const int N = 30;
  const Problem p = quadrotor::problem(N);
  const std::vector<StepData> steps = test::disturbed_steps(N, 130, 1);
  const int host_threshold = auto_options(false).automatic.riccati_batch_rows;
  ASSERT_GT(host_threshold, embedded::FixedAutoSettings{}.riccati_batch_rows);
  int batch_rows_at[2] = {0, 0};
  for (int board : {0, 1}) {
    SCOPED_TRACE(board ? "the board's batch threshold" : "the host's batch threshold");
    AutoSolver host;
    ASSERT_TRUE(host.setup(p, auto_options(false)).ok());
    embedded::FixedAutoSettings settings;
    if (!board) settings.riccati_batch_rows = host_threshold;
    ASSERT_TRUE(fixed_double.setup(p, settings).ok());
    double worst = 0;
    int unsolved = 0, path_differs = 0, batch_rows = 0;
    for (const StepData& step : steps) {
      ASSERT_TRUE(host.update(step).ok());
      ASSERT_TRUE(fixed_double.update(step).ok());
      unsolved += host.solve() != SolveStatus::Solved;
      unsolved += fixed_double.solve() != SolveStatus::Solved;
      path_differs += !same_path(fixed_double.last_path(), host.last_path());
      if (!board) EXPECT_EQ(fixed_double.riccati_batch_rows(), host.riccati_stats().batch_rows);
      batch_rows += fixed_double.riccati_batch_rows();
      const auto& s = fixed_double.solution();
      const Solution& d = host.solution();
      worst = std::max({worst, test::largest_relative_difference(s.u, d.u), test::largest_relative_difference(s.xb, d.xb)});
    }
    EXPECT_EQ(unsolved, 0);
    EXPECT_EQ(path_differs, 0);
    EXPECT_LE(worst, 1e-9);
    EXPECT_GT(batch_rows, 20);
    batch_rows_at[board] = batch_rows;
    RecordProperty(board ? "disturbed_N30_double_board_batch" : "disturbed_N30_double", test::format_number(worst));
  }
  EXPECT_GT(batch_rows_at[1], batch_rows_at[0]) << "the lower threshold must batch more rows";
}

// A working set of two rows at most (compile time): steps that need more are handed over, and the
// interior point's answer is the QP's (AutoSolver's, to its tolerances). The capacities are the
// shared ones of fixed_solvers.hpp (flying N = 5), so that its interior point is the one compiled
// in fixed_double.cpp: a core of its own took about 2 minutes to compile under the sanitizers.
TEST(FixedAutoSolver, WorkingSetOverflowHandsOverToTheInteriorPoint) {
  static embedded::FixedAutoSolver<double, 10, 3, 30, 20, 6, 36, 2> small;
  const Problem p = quadrotor::problem(5);
  AutoSolver host;
  ASSERT_TRUE(host.setup(p, auto_options(false)).ok());
  ASSERT_TRUE(small.setup(p).ok());
  EXPECT_EQ(small.working_set_capacity(), 2);
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  Eigen::VectorXd x = quadrotor::hover_state(-1.0), hold = x, left = x;
  left(4) = -1.0;
  int full = 0, unsolved = 0, more_rows = 0;
  double worst = 0;
  for (int k = 0; k < 120; ++k) {
    test::set_steps_reference(step, k, left, hold);
    step.x_hat = x;
    ASSERT_TRUE(host.update(step).ok());
    ASSERT_TRUE(small.update(step).ok());
    unsolved += host.solve() != SolveStatus::Solved;
    unsolved += small.solve() != SolveStatus::Solved;
    more_rows += host.last_path() == AutoPath::RiccatiActiveSet && host.riccati_stats().active_rows > 2;
    if (small.riccati_outcome() == RiccatiOutcome::WorkingSetFull) {
      ++full;
      EXPECT_EQ(small.last_path(), embedded::FixedAutoPath::InteriorPoint);
    }
    EXPECT_LE(small.riccati_active_rows(), 2);
    worst = std::max(worst, test::largest_relative_difference(small.solution().u, host.solution().u));
    x = p.A * x + p.B * host.solution().u.col(0) + p.s;
  }
  EXPECT_GT(more_rows, 0);  // the loop does need more than two rows at times
  EXPECT_GT(full, 0);
  EXPECT_EQ(unsolved, 0);
  EXPECT_LE(worst, 1e-5);
}

// Soft rows (docs/problem.md): the steps of the disturbed loop at N = 5 where the hard problem is
// infeasible (seed 1: 248 of k = 1200..1500), on the soft quadrotor. In double the fixed solver
// takes AutoSolver's path with its answer, slacks included; its interior point (the hand-over)
// gives the dynamic one's; in float both stay within 1e-3 of them.
TEST(FixedAutoSolver, SoftRowsSameAnswersAndPathsOnTheInfeasibleStepsOfTheDisturbedLoop) {
  const int N = 5;
  const Problem hard = quadrotor::problem(N), p = quadrotor::soft_problem(N);
  const std::vector<StepData> recorded = test::disturbed_steps(N, 1500, 1);
  const std::vector<StepData> steps(recorded.begin() + 1200, recorded.end());
  AutoSolver host, hard_host;
  SparseIpmSolver ipm;
  ASSERT_TRUE(host.setup(p, auto_options(false)).ok());
  ASSERT_TRUE(hard_host.setup(hard, auto_options(false)).ok());
  ASSERT_TRUE(ipm.setup(p).ok());
  static test::FixedAutoSoftDouble::Ipm fixed_ipm;
  ASSERT_TRUE(soft_double.setup(p).ok());
  ASSERT_TRUE(soft_float.setup(p, embedded::FixedAutoSettings::single_precision()).ok());
  ASSERT_TRUE(fixed_ipm.setup(p).ok());
  double worst = 0, worst_ipm = 0, worst_float = 0;
  int unsolved = 0, path_differs = 0, infeasible = 0, softened = 0, capped = 0;
  for (const StepData& step : steps) {
    ASSERT_TRUE(host.update(step).ok());
    ASSERT_TRUE(hard_host.update(step).ok());
    ASSERT_TRUE(ipm.update(step).ok());
    ASSERT_TRUE(soft_double.update(step).ok());
    ASSERT_TRUE(soft_float.update(step).ok());
    ASSERT_TRUE(fixed_ipm.update(step).ok());
    infeasible += hard_host.solve() != SolveStatus::Solved;
    unsolved += host.solve() != SolveStatus::Solved;
    unsolved += ipm.solve() != SolveStatus::Solved;
    unsolved += soft_double.solve() != SolveStatus::Solved;
    unsolved += soft_float.solve() != SolveStatus::Solved;
    unsolved += fixed_ipm.solve() != SolveStatus::Solved;
    path_differs += !same_path(soft_double.last_path(), host.last_path());
    softened += soft_double.info().softened;
    capped += soft_double.riccati_capped_rows() > 0;
    EXPECT_EQ(soft_double.info().softened, host.info().softened);
    const Solution& d = host.solution();
    using test::largest_relative_difference;
    worst = std::max({worst, largest_relative_difference(soft_double.solution().u, d.u),
                      largest_relative_difference(soft_double.solution().xb, d.xb),
                      largest_relative_difference(soft_double.solution().slack, d.slack),
                      std::abs(soft_double.solution().objective - d.objective) / std::max(1.0, std::abs(d.objective))});
    worst_ipm = std::max({worst_ipm, largest_relative_difference(fixed_ipm.solution().u, ipm.solution().u),
                          largest_relative_difference(fixed_ipm.solution().slack, ipm.solution().slack)});
    worst_float = std::max(worst_float, largest_relative_difference(soft_float.solution().u.col(0), d.u.col(0)));
  }
  EXPECT_GT(infeasible, 50);  // the steps under test are the hard problem's infeasible ones
  EXPECT_GT(softened, 50);
  EXPECT_GT(capped, 20);      // the bounded multipliers did run
  EXPECT_EQ(unsolved, 0);
  EXPECT_EQ(path_differs, 0);
  EXPECT_LE(worst, 1e-9);
  EXPECT_LE(worst_ipm, 1e-9);
  EXPECT_LE(worst_float, 1e-3);
  RecordProperty("soft_N5_double", test::format_number(worst));
  RecordProperty("soft_N5_float_u0", test::format_number(worst_float));
}

// The firmware's gust (firmware/loops.hpp, the loop the board flies): hover at 1 m, and at step 40
// a downdraft adds 2 m/s to vz; the terminal rows soft, the state rows hard. On the way back some
// steps leave no theta strictly inside the terminal set at xb_j: the barrier search for one must
// give up there (the terminal rows then join and are capped), not run its 60 Newton steps (before
// 2026-12-24 it did; in float its slacks reached zero and the steps NaN). The answers are
// AutoSolver's.
TEST(FixedAutoSolver, TheThetaSearchGivesUpWhereTheGustLeavesNoTheta) {
  using Quadrotor = firmware::QuadrotorLoop<double>;
  const firmware::Loop gust = firmware::Loop::Gust;
  const int N = 5;
  Problem p = quadrotor::soft_problem(N);
  for (StageConstraints& st : p.stages) st.soft_x = SoftRows{};
  AutoSolver host;
  ASSERT_TRUE(host.setup(p, auto_options(false)).ok());
  ASSERT_TRUE(soft_double.setup(p).ok());
  ASSERT_TRUE(soft_float.setup(p, embedded::FixedAutoSettings::single_precision()).ok());
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);  // the loop's oracle (reference.cpp checks they agree)
  Eigen::VectorXd x(Quadrotor::n), target(Quadrotor::n);
  Quadrotor::initial_state(gust, x.data());
  int unsolved = 0, searched = 0, searched_then_capped = 0, most_steps = 0, most_steps_float = 0;
  double worst = 0, worst_float = 0;
  for (int k = 0; k < firmware::loop_steps(gust); ++k) {
    Quadrotor::disturb(gust, k, x.data());
    Quadrotor::target(gust, k, target.data());
    step.xstar.colwise() = target;
    step.x_hat = x;
    ASSERT_TRUE(host.update(step).ok());
    ASSERT_TRUE(soft_double.update(step).ok());
    ASSERT_TRUE(soft_float.update(step).ok());
    unsolved += host.solve() != SolveStatus::Solved;
    unsolved += soft_double.solve() != SolveStatus::Solved;
    unsolved += soft_float.solve() != SolveStatus::Solved;
    const int steps = soft_double.riccati_theta_search_steps();
    searched += steps > 0;
    // capped rows are terminal ones here, and a hot start that caps one skips the search: so a
    // search with capped rows after it is one that failed
    searched_then_capped += steps > 0 && soft_double.riccati_capped_rows() > 0;
    most_steps = std::max(most_steps, steps);
    most_steps_float = std::max(most_steps_float, soft_float.riccati_theta_search_steps());
    const Solution& d = host.solution();
    worst = std::max({worst, test::largest_relative_difference(soft_double.solution().u, d.u),
                      test::largest_relative_difference(soft_double.solution().slack, d.slack)});
    worst_float = std::max(worst_float, test::largest_relative_difference(soft_float.solution().u.col(0), d.u.col(0)));
    x = p.A * x + p.B * d.u.col(0) + p.s;
  }
  EXPECT_EQ(unsolved, 0);
  EXPECT_GT(searched, 0) << "the loop must run the theta search";
  EXPECT_GT(searched_then_capped, 0) << "and some search must fail (the terminal rows then capped)";
  EXPECT_LE(most_steps, 30);
  EXPECT_LE(most_steps_float, 30);
  EXPECT_LE(worst, 1e-9);
  EXPECT_LE(worst_float, 1e-3);
  RecordProperty("gust_most_theta_search_steps", most_steps);
  RecordProperty("gust_most_theta_search_steps_float", most_steps_float);
}

// Against the independent references of the soft quadrotor (tests/data/soft_quad_*.json: a speed
// it cannot stop from, recorded infeasible steps): u0 and the slacks to 1e-6 in double, the
// interior point's and the automatic solver's; u0 to 1e-3 and the slacks to 1e-3 of their scale in
// float.
TEST(FixedAutoSolver, SoftRowsAgreeWithCvxopt) {
  const auto cases = test::load_soft_cases("quad");
  ASSERT_GE(cases.size(), 4u);
  static test::FixedAutoSoftDouble::Ipm fixed_ipm;
  static test::FixedAutoSoftFloat::Ipm fixed_ipm_float;
  for (const test::ReferenceCase& ref : cases) {
    SCOPED_TRACE(ref.name);
    ASSERT_TRUE(soft_double.setup(ref.problem).ok());
    ASSERT_TRUE(soft_float.setup(ref.problem, embedded::FixedAutoSettings::single_precision()).ok());
    ASSERT_TRUE(fixed_ipm.setup(ref.problem).ok());
    ASSERT_TRUE(fixed_ipm_float.setup(ref.problem, IpmSettings::single_precision()).ok());
    ASSERT_TRUE(soft_double.update(ref.step).ok() && soft_float.update(ref.step).ok());
    ASSERT_TRUE(fixed_ipm.update(ref.step).ok() && fixed_ipm_float.update(ref.step).ok());
    ASSERT_EQ(soft_double.solve(), SolveStatus::Solved);
    ASSERT_EQ(soft_float.solve(), SolveStatus::Solved);
    ASSERT_EQ(fixed_ipm.solve(), SolveStatus::Solved);
    ASSERT_EQ(fixed_ipm_float.solve(), SolveStatus::Solved);
    const double scale = std::max(1.0, ref.slack.maxCoeff());
    for (const auto* s : {&soft_double.solution(), &fixed_ipm.solution()}) {
      EXPECT_LT(test::relative_difference(s->u.col(0), ref.u0), 1e-6);
      EXPECT_LT((s->slack - ref.slack).cwiseAbs().maxCoeff(), 1e-6 * scale);
    }
    for (const auto* s : {&soft_float.solution(), &fixed_ipm_float.solution()}) {
      EXPECT_LT(test::relative_difference(s->u.col(0).template cast<double>(), ref.u0), 1e-3);
      EXPECT_LT((s->slack.template cast<double>() - ref.slack).cwiseAbs().maxCoeff(), 1e-3 * scale);
    }
    EXPECT_TRUE(soft_double.info().softened);
    EXPECT_NEAR(soft_double.info().max_slack, ref.slack.maxCoeff(), 1e-6 * scale);
  }
}

// The time limit holds inside the batch start: with the clock already expired, the Riccati paths
// stop before the first row of the batch joins (before 2026-12-24 a batch ran to its end, about
// 2 ms at N = 240 on the host, before the first check), and without a limit the same step joins
// rows at once. The step: the far reference case at N = 30 (tests/data/ref_quad_far_N30.json:
// 3 m/s sideways, 2.9 m up), whose solution has tens of active rows.
bool always_expired(const void*) { return true; }

TEST(FixedAutoSolver, TheBatchStartStopsAtTheTimeLimit) {
  const auto cases = test::load_reference_cases("quad_far_N30");
  ASSERT_EQ(cases.size(), 1u);
  const Problem& p = cases[0].problem;
  static test::FixedDouble rows;  // the interior point's copy of the rows, as in FixedAutoSolver
  static detail::LqActiveSet<double, 10, 3, test::Capacity, 93> paths;
  ASSERT_TRUE(rows.setup(p).ok());
  embedded::StageView<double> stages[30];
  detail::LqActiveSetLimits limits;
  limits.max_changes = 200;
  limits.max_working_set = 93;
  limits.batch_start_rows = 8;
  paths.setup(embedded::problem_view(p, stages), limits, &rows.core());
  paths.update(embedded::step_view(cases[0].step));
  ASSERT_EQ(paths.solve(nullptr), RiccatiOutcome::Solved);
  EXPECT_GE(paths.batch_rows(), 8) << "the step must start with a batch";
  EXPECT_LE(test::largest_relative_difference(paths.result().u.col(0), cases[0].u0), 1e-6);
  paths.reset_working_set();
  paths.set_deadline(&always_expired, nullptr);
  EXPECT_EQ(paths.solve(nullptr), RiccatiOutcome::TimeLimit);
  EXPECT_EQ(paths.batch_rows(), 0);
  EXPECT_EQ(paths.changes(), 0);
}

// Without the interior point (HandOver::None) the Riccati paths run the same code on their own
// copy of the problem: where the full solver's paths solve a step, the answer is the same to the
// last bit; where it hands a step over, the lean one ends unsolved with the last plan shifted. The
// 300 steps of the steps loop with a varying oracle, with a working set of 4 rows at most, so
// that the jumps overflow it.
test::FixedAutoLeanDouble lean_double;

TEST(FixedAutoSolver, WithoutTheInteriorPointTheSameAnswersWhereThePathsSolve) {
  static_assert(sizeof(test::FixedAutoLeanDouble) + sizeof(test::FixedAutoDouble::Ipm) / 2 < sizeof(test::FixedAutoDouble),
                "the lean solver saves at least half the interior point's memory");
  const Problem p = quadrotor::problem(30);
  embedded::FixedAutoSettings settings;
  settings.max_riccati_working_set = 4;
  ASSERT_TRUE(fixed_double.setup(p, settings).ok());
  ASSERT_TRUE(lean_double.setup(p, settings).ok());
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  const StepData base = step;
  Eigen::VectorXd x = quadrotor::hover_state(-1.0), hold = x, left = x;
  left(4) = -1.0;
  int same = 0, shifted = 0;
  bool after_hand_over = false;
  Eigen::Matrix<double, 3, Eigen::Dynamic> last_plan = Eigen::MatrixXd::Zero(3, 30);
  for (int k = 0; k < 300; ++k) {
    test::set_varying_oracle(step, base, k);
    test::set_steps_reference(step, k, left, hold);
    step.x_hat = x;
    ASSERT_TRUE(fixed_double.update(step).ok());
    ASSERT_TRUE(lean_double.update(step).ok());
    ASSERT_EQ(fixed_double.solve(), SolveStatus::Solved) << k;
    const SolveStatus lean = lean_double.solve();
    EXPECT_EQ(lean_double.riccati_outcome(), fixed_double.riccati_outcome()) << k;
    if (fixed_double.last_path() != embedded::FixedAutoPath::InteriorPoint) {
      ++same;
      EXPECT_EQ(lean, SolveStatus::Solved) << k;
      EXPECT_EQ(lean_double.last_path(), fixed_double.last_path()) << k;
      if (!after_hand_over) {
        EXPECT_TRUE(lean_double.solution().u == fixed_double.solution().u) << k;
        EXPECT_TRUE(lean_double.solution().xb == fixed_double.solution().xb) << k;
        EXPECT_EQ(lean_double.solution().objective, fixed_double.solution().objective) << k;
      } else {  // the paths start from another theta (the interior point's, or the last plan's)
        EXPECT_LE(test::largest_relative_difference(lean_double.solution().u, fixed_double.solution().u), 1e-8) << k;
      }
      last_plan = lean_double.solution().u;
    } else {
      ++shifted;
      EXPECT_EQ(lean, SolveStatus::MaxIterations) << k;  // the working set overflowed
      EXPECT_EQ(lean_double.last_path(), embedded::FixedAutoPath::ShiftedPlan) << k;
      const auto& s = lean_double.solution();
      // the last plan one stage ahead, its last input repeated, simulated from this step's state
      EXPECT_TRUE(s.u.leftCols(29) == last_plan.rightCols(29)) << k;
      EXPECT_TRUE(s.u.col(29) == last_plan.col(29)) << k;
      const Eigen::VectorXd xb1 = p.A * x + p.B * s.u.col(0) + p.s;
      EXPECT_LE((s.xb.col(0) - xb1).cwiseAbs().maxCoeff(), 1e-12) << k;
      EXPECT_LE((s.c.col(0) - (s.u.col(0) - p.K * x)).cwiseAbs().maxCoeff(), 1e-12) << k;
      last_plan = s.u;
    }
    after_hand_over = fixed_double.last_path() == embedded::FixedAutoPath::InteriorPoint;
    x = p.A * x + p.B * fixed_double.solution().u.col(0) + p.s;
  }
  EXPECT_GT(same, 200);
  EXPECT_GT(shifted, 0) << "no step overflowed the working set";
}

// As AutoSolver's test of the same name: a step that the Riccati paths answer ends the interior
// point's warm start, so the infeasible step after it is solved as from cold, where the step
// before it was proved by the last step's certificate without an iteration.
TEST(FixedAutoSolver, AStepAnsweredByTheRiccatiPathsEndsTheInteriorPointsWarmStart) {
  const Problem p = quadrotor::problem(5);
  const StepData infeasible =
      read_step_file(std::string(LBMPC_TEST_DATA_DIR) + "/disturbed_infeasible_step_N5.json", p.dims);
  StepData hover = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(hover);
  hover.x_hat = quadrotor::hover_state(-1.5);
  hover.set_constant_reference(quadrotor::hover_state(-1.0));
  ASSERT_TRUE(fixed_double.setup(p, embedded::FixedAutoSettings{}).ok());
  const auto solve = [&](const StepData& step) {
    EXPECT_TRUE(fixed_double.update(step).ok());
    return fixed_double.solve();
  };
  ASSERT_EQ(solve(infeasible), SolveStatus::PrimalInfeasible);
  EXPECT_EQ(fixed_double.last_path(), embedded::FixedAutoPath::InteriorPoint);
  const int cold_iterations = fixed_double.info().iterations;
  ASSERT_GT(cold_iterations, 0);
  ASSERT_EQ(solve(infeasible), SolveStatus::PrimalInfeasible);
  EXPECT_EQ(fixed_double.info().iterations, 0);
  ASSERT_EQ(solve(hover), SolveStatus::Solved);
  EXPECT_NE(fixed_double.last_path(), embedded::FixedAutoPath::InteriorPoint);
  ASSERT_EQ(solve(infeasible), SolveStatus::PrimalInfeasible);
  EXPECT_EQ(fixed_double.last_path(), embedded::FixedAutoPath::InteriorPoint);
  EXPECT_EQ(fixed_double.info().iterations, cold_iterations);
}

TEST(FixedAutoSolver, RefusesWhatDoesNotFit) {
  const auto refused = [](const embedded::Check& c, const std::string& field) {
    EXPECT_FALSE(c.ok());
    EXPECT_EQ(std::string(c.field), field) << c.reason;
  };
  refused(fixed_double.setup(quadrotor::problem(31)), "N");
  embedded::FixedAutoSettings settings;
  settings.max_riccati_working_set = 94;  // (30 + 1) 3 = 93 is the capacity
  refused(fixed_double.setup(quadrotor::problem(5), settings), "settings.max_riccati_working_set");
  settings.max_riccati_working_set = 0;
  settings.riccati_batch_rows = -1;
  refused(fixed_double.setup(quadrotor::problem(5), settings), "settings");
  EXPECT_STREQ(settings.first_invalid(), "riccati_batch_rows: must be >= 0");
  settings.riccati_batch_rows = 8;
  settings.row_tolerance = -1;
  refused(fixed_double.setup(quadrotor::problem(5), settings), "settings");
  Problem wide = quadrotor::problem(5);
  wide.stages[2].Fu.conservativeResize(7, Eigen::NoChange);
  wide.stages[2].fu.conservativeResize(7);
  wide.stages[2].Fu.row(6).setZero();
  wide.stages[2].fu(6) = 1;
  wide.dims.lu[2] = 7;
  const embedded::Check c = fixed_double.setup(wide);
  refused(c, "stages[k].lu");
  EXPECT_EQ(c.stage, 2);
  // soft rows: none in a solver without room for them, and bad weights named
  refused(fixed_double.setup(quadrotor::soft_problem(5)), "soft rows");
  Problem negative = quadrotor::soft_problem(5);
  negative.stages[1].soft_x.l1[3] = -1;
  const embedded::Check weight = soft_double.setup(negative);
  refused(weight, "stages[k].soft_x");
  EXPECT_EQ(weight.stage, 1);
  EXPECT_STREQ(weight.reason, "a weight is negative");
  Problem on_theta = quadrotor::soft_problem(5);
  on_theta.terminal.soft.rows[14] = 14;  // the quadrotor's terminal rows 14..19 act on theta alone
  refused(soft_double.setup(on_theta), "terminal.soft");
  // a bad step after a good setup
  ASSERT_TRUE(fixed_double.setup(quadrotor::problem(5)).ok());
  StepData step = StepData::zeros(quadrotor::problem(5).dims);
  quadrotor::set_constant_oracle(step);
  step.x_hat(3) = std::nan("");
  refused(fixed_double.update(step), "step.x_hat");
  EXPECT_EQ(fixed_double.solve(), SolveStatus::NotRun);  // no step was taken in
}

}  // namespace
}  // namespace lbmpc
