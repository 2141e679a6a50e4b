// Tests of the embeddable solver core (lbmpc_core and the compile-time-sized solvers), built with
// -fno-exceptions -fno-rtti and without iostreams like the core itself, and without GoogleTest so
// that the same program runs cross-built for ARM under qemu-user (scripts/cross_test.sh).
// The problems are the quadrotor reference cases of tests/data (solutions from CVXOPT; one soft), turned
// into headers of arrays by scripts/export_header.py at build time. Exit code: number of failures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string_view>
#include <type_traits>

#include "fixed_solvers.hpp"
#include "lbmpc/embedded/problem_views.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "ref_quad_far_N30.hpp"
#include "ref_quad_far_N5.hpp"
#include "ref_quad_hover_N30.hpp"
#include "ref_quad_hover_N5.hpp"
#include "ref_quad_left_N30.hpp"
#include "ref_quad_left_N5.hpp"
#include "ref_quad_left_N5_float.hpp"
#include "soft_quad_too_fast_N5.hpp"

namespace {

using lbmpc::ErrorCode;
using lbmpc::IpmSettings;
using lbmpc::SolveStatus;
using lbmpc::embedded::ProblemView;
using lbmpc::embedded::StepView;

using lbmpc::test::FixedDouble;
using lbmpc::test::FixedFloat;
// Large objects: static storage, as on a board.
FixedDouble fixed_double;
FixedFloat fixed_float;
lbmpc::test::FixedAutoDouble auto_double;
lbmpc::test::FixedAutoFloat auto_float;
lbmpc::test::FixedAutoSoftDouble soft_double;
lbmpc::test::FixedAutoSoftFloat soft_float;
using lbmpc::embedded::FixedAutoSettings;

int failures = 0;
int checks = 0;

void check(bool ok, const char* test, const char* what, double value = 0, double bound = 0) {
  ++checks;
  if (ok) return;
  ++failures;
  std::printf("FAIL %s: %s (%.3g, bound %.3g)\n", test, what, value, bound);
}

// max |a - b| / max(1, |b|) over the entries
template <class A, class B>
double relative_difference(const A& a, const B& b) {
  double worst = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double bi = static_cast<double>(b.data()[i]);
    worst = std::max(worst, std::abs(static_cast<double>(a.data()[i]) - bi) / std::max(1.0, std::abs(bi)));
  }
  return worst;
}

struct Reference {
  const char* name;
  const ProblemView<double>& problem;
  const StepView<double>& step;
  const double* expected_u0;
  double expected_objective;
};

const Reference kReferences[] = {
    {"hover N=5", ref_quad_hover_N5::problem, ref_quad_hover_N5::step, ref_quad_hover_N5::expected_u0,
     ref_quad_hover_N5::expected_objective},
    {"left N=5", ref_quad_left_N5::problem, ref_quad_left_N5::step, ref_quad_left_N5::expected_u0,
     ref_quad_left_N5::expected_objective},
    {"far N=5", ref_quad_far_N5::problem, ref_quad_far_N5::step, ref_quad_far_N5::expected_u0,
     ref_quad_far_N5::expected_objective},
    {"hover N=30", ref_quad_hover_N30::problem, ref_quad_hover_N30::step, ref_quad_hover_N30::expected_u0,
     ref_quad_hover_N30::expected_objective},
    {"left N=30", ref_quad_left_N30::problem, ref_quad_left_N30::step, ref_quad_left_N30::expected_u0,
     ref_quad_left_N30::expected_objective},
    {"far N=30", ref_quad_far_N30::problem, ref_quad_far_N30::step, ref_quad_far_N30::expected_u0,
     ref_quad_far_N30::expected_objective},
};

