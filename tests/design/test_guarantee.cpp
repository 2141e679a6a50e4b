// The guarantee of `lbmpc design` (issue 17), on the systems of examples/systems/:
// - the maximal set is the same set as the plain fixed-point iteration (an independent, slow
//   construction) on the double integrator;
// - check_guarantee says "yes" for the maximal designs and "no" for the paper's one-step set on the
//   mass chain, and a set it rejects does break a nominal closed loop (so "no" is not vacuous);
// - closed loops with random disturbances inside W (uniform and at the vertices) and a learned
//   model that changes every step: zero infeasible QPs, true states inside X, wherever the design
//   said "invariant".
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "lbmpc/design/design.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/solver.hpp"

namespace lbmpc::design {
namespace {

const std::string kSystems = std::string(LBMPC_SOURCE_DIR) + "/examples/systems/";

// Under AddressSanitizer (scripts/sanitize.sh) the loops run a tenth of their steps: there they
// look for memory errors, which a thousand steps exercise as well as ten thousand; the Release
// suite flies them in full.
#ifdef __SANITIZE_ADDRESS__
constexpr int kLoopDivisor = 10;
#else
constexpr int kLoopDivisor = 1;
#endif

enum class Noise { None, Uniform, Vertices };

struct Loop {
  bool first_solved = false;  // the start is inside the feasible region (what the guarantee assumes)
  int infeasible = 0;       // QPs the solver proved infeasible
  int other_failures = 0;   // any other status but Solved
  double worst_state = -1;  // largest violation of X by the true state (distance; <= 0 inside)
};

// The closed loop on the nominal model plus w: learned model L, M, t redrawn every step (within
// 5 % of the nominal entries, t within W), a new reference every 100 steps.
Loop fly(const Problem& p, const DesignSpec& spec, const Eigen::VectorXd& x0, int steps, Noise noise, unsigned seed) {
  std::unique_ptr<QpSolver> solver;
  SolverOptions options;
  options.kind = SolverKind::Auto;
  EXPECT_TRUE(make_solver(p, options, solver).ok());
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> uni(-1, 1);
  std::bernoulli_distribution coin(0.5);
  const int n = p.dims.n, m = p.dims.m;
  StepData step = StepData::zeros(p.dims);
  Eigen::VectorXd x = x0, target = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd centre = 0.5 * (spec.w_lower + spec.w_upper), radius = 0.5 * (spec.w_upper - spec.w_lower);
  Loop out;
  for (int k = 0; k < steps; ++k) {
    if (k % 100 == 0) {  // a reference anywhere in the middle half of X's bounding box
      for (int i = 0; i < n; ++i) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, i);
        const LpResult hi = maximise(spec.X, e), lo = maximise(spec.X, -e);
        const double a = hi.status == LpStatus::Optimal ? hi.value : 1, b = lo.status == LpStatus::Optimal ? -lo.value : -1;
        target[i] = 0.5 * (a + b) + 0.25 * (a - b) * uni(gen);
      }
    }
    step.x_hat = x;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) step.L(i, j) = 0.05 * p.A(i, j) * uni(gen);
      for (int j = 0; j < m; ++j) step.M(i, j) = 0.05 * p.B(i, j) * uni(gen);
      step.t[i] = centre[i] + radius[i] * uni(gen);
    }
    step.set_constant_reference(target);
    EXPECT_TRUE(solver->update(step).ok());
    const SolveStatus st = solver->solve();
    if (k == 0) out.first_solved = st == SolveStatus::Solved;
    Eigen::VectorXd u;
    if (st == SolveStatus::Solved) {
      u = p.K * x + solver->solution().c.col(0);
    } else {
      (st == SolveStatus::PrimalInfeasible ? out.infeasible : out.other_failures) += 1;
      u = p.K * x;
    }
    Eigen::VectorXd w = centre;
    for (int i = 0; i < n; ++i) {
      if (noise == Noise::Uniform) w[i] += radius[i] * uni(gen);
      if (noise == Noise::Vertices) w[i] += coin(gen) ? radius[i] : -radius[i];
    }
    if (noise == Noise::None) w.setZero();
    x = p.A * x + p.B * u + p.s + w;
    out.worst_state = std::max(out.worst_state, violation(spec.X, x));
  }
  return out;
}

