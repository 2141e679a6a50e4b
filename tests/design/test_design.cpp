// `design_problem` on examples/quadrotor.design.json reproduces quad_N5.bin (K, Qtf to 1e-8
// relative, the terminal set equal as a set by LPs, 36 irredundant rows) and gives the same closed
// loop; the maximal invariant set is invariant (LP and samples) or reports why not.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "lbmpc/design/design.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"

namespace lbmpc::design {
namespace {

const std::string kExample = std::string(LBMPC_SOURCE_DIR) + "/examples/quadrotor.design.json";

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

Polytope terminal_polytope(const Problem& p, const Eigen::MatrixXd& theta_map = Eigen::MatrixXd()) {
  Polytope P;
  P.H.resize(p.dims.lt, p.dims.n + p.dims.m);
  P.H << p.terminal.F_xTheta, (theta_map.size() ? p.terminal.F_theta * theta_map : p.terminal.F_theta);
  P.h = p.terminal.f_xTheta;
  return P;
}

PolytopeSettings tol(double t) {
  PolytopeSettings s;
  s.tolerance = t;
  return s;
}

TEST(Design, QuadrotorExampleReproducesQuadN5Bin) {
  const DesignSpec spec = read_design_spec_file(kExample);
  DesignReport report;
  const Problem designed = design_problem(spec, 5, &report);
  const Problem original = quadrotor::problem(5);
  EXPECT_LT(rel(designed.K, original.K), 1e-8);
  EXPECT_LT(rel(designed.Qtf, original.Qtf), 1e-8);
  EXPECT_LT(rel(designed.R, original.R), 1e-14);
  EXPECT_LT(rel(designed.Qt, original.Qt), 1e-14);
  EXPECT_EQ(designed.A, original.A);
  EXPECT_EQ(designed.B, original.B);
  EXPECT_EQ(designed.s, original.s);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(designed.stages[static_cast<std::size_t>(i)].Fx, original.stages[static_cast<std::size_t>(i)].Fx);
    EXPECT_LT((designed.stages[static_cast<std::size_t>(i)].fx - original.stages[static_cast<std::size_t>(i)].fx).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(designed.stages[static_cast<std::size_t>(i)].Fu, original.stages[static_cast<std::size_t>(i)].Fu);
    EXPECT_LT((designed.stages[static_cast<std::size_t>(i)].fu - original.stages[static_cast<std::size_t>(i)].fu).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_EQ(designed.dims.j, 1);
  EXPECT_EQ(designed.dims.lt, 36);
  EXPECT_EQ(report.terminal_rows, 36);
  const Polytope T = terminal_polytope(designed), T0 = terminal_polytope(original);
  const Containment a = contains(T0, T, tol(1e-7)), b = contains(T, T0, tol(1e-7));
  EXPECT_TRUE(a.contained) << a.max_violation;
  EXPECT_TRUE(b.contained) << b.max_violation;
  EXPECT_LT(std::abs(a.max_violation), 1e-7);  // the sets touch: equal, not just nested
  EXPECT_LT(std::abs(b.max_violation), 1e-7);
  // no redundant rows, in ours or in the original
  EXPECT_EQ(remove_redundant(T).rows(), 36);
  EXPECT_EQ(remove_redundant(T0).rows(), 36);
}

TEST(Design, CanonicalThetaBasisGivesTheSameSetAfterTheChangeOfBasis) {
  DesignSpec spec = read_design_spec_file(kExample);
  const Eigen::MatrixXd paper_basis = spec.theta_basis;  // [Lambda; Psi] of MATLAB's null()
  spec.theta_basis.resize(0, 0);
  DesignReport report;
  const Problem designed = design_problem(spec, 5, &report);
  // the canonical basis of the quadrotor: Lambda = [e_x, e_y, e_z] / sqrt 2, Psi = 0
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(10, 3);
  expected(0, 0) = expected(4, 1) = expected(8, 2) = 1 / std::sqrt(2.0);
  EXPECT_LT((report.steady.Lambda - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(report.steady.Psi.cwiseAbs().maxCoeff(), 1e-12);
  // theta_paper = T theta_ours with Lambda_ours = Lambda_paper T: F_theta_paper T acts on theta_ours
  const Eigen::MatrixXd T = paper_basis.topRows(10).colPivHouseholderQr().solve(report.steady.Lambda);
  EXPECT_LT((T.transpose() * T - Eigen::MatrixXd::Identity(3, 3)).cwiseAbs().maxCoeff(), 1e-9);  // a rotation
  const Problem original = quadrotor::problem(5);
  const Polytope ours = terminal_polytope(designed), theirs = terminal_polytope(original, T);
  EXPECT_TRUE(contains(ours, theirs, tol(1e-7)).contained);
  EXPECT_TRUE(contains(theirs, ours, tol(1e-7)).contained);
  EXPECT_EQ(designed.dims.lt, 36);
}

TEST(Design, DesignedProblemGivesTheSameClosedLoopAsTheBuiltIn) {
  const Problem designed = design_problem(read_design_spec_file(kExample), 5);
  const Problem original = quadrotor::problem(5);
  StepData step = StepData::zeros(original.dims);
  quadrotor::set_constant_oracle(step);
  step.x_hat = quadrotor::hover_state(-2.0);
  step.set_constant_reference(quadrotor::hover_state(-1.0));
  ClosedLoopSettings settings;
  settings.steps = 300;
  settings.disturbance = 0;
  const std::vector<SolverOptions> solvers{SolverOptions{}};
  const ScenarioResult a = run_closed_loop(designed, step, settings, solvers).front();
  const ScenarioResult b = run_closed_loop(original, step, settings, solvers).front();
  EXPECT_EQ(a.failures, 0);
  EXPECT_EQ(b.failures, 0);
  ASSERT_EQ(a.applied.size(), b.applied.size());
  double worst = 0;
  for (std::size_t k = 0; k < a.applied.size(); ++k) worst = std::max(worst, (a.applied[k] - b.applied[k]).cwiseAbs().maxCoeff());
  // K, Qtf agree to ~1e-14 and the terminal set to ~1e-10 (rows); the IPM solves to ~1e-9, so the
  // inputs (thrust ~14 N) agree far inside 1e-6 N.
  EXPECT_LT(worst, 1e-6);
}

// A double integrator tracking its position: small enough that the maximal set converges quickly.
TrackingSystem double_integrator(double w) {
  TrackingSystem sys;
  sys.A.resize(2, 2);
  sys.A << 1, 0.1, 0, 1;
  sys.B.resize(2, 1);
  sys.B << 0.005, 0.1;
  sys.s = Eigen::VectorXd::Zero(2);
  Eigen::MatrixXd C(1, 2);
  C << 1, 0;
  const LqrResult lqr = dlqr(sys.A, sys.B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
  sys.K_t = lqr.K;
  sys.steady = steady_state_parameterisation(sys.A, sys.B, sys.s, C);
  sys.X = Polytope::box(Eigen::Vector2d(-5, -2), Eigen::Vector2d(5, 2));
  sys.U = Polytope::box(Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1));
  sys.w_lower = Eigen::Vector2d(-0.1 * w, -w);
  sys.w_upper = Eigen::Vector2d(0.1 * w, w);
  return sys;
}

// Settings under which double_integrator(0.02)'s maximal set converges: the margin must exceed
// how far the disturbance pushes x from its steady state, or the fixed point is only reached in
// the limit.
MaximalSetSettings converging_settings() {
  MaximalSetSettings settings;
  settings.steady_state_margin = 0.3;
  settings.max_iterations = 60;
  return settings;
}

// "soft" in the spec (docs/design.md): the rows the guarantee was checked for, softened, with the
// suggested weight (the built-in soft variant's) or a given one; the hard rows stay as designed.
TEST(Design, SoftRowsWithTheSuggestedOrAGivenWeight) {
  DesignSpec spec = read_design_spec_file(kExample);
  spec.soft = SoftDesign{};
  DesignReport report;
  const Problem soft = design_problem(spec, 5, &report);
  const Problem hard = design_problem(read_design_spec_file(kExample), 5);
  EXPECT_EQ(soft.soft_row_count(), 5 * 20 + 30);
  EXPECT_EQ(report.soft_rows, 130);
  EXPECT_TRUE(report.soft_l1_suggested);
  EXPECT_GT(report.soft_suggestion.solved, 50);
  EXPECT_NEAR(report.soft_l1, 10 * report.soft_suggestion.p90_multiplier, 1e-9 * report.soft_l1);
  // the built-in variant's weight is this design's suggestion, to the sample's spread
  EXPECT_GT(quadrotor::kSoftL1, 0.5 * report.soft_l1);
  EXPECT_LT(quadrotor::kSoftL1, 2.0 * report.soft_l1);
  EXPECT_TRUE((soft.hardened().stages[2].fx.array() == hard.stages[2].fx.array()).all());
  EXPECT_NE(report.summary().find("soft: 130 rows"), std::string::npos) << report.summary();
  EXPECT_NE(design_report_to_json(report).find("\"soft\""), std::string::npos);
  spec.soft->l1 = 250.0;
  spec.soft->l2 = 2.0;
  spec.soft->terminal = false;
  const Problem given = design_problem(spec, 5, &report);
  EXPECT_EQ(given.soft_row_count(), 100);
  EXPECT_TRUE(given.terminal.soft.empty());
  EXPECT_FALSE(report.soft_l1_suggested);
  EXPECT_EQ(given.stages[4].soft_x.l1[7], 250.0);
  EXPECT_EQ(given.stages[4].soft_x.l2[7], 2.0);
}

TEST(MaximalSet, ConvergesAndIsDisturbanceInvariantByLpAndBySamples) {
  const TrackingSystem sys = double_integrator(0.02);
  const MaximalSetResult r = maximal_tracking_set(sys, converging_settings());
  std::string rows;
  for (int k : r.rows) rows += std::to_string(k) + " ";
  ASSERT_EQ(r.status, MaximalSetStatus::Converged) << to_string(r.status) << " rows " << rows;
  std::cout << "maximal set: " << r.iterations << " iterations, rows " << rows << "\n";
  EXPECT_GT(r.iterations, 1);
  const Polytope& O = r.set;
  const AugmentedDynamics dyn = augmented_dynamics(sys);
  // By LP: O ⊆ pre(O ⊖ (W x 0)), i.e. Az O + bz + W ⊆ O.
  Eigen::VectorXd lo = Eigen::VectorXd::Zero(3), hi = Eigen::VectorXd::Zero(3);
  lo.head(2) = sys.w_lower;
  hi.head(2) = sys.w_upper;
  const Polytope pre = preimage(pontryagin_difference_box(O, lo, hi), dyn.Az, dyn.bz);
  EXPECT_TRUE(contains(pre, O, tol(1e-8)).contained);
  // Inside the constraints: x ∈ X and the terminal law's input ∈ U.
  EXPECT_TRUE(contains(tracking_constraints(sys, 0), O, tol(1e-9)).contained);
  // By samples: points of O stay in O under the worst-case (vertex) disturbances.
  std::mt19937 gen(3);
  const ChebyshevBall ball = chebyshev_ball(O);
  ASSERT_EQ(ball.status, LpStatus::Optimal);
  std::uniform_real_distribution<double> uni(-1, 1);
  int inside = 0;
  for (int k = 0; k < 4000; ++k) {
    const Eigen::Vector3d z(uni(gen) * 6, uni(gen) * 3, uni(gen) * 8);
    if (violation(O, z) > 0) continue;
    ++inside;
    for (double s0 : {-1.0, 1.0})
      for (double s1 : {-1.0, 1.0}) {
        Eigen::Vector3d w = Eigen::Vector3d::Zero();
        w(0) = s0 > 0 ? sys.w_upper(0) : sys.w_lower(0);
        w(1) = s1 > 0 ? sys.w_upper(1) : sys.w_lower(1);
        const Eigen::Vector3d next = dyn.Az * z + dyn.bz + w;
        EXPECT_LE(violation(O, next), 1e-9);
      }
  }
  EXPECT_GT(inside, 100);
}

// minus_disturbance: the construction's one redundancy pass on the lowered rows gives the same set
// as the maximal set lowered afterwards and made irredundant again, and the same rows.
TEST(MaximalSet, MinusDisturbanceEqualsTheDifferenceOfTheMaximalSet) {
  const TrackingSystem sys = double_integrator(0.02);
  MaximalSetSettings settings = converging_settings();
  const MaximalSetResult plain = maximal_tracking_set(sys, settings);
  settings.minus_disturbance = true;
  const MaximalSetResult lowered = maximal_tracking_set(sys, settings);
  ASSERT_EQ(plain.status, MaximalSetStatus::Converged);
  ASSERT_EQ(lowered.status, MaximalSetStatus::Converged);
  const Polytope reference = remove_redundant(minus_disturbance(plain.set, sys));
  EXPECT_EQ(lowered.set.rows(), reference.rows());
  EXPECT_TRUE(contains(reference, lowered.set, tol(1e-9)).contained);
  EXPECT_TRUE(contains(lowered.set, reference, tol(1e-9)).contained);
  EXPECT_FALSE(contains(lowered.set, plain.set, tol(1e-9)).contained);  // it did shrink
}

TEST(MaximalSet, IterationCapIsReportedAsNotConverged) {
  const TrackingSystem sys = double_integrator(0.02);
  MaximalSetSettings settings;
  settings.max_iterations = 1;
  const MaximalSetResult r = maximal_tracking_set(sys, settings);
  EXPECT_EQ(r.status, MaximalSetStatus::NotConverged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_GT(r.set.rows(), 0);
}

TEST(MaximalSet, TooLargeDisturbanceIsReportedAsEmpty) {
  // |w1| <= 1.5 per step on a velocity bounded by 2, input 1 * 0.1 per step: nothing is invariant
  const MaximalSetResult r = maximal_tracking_set(double_integrator(1.5));
  EXPECT_EQ(r.status, MaximalSetStatus::Empty);
}

TEST(MaximalSet, QuadrotorWithThePapersDisturbanceBoxIsEmpty) {
  // The W of quadrotor.md (0.1 per step on the velocities) admits no invariant set inside X: the
  // reason the paper uses the one-step approximation. The design reports it instead of writing a
  // problem with a set that is not invariant.
  DesignSpec spec = read_design_spec_file(kExample);
  spec.terminal_set = TerminalSetMethod::Maximal;
  spec.terminal_include_s = true;
  try {
    (void)design_problem(spec, 5);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("terminal.set"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lbmpc::design