// Every solver against CVXOPT, and the compile-time-sized solver against the dynamic one.
void reference_cases() {
  for (const Reference& ref : kReferences) {
    const Eigen::Map<const Eigen::Vector3d> expected(ref.expected_u0);
    check(fixed_double.setup(ref.problem).ok(), ref.name, "fixed double: setup");
    check(fixed_double.update(ref.step).ok(), ref.name, "fixed double: update");
    check(fixed_double.solve() == SolveStatus::Solved, ref.name, "fixed double: solved");
    const Eigen::Vector3d u0 = fixed_double.solution().u.col(0);
    check(relative_difference(u0, expected) <= 1e-6, ref.name, "fixed double: u0 vs CVXOPT",
          relative_difference(u0, expected), 1e-6);
    const double objective_error =
        std::abs(fixed_double.solution().objective - ref.expected_objective) / (1 + std::abs(ref.expected_objective));
    check(objective_error <= 1e-7, ref.name, "fixed double: objective vs CVXOPT", objective_error, 1e-7);

    check(fixed_float.setup(ref.problem, IpmSettings::single_precision()).ok(), ref.name, "fixed float: setup");
    check(fixed_float.update(ref.step).ok(), ref.name, "fixed float: update");
    check(fixed_float.solve() == SolveStatus::Solved, ref.name, "fixed float: solved");
    const Eigen::Vector3d u0_float = fixed_float.solution().u.col(0).cast<double>();
    check(relative_difference(u0_float, expected) <= 1e-4, ref.name, "fixed float: u0 vs CVXOPT",
          relative_difference(u0_float, expected), 1e-4);

    // the automatic solver: its Riccati paths or the interior point, the same optimum
    check(auto_double.setup(ref.problem).ok(), ref.name, "auto double: setup");
    check(auto_double.update(ref.step).ok(), ref.name, "auto double: update");
    check(auto_double.solve() == SolveStatus::Solved, ref.name, "auto double: solved");
    const Eigen::Vector3d u0_auto = auto_double.solution().u.col(0);
    check(relative_difference(u0_auto, expected) <= 1e-6, ref.name, "auto double: u0 vs CVXOPT",
          relative_difference(u0_auto, expected), 1e-6);
    check(auto_float.setup(ref.problem, FixedAutoSettings::single_precision()).ok(), ref.name, "auto float: setup");
    check(auto_float.update(ref.step).ok(), ref.name, "auto float: update");
    check(auto_float.solve() == SolveStatus::Solved, ref.name, "auto float: solved");
    const Eigen::Vector3d u0_auto_float = auto_float.solution().u.col(0).cast<double>();
    check(relative_difference(u0_auto_float, expected) <= 1e-4, ref.name, "auto float: u0 vs CVXOPT",
          relative_difference(u0_auto_float, expected), 1e-4);

    // the dynamic solver of the same problem: the same code, so the same numbers
    const lbmpc::Problem problem = lbmpc::embedded::to_problem(ref.problem);
    lbmpc::StepData step = lbmpc::StepData::zeros(problem.dims);
    step.x_hat = Eigen::Map<const Eigen::VectorXd>(ref.step.x_hat, 10);
    step.L = Eigen::Map<const Eigen::MatrixXd>(ref.step.L, 10, 10);
    step.M = Eigen::Map<const Eigen::MatrixXd>(ref.step.M, 10, 3);
    step.t = Eigen::Map<const Eigen::VectorXd>(ref.step.t, 10);
    step.xstar = Eigen::Map<const Eigen::MatrixXd>(ref.step.xstar, 10, problem.dims.N);
    for (lbmpc::Precision precision : {lbmpc::Precision::Double, lbmpc::Precision::Single}) {
      const bool single = precision == lbmpc::Precision::Single;
      lbmpc::SparseIpmSolver dynamic;
      const IpmSettings settings = single ? IpmSettings::single_precision() : IpmSettings{};
      check(dynamic.setup(problem, settings, precision).ok(), ref.name, "dynamic: setup");
      check(dynamic.update(step).ok(), ref.name, "dynamic: update");
      check(dynamic.solve() == SolveStatus::Solved, ref.name, "dynamic: solved");
      const double bound = single ? 1e-6 : 1e-12;
      const lbmpc::Solution& s = dynamic.solution();
      const double du = single ? relative_difference(fixed_float.solution().u, s.u)
                               : relative_difference(fixed_double.solution().u, s.u);
      const double dxt = single ? relative_difference(fixed_float.solution().xt, s.xt)
                                : relative_difference(fixed_double.solution().xt, s.xt);
      check(du <= bound, ref.name, single ? "fixed vs dynamic float: u" : "fixed vs dynamic double: u", du, bound);
      check(dxt <= bound, ref.name, single ? "fixed vs dynamic float: xt" : "fixed vs dynamic double: xt", dxt, bound);
    }
  }
  // a problem given as float arrays
  check(fixed_float.setup(ref_quad_left_N5_float::problem, IpmSettings::single_precision()).ok(), "float view",
        "setup");
  check(fixed_float.update(ref_quad_left_N5_float::step).ok(), "float view", "update");
  check(fixed_float.solve() == SolveStatus::Solved, "float view", "solved");
  const Eigen::Vector3d u0 = fixed_float.solution().u.col(0).cast<double>();
  const Eigen::Map<const Eigen::Vector3d> expected(ref_quad_left_N5::expected_u0);
  check(relative_difference(u0, expected) <= 1e-4, "float view", "u0 vs CVXOPT", relative_difference(u0, expected),
        1e-4);
}