struct Designed {
  DesignSpec spec;
  Problem problem;
  DesignReport report;
};

Designed design_file(const std::string& name, std::optional<TerminalSetMethod> method = std::nullopt) {
  Designed d;
  d.spec = read_design_spec_file(kSystems + name + ".design.json");
  if (method) d.spec.terminal_set = *method;
  d.problem = design_problem(d.spec, 0, &d.report);
  return d;
}

TEST(Guarantee, MaximalSetEqualsThePlainFixedPointIteration) {
  // The fixed point O_{k+1} = O_k ∩ pre(O_k ⊖ W) by polytope operations, with the same tightened
  // steady-state rows: slow, but a construction that shares nothing with the incremental one but
  // the LP solver.
  const Designed d = design_file("double_integrator");
  ASSERT_TRUE(d.report.guarantee.holds);
  const DesignSpec& sp = d.spec;
  TrackingSystem sys{sp.A, sp.B, sp.s, d.report.law.K_t, d.report.steady, sp.X, sp.U, sp.w_lower, sp.w_upper, true, {}};
  sys.X = pontryagin_difference_box(sp.X, sp.w_lower, sp.w_upper);  // the design's X ⊖ R_1 at j = 1
  const MaximalSetResult inc = maximal_tracking_set(sys, sp.maximal);
  ASSERT_EQ(inc.status, MaximalSetStatus::Converged);
  Polytope O = robust_tracking_constraints(sys, sp.maximal.steady_state_margin);
  const AugmentedDynamics dyn = augmented_dynamics(sys);
  bool converged = false;
  for (int k = 0; k < 200 && !converged; ++k) {
    const Polytope pre = preimage(minus_disturbance(O, sys), dyn.Az, dyn.bz);
    converged = contains(pre, O).contained;
    if (!converged) O = remove_redundant(intersect(O, pre));
  }
  ASSERT_TRUE(converged);
  PolytopeSettings tol;
  tol.tolerance = 1e-7;
  EXPECT_TRUE(contains(O, inc.set, tol).contained) << contains(O, inc.set, tol).max_violation;
  EXPECT_TRUE(contains(inc.set, O, tol).contained) << contains(inc.set, O, tol).max_violation;
}

TEST(Guarantee, OneStepSetOfTheMassChainFailsTheCheckAndBreaksANominalLoop) {
  // Issue 17's report: the one-step set with the defaults lets the nominal loop, without any
  // disturbance, turn infeasible. The check says no beforehand, and the loop shows it.
  DesignSpec spec = read_design_spec_file(kSystems + "mass_chain.design.json");
  spec.terminal_set = TerminalSetMethod::OneStep;
  spec.terminal_stage = 1;  // the defaults of the report
  Designed d{spec, Problem{}, DesignReport{}};
  d.problem = design_problem(spec, 0, &d.report);
  EXPECT_FALSE(d.report.guarantee.holds);
  EXPECT_GT(d.report.guarantee.worst_violation, 1e-3);
  EXPECT_NE(d.report.summary().find("invariant: no"), std::string::npos);
  EXPECT_NE(d.report.summary().find("warning"), std::string::npos);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(8);
  x0.head(4) << 2, -2, 2, -2;
  int broken = 0;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Loop loop = fly(d.problem, d.spec, x0, 2000, Noise::None, seed);
    broken += loop.infeasible + loop.other_failures;
  }
  EXPECT_GT(broken, 0);
}