// A soft case (every state and terminal row soft, the hard problem infeasible: vy beyond its bound)
// from its generated header: the soft arrays reach the solver, whose answer is CVXOPT's (with the
// slacks as variables); a solver without soft capacity refuses the problem.
void soft_reference_case() {
  namespace ref = soft_quad_too_fast_N5;
  const char* name = "soft too fast N=5";
  const Eigen::Map<const Eigen::Vector3d> expected(ref::expected_u0);
  check(soft_double.setup(ref::problem).ok(), name, "auto double: setup");
  check(soft_double.update(ref::step).ok(), name, "auto double: update");
  check(soft_double.solve() == SolveStatus::Solved, name, "auto double: solved");
  const double du = relative_difference(soft_double.solution().u.col(0), expected);
  check(du <= 1e-6, name, "auto double: u0 vs CVXOPT", du, 1e-6);
  const double objective_error =
      std::abs(soft_double.solution().objective - ref::expected_objective) / (1 + std::abs(ref::expected_objective));
  check(objective_error <= 1e-7, name, "auto double: objective (penalty included) vs CVXOPT", objective_error, 1e-7);
  const double slack_error = std::abs(soft_double.info().max_slack - ref::expected_max_slack);
  check(slack_error <= 1e-6, name, "auto double: largest slack vs CVXOPT", slack_error, 1e-6);
  check(soft_double.info().softened, name, "auto double: softened");

  check(soft_float.setup(ref::problem, FixedAutoSettings::single_precision()).ok(), name, "auto float: setup");
  check(soft_float.update(ref::step).ok(), name, "auto float: update");
  check(soft_float.solve() == SolveStatus::Solved, name, "auto float: solved");
  const Eigen::Vector3d u0_float = soft_float.solution().u.col(0).cast<double>();
  const double du_float = relative_difference(u0_float, expected);
  check(du_float <= 1e-4, name, "auto float: u0 vs CVXOPT", du_float, 1e-4);

  const lbmpc::embedded::Check refused = fixed_double.setup(ref::problem);
  check(refused.code == ErrorCode::InvalidDimensions && std::string_view(refused.field) == "soft rows", name,
        "a solver without soft capacity refuses soft rows");
}

// A closed loop on the nominal model (the left step of the reference, then back, every 40
// steps), warm-started: float against double, step by step, for the interior point and for the
// automatic solver (whose double u0 is also checked against the interior point's).
template <class Double, class Float, class Settings>
void closed_loop_float_vs_double(Double& in_double, Float& in_float, const Settings& d_settings,
                                 const Settings& f_settings, const char* name) {
  const ProblemView<double>& p = ref_quad_left_N30::problem;
  check(in_double.setup(p, d_settings).ok(), name, "double setup");
  check(in_float.setup(p, f_settings).ok(), name, "float setup");
  // the automatic solver's u0 against the interior point's (fixed_double), each step
  constexpr bool kVersusIpm = !std::is_same_v<Double, FixedDouble>;
  if constexpr (kVersusIpm) check(fixed_double.setup(p).ok(), name, "interior point setup");
  const Eigen::Map<const Eigen::MatrixXd> A(p.A, 10, 10), B(p.B, 10, 3);
  const Eigen::Map<const Eigen::VectorXd> s(p.s, 10);
  Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(ref_quad_left_N30::step.x_hat, 10);
  Eigen::MatrixXd xstar = Eigen::Map<const Eigen::MatrixXd>(ref_quad_left_N30::step.xstar, 10, p.N);
  const Eigen::VectorXd left = xstar.col(0), hold = x;
  StepView<double> step = ref_quad_left_N30::step;
  double worst = 0, worst_vs_ipm = 0;
  int unsolved = 0;
  for (int k = 0; k < 160; ++k) {
    const Eigen::VectorXd& target = (k / 40) % 2 == 0 ? left : hold;
    for (int i = 0; i < p.N; ++i) xstar.col(i) = target;
    step.x_hat = x.data();
    step.xstar = xstar.data();
    in_double.update(step);
    in_float.update(step);
    unsolved += in_double.solve() != SolveStatus::Solved;
    unsolved += in_float.solve() != SolveStatus::Solved;
    const Eigen::Vector3d ud = in_double.solution().u.col(0);
    const Eigen::Vector3d uf = in_float.solution().u.col(0).template cast<double>();
    worst = std::max(worst, relative_difference(uf, ud));
    if constexpr (kVersusIpm) {
      fixed_double.update(step);
      unsolved += fixed_double.solve() != SolveStatus::Solved;
      worst_vs_ipm = std::max(worst_vs_ipm, relative_difference(ud, fixed_double.solution().u.col(0)));
    }
    x = A * x + B * ud + s;
  }
  check(unsolved == 0, name, "every solve Solved", unsolved, 0);
  check(worst <= 1e-4, name, "float u0 vs double u0", worst, 1e-4);
  check(worst_vs_ipm <= 1e-6, name, "double u0 vs the interior point's", worst_vs_ipm, 1e-6);
}