void expect_guaranteed_loops(const std::string& name, const Eigen::VectorXd& x0, int steps) {
  const Designed d = design_file(name);
  ASSERT_TRUE(d.report.guarantee.holds) << d.report.summary();
  EXPECT_EQ(d.report.maximal_status, MaximalSetStatus::Converged);
  for (Noise noise : {Noise::Uniform, Noise::Vertices}) {
    const Loop loop = fly(d.problem, d.spec, x0, steps / kLoopDivisor, noise, 7);
    EXPECT_TRUE(loop.first_solved) << name << ": the start is not feasible";
    EXPECT_EQ(loop.infeasible, 0) << name;
    EXPECT_EQ(loop.other_failures, 0) << name;
    EXPECT_LE(loop.worst_state, 1e-6) << name << ": the true state left X";
  }
}

TEST(Guarantee, DoubleIntegratorLoopsStayFeasible) {
  expect_guaranteed_loops("double_integrator", Eigen::Vector2d(-4, 1), 10000);
}

TEST(Guarantee, MassChainLoopsStayFeasible) {
  // Masses at +-1 m (at +-2 m the springs hold more energy than the 1 N forces can take out
  // before a velocity passes 2 m/s: no QP of any horizon is feasible there).
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(8);
  x0.head(4) << 1, -1, 1, -1;
  expect_guaranteed_loops("mass_chain", x0, 10000);
}

TEST(Guarantee, BuildingLoopsStayFeasible) {
  Eigen::VectorXd x0(6);
  x0 << 20, 21, 22, 18, 18, 18;
  expect_guaranteed_loops("building", x0, 10000);
}

TEST(Guarantee, QuadrotorWithAFifthOfThePapersDisturbanceLoopsStayFeasible) {
  // The paper's W admits no invariant set; a fifth of it does (examples/systems/quadrotor).
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(10);
  x0[8] = -1;  // hovering at 1 m
  expect_guaranteed_loops("quadrotor", x0, 10000);
}

TEST(Guarantee, CommittedProblemsCarryTheirGuarantee) {
  // examples/systems/*.problem.json (scripts/make_example_systems.py --problems): each reads back,
  // its metadata says "invariant", and the check, run again on the file with the terminal law it
  // carries, agrees.
  for (const char* name : {"double_integrator", "mass_chain", "building", "quadrotor"}) {
    const std::string path = kSystems + name + ".problem.json";
    const Problem p = read_problem_file(path);
    const nlohmann::json meta = nlohmann::json::parse(read_text_file(path))["metadata"];
    EXPECT_EQ(meta["invariant"], true) << name;
    EXPECT_EQ(meta["terminal_rows"].get<int>(), p.dims.lt) << name;
    auto matrix = [](const nlohmann::json& rows) {
      Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
      for (Eigen::Index i = 0; i < M.rows(); ++i)
        for (Eigen::Index k = 0; k < M.cols(); ++k) M(i, k) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
      return M;
    };
    TerminalLaw law;
    law.K_t = matrix(meta["terminal_law"]["K_t"]);
    law.G = matrix(meta["terminal_law"]["G"]);
    law.g = Eigen::Map<const Eigen::VectorXd>(meta["terminal_law"]["g"].get<std::vector<double>>().data(), p.dims.m);
    const DesignSpec spec = read_design_spec_file(kSystems + name + ".design.json");
    PolytopeSettings tol;
    tol.tolerance = 1e-7;
    const GuaranteeCheck c = check_guarantee(p, law, spec.w_lower, spec.w_upper, tol);
    EXPECT_TRUE(c.holds) << name << ": " << c.worst_violation << " at " << c.worst_row;
    // and the file is what the spec designs today (same rows)
    DesignReport rep;
    if (std::string(name) != "mass_chain" && std::string(name) != "quadrotor") {  // the slow two are flown above
      const Problem again = design_problem(spec, 0, &rep);
      EXPECT_EQ(again.dims.lt, p.dims.lt) << name;
    }
  }
}

TEST(Guarantee, CheckRejectsASetThatIsNotInvariant) {
  // Push every terminal row of a guaranteed design outwards: the set grows beyond the maximal
  // invariant one, so invariance must fail.
  Designed d = design_file("double_integrator");
  ASSERT_TRUE(d.report.guarantee.holds);
  d.problem.terminal.f_xTheta.array() += 0.2;
  const GuaranteeCheck c = check_guarantee(d.problem, d.report.law, d.spec.w_lower, d.spec.w_upper);
  EXPECT_FALSE(c.holds);
  EXPECT_GT(c.worst_violation, 1e-3);
  EXPECT_NE(c.worst_condition, GuaranteeCondition::None);
  // Untightened stage constraints at j = 2 break the tube condition.
  DesignSpec spec = d.spec;
  spec.terminal_stage = 2;
  DesignReport rep;
  Problem p2 = design_problem(spec, 0, &rep);
  ASSERT_TRUE(rep.guarantee.holds) << rep.summary();
  p2.stages[0].fx = p2.stages[1].fx;  // stage 0 as tight as stage 1: no room for the error
  p2.stages[1].fx = spec.X.h;         // and stage 1 not tightened at all
  const GuaranteeCheck c2 = check_guarantee(p2, rep.law, spec.w_lower, spec.w_upper);
  EXPECT_FALSE(c2.holds);
  EXPECT_EQ(c2.worst_condition, GuaranteeCondition::StateTube) << c2.worst_row;
}

TEST(Guarantee, TerminalStageTwoUsesTheTubeAndStaysFeasible) {
  DesignSpec spec = read_design_spec_file(kSystems + "double_integrator.design.json");
  spec.terminal_stage = 3;
  DesignReport rep;
  const Problem p = design_problem(spec, 0, &rep);
  ASSERT_TRUE(rep.guarantee.holds) << rep.summary();
  // Stage constraints tighten along the tube up to j - 1, then stay.
  EXPECT_TRUE((p.stages[0].fx.array() >= p.stages[1].fx.array()).all());
  EXPECT_TRUE((p.stages[1].fx.array() >= p.stages[2].fx.array()).all());
  EXPECT_EQ(p.stages[2].fx, p.stages[5].fx);
  for (Noise noise : {Noise::Uniform, Noise::Vertices}) {
    const Loop loop = fly(p, spec, Eigen::Vector2d(-4, 1), 3000, noise, 11);
    EXPECT_TRUE(loop.first_solved);
    EXPECT_EQ(loop.infeasible + loop.other_failures, 0);
    EXPECT_LE(loop.worst_state, 1e-6);
  }
}

TEST(Guarantee, NoInvariantSetGivesTheLargestDisturbanceScaling) {
  DesignSpec spec = read_design_spec_file(kSystems + "double_integrator.design.json");
  spec.w_upper *= 40;
  spec.w_lower *= 40;
  try {
    (void)design_problem(spec);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("terminal.set"), std::string::npos) << what;
    EXPECT_NE(what.find("largest scaling of constraints.disturbance"), std::string::npos) << what;
    // The scale it names works, and a bit more than it does not.
    const auto at = what.find("with one is ");
    ASSERT_NE(at, std::string::npos) << what;
    const double scale = std::stod(what.substr(at + 12));
    EXPECT_GT(scale, 0);
    EXPECT_LT(scale, 1);
    DesignSpec ok = spec;
    ok.w_lower *= scale;
    ok.w_upper *= scale;
    DesignReport rep;
    EXPECT_NO_THROW((void)design_problem(ok, 0, &rep));
    EXPECT_TRUE(rep.guarantee.holds);
    DesignSpec too_much = spec;
    too_much.w_lower *= std::min(1.0, scale + 0.05);
    too_much.w_upper *= std::min(1.0, scale + 0.05);
    EXPECT_THROW((void)design_problem(too_much), InputError);
  }
}

TEST(Guarantee, DisturbanceLargerThanTheConstraintsIsOneLineNamingTheField) {
  DesignSpec spec = read_design_spec_file(kSystems + "double_integrator.design.json");
  spec.w_upper.setConstant(6);
  spec.w_lower.setConstant(-6);
  try {
    (void)design_problem(spec);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("constraints.disturbance"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace lbmpc::design