// Bad input: a clear code and field, never a crash.
void bad_input() {
  using lbmpc::embedded::Check;
  const ProblemView<double>& good = ref_quad_left_N5::problem;
  const auto expect = [](const Check& c, ErrorCode code, const char* field, const char* test) {
    check(c.code == code && std::string_view(c.field) == field, test, "error code and field");
  };
  ProblemView<double> p = good;
  p.n = 9;
  expect(fixed_double.setup(p), ErrorCode::InvalidDimensions, "n", "n mismatch");
  p = good;
  p.N = 31;
  expect(fixed_double.setup(p), ErrorCode::InvalidDimensions, "N", "N above capacity");
  p = good;
  lbmpc::embedded::StageView<double> stages[5] = {good.stages[0], good.stages[1], good.stages[2], good.stages[3],
                                                  good.stages[4]};
  stages[2].lx = 21;
  p.stages = stages;
  const Check rows = fixed_double.setup(p);
  expect(rows, ErrorCode::InvalidDimensions, "stages[k].lx", "rows above capacity");
  check(rows.stage == 2, "rows above capacity", "stage index");

  double Qt[100], R[9], F_theta[36 * 3];
  std::copy(good.Qt, good.Qt + 100, Qt);
  std::copy(good.R, good.R + 9, R);
  std::copy(good.F_theta, good.F_theta + 108, F_theta);
  p = good;
  p.Qt = Qt;
  Qt[5] = std::numeric_limits<double>::quiet_NaN();
  expect(fixed_double.setup(p), ErrorCode::InvalidValue, "Qt", "NaN weight");
  p = good;
  p.R = R;
  R[1] = R[0] + 1;  // R(1,0) != R(0,1)
  expect(fixed_double.setup(p), ErrorCode::InvalidValue, "R", "non-symmetric weight");
  R[1] = R[3] = 0;
  R[0] = -1;
  expect(fixed_double.setup(p), ErrorCode::InvalidValue, "R", "indefinite weight");
  p = good;
  p.F_theta = F_theta;
  for (int r = 0; r < 36; ++r) F_theta[36 * 2 + r] = F_theta[r];  // column 2 = column 0
  expect(fixed_double.setup(p), ErrorCode::InvalidValue, "terminal.F_theta", "rank-deficient F_theta");
  IpmSettings settings;
  settings.eps_dual = -1;
  expect(fixed_double.setup(good, settings), ErrorCode::InvalidSettings, "settings", "bad settings");

  // a failed setup leaves the solver unusable until a good one
  expect(fixed_double.update(ref_quad_left_N5::step), ErrorCode::NotSetUp, "solver", "update after failed setup");
  check(fixed_double.solve() == SolveStatus::NotRun, "solve after failed setup", "NotRun");
  check(fixed_double.setup(good).ok(), "good setup", "ok");
  double x_hat[10];
  std::copy(ref_quad_left_N5::step.x_hat, ref_quad_left_N5::step.x_hat + 10, x_hat);
  x_hat[4] = std::numeric_limits<double>::infinity();
  StepView<double> step = ref_quad_left_N5::step;
  step.x_hat = x_hat;
  expect(fixed_double.update(step), ErrorCode::InvalidValue, "step.x_hat", "infinite state");
}

}  // namespace

int main() {
  reference_cases();
  soft_reference_case();
  {
    IpmSettings d_settings, f_settings = IpmSettings::single_precision();
    d_settings.warm_start = f_settings.warm_start = lbmpc::WarmStart::Shifted;
    closed_loop_float_vs_double(fixed_double, fixed_float, d_settings, f_settings, "closed loop");
    closed_loop_float_vs_double(auto_double, auto_float, FixedAutoSettings{}, FixedAutoSettings::single_precision(),
                                "closed loop, auto");
  }
  bad_input();
  std::printf("%d of %d checks passed (sizeof: double solver %zu bytes, float solver %zu bytes; auto %zu, %zu)\n",
              checks - failures, checks, sizeof(FixedDouble), sizeof(FixedFloat), sizeof(auto_double),
              sizeof(auto_float));
  return failures == 0 ? 0 : 1;
}
