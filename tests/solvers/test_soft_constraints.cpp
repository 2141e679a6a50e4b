// Soft state and terminal rows (docs/problem.md, "Soft constraints") in every solver, against the
// independent references of tests/data/generate_soft_references.py (cvxopt with the slacks as
// explicit variables): hard-infeasible problems softened, random problems whose L1 weights are
// below their multipliers, and the exact penalty (L1 above every multiplier: the hard answer).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <utility>

#include "lbmpc/io.hpp"
#include "lbmpc/solver.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

using test::ReferenceCase;

std::unique_ptr<QpSolver> solver_for(const Problem& problem, SolverKind kind) {
  SolverOptions options;
  options.kind = kind;
  std::unique_ptr<QpSolver> solver;
  const Error e = make_solver(problem, options, solver);
  EXPECT_TRUE(e.ok()) << e.message;
  return solver;
}

// Each state's box among stage 0's rows on it alone: its centre and half width (0 and 1 for
// every state when some side is open).
std::pair<Eigen::VectorXd, Eigen::VectorXd> state_box(const Problem& p) {
  const Eigen::MatrixXd& Fx = p.stages[0].Fx;
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(p.dims.n, inf), lower = -upper;
  for (Eigen::Index r = 0; r < Fx.rows(); ++r) {
    Eigen::Index i = 0;
    if ((Fx.row(r).array() != 0).count() != 1) continue;
    const double a = Fx.row(r).cwiseAbs().maxCoeff(&i), bound = p.stages[0].fx(r) / a;
    if (Fx(r, i) > 0) upper(i) = std::min(upper(i), bound);
    else lower(i) = std::max(lower(i), -bound);
  }
  if (!upper.allFinite() || !lower.allFinite()) return {Eigen::VectorXd::Zero(p.dims.n), Eigen::VectorXd::Ones(p.dims.n)};
  return {0.5 * (upper + lower), 0.5 * (upper - lower)};
}

// The solver's answer against the reference: u0, c and the objective (penalty included) to 1e-6
// relative, every slack to 1e-6 of the largest, the hard rows satisfied, and the reported slacks
// those of the returned trajectories.
void expect_matches(const ReferenceCase& ref, SolverKind kind) {
  const std::string what = ref.name + " (" + std::string(to_string(kind)) + ")";
  auto solver = solver_for(ref.problem, kind);
  ASSERT_TRUE(solver);
  ASSERT_TRUE(solver->update(ref.step).ok());
  const SolveStatus status = solver->solve();
  if (ref.status == "primal_infeasible") {
    EXPECT_EQ(status, SolveStatus::PrimalInfeasible) << what;
    return;
  }
  ASSERT_EQ(status, SolveStatus::Solved) << what;
  const Solution& sol = solver->solution();
  EXPECT_LT(test::relative_difference(sol.u0(), ref.u0), 1e-6) << what;
  EXPECT_LT(test::relative_difference(sol.c, ref.c), 1e-6) << what;
  EXPECT_NEAR(sol.objective, ref.objective, 1e-6 * std::max(1.0, std::abs(ref.objective))) << what;
  ASSERT_EQ(sol.slack.size(), ref.slack.size()) << what;
  const double scale = std::max(1.0, ref.slack.cwiseAbs().maxCoeff());
  EXPECT_LT((sol.slack - ref.slack).cwiseAbs().maxCoeff(), 1e-6 * scale) << what;
  EXPECT_LT((sol.slack - test::soft_slacks(ref.problem, sol)).cwiseAbs().maxCoeff(), 1e-9 * scale) << what;
  EXPECT_LT(test::max_hard_violation(ref.problem, sol), 1e-7) << what;
  EXPECT_NEAR(solver->info().max_slack, ref.slack.size() ? ref.slack.maxCoeff() : 0.0, 1e-6 * scale) << what;
  EXPECT_EQ(solver->info().softened, ref.slack.size() && ref.slack.maxCoeff() > 1e-5) << what;
}

class SoftCases : public ::testing::TestWithParam<SolverKind> {};

TEST_P(SoftCases, HardInfeasibleProblemsSoftenedAgreeWithCvxopt) {
  int cases = 0, still_infeasible = 0;
  for (const char* prefix : {"infeasible", "quad"}) {
    for (const ReferenceCase& ref : test::load_soft_cases(prefix)) {
      expect_matches(ref, GetParam());
      ++cases;
      still_infeasible += ref.status == "primal_infeasible";
    }
  }
  EXPECT_GE(cases, 16);
  EXPECT_EQ(still_infeasible, 3);  // the conflict of ref_infeasible_01 is in the input rows: hard
}

TEST_P(SoftCases, WeightsBelowTheMultipliersAgreeWithCvxopt) {
  const auto cases = test::load_soft_cases("random");
  ASSERT_GE(cases.size(), 12u);
  for (const ReferenceCase& ref : cases) {
    ASSERT_EQ(ref.status, "solved") << ref.name;
    ASSERT_GT(ref.slack.maxCoeff(), 1e-6) << ref.name;  // the case gives something up
    expect_matches(ref, GetParam());
  }
}

// The exact penalty: with the L1 weight above every multiplier of the hard problem the soft
// answer is the hard one, to 1e-8.
TEST_P(SoftCases, AnL1WeightAboveTheMultipliersGivesTheHardAnswer) {
  const auto cases = test::load_soft_cases("exact");
  ASSERT_GE(cases.size(), 6u);
  for (const ReferenceCase& ref : cases) {
    const std::string what = ref.name + " (" + std::string(to_string(GetParam())) + ")";
    auto soft = solver_for(ref.problem, GetParam());
    auto hard = solver_for(ref.problem.hardened(), GetParam());
    ASSERT_TRUE(soft && hard);
    ASSERT_TRUE(soft->update(ref.step).ok());
    ASSERT_TRUE(hard->update(ref.step).ok());
    ASSERT_EQ(soft->solve(), SolveStatus::Solved) << what;
    ASSERT_EQ(hard->solve(), SolveStatus::Solved) << what;
    EXPECT_LT(test::relative_difference(soft->solution().u0(), hard->solution().u0()), 1e-8) << what;
    EXPECT_LT(test::relative_difference(soft->solution().c, hard->solution().c), 1e-8) << what;
    EXPECT_NEAR(soft->solution().objective, hard->solution().objective,
                1e-8 * std::max(1.0, std::abs(hard->solution().objective))) << what;
    EXPECT_FALSE(soft->info().softened) << what;
    EXPECT_LT(soft->info().max_slack, 1e-8) << what;
  }
}

// The exact penalty on every feasible case at hand: the hard references of tests/data (random
// problems and the quadrotor) and the example systems (examples/systems/*.problem.json, at sampled
// states), every state and terminal row softened with an L1 weight twice the largest multiplier
// of the hard answer (+ 1e-3; and once with an L2 weight as well): the soft answer is the hard one
// to 1e-8, with no slack.
TEST_P(SoftCases, EveryFeasibleCaseSoftenedAboveItsMultipliersIsTheHardOne) {
  struct Case {
    std::string name;
    Problem problem;
    StepData step;
  };
  std::vector<Case> cases;
  for (const char* prefix : {"random", "quad"})
    for (const ReferenceCase& ref : test::load_reference_cases(prefix))
      if (ref.status == "solved") cases.push_back({ref.name, ref.problem, ref.step});
  const int references = static_cast<int>(cases.size());
  std::vector<std::string> systems;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(LBMPC_SOURCE_DIR) + "/examples/systems"))
    if (entry.path().string().size() > 13 && entry.path().string().ends_with(".problem.json"))
      systems.push_back(entry.path().string());
  std::sort(systems.begin(), systems.end());
  ASSERT_GE(systems.size(), 4u);
  std::mt19937 gen(35);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (const std::string& path : systems) {
    const Problem p = read_problem_file(path);
    auto hard = solver_for(p, SolverKind::SparseIpm);
    const auto [centre, half] = state_box(p);
    int kept = 0;
    for (int k = 0; k < 400 && kept < 6; ++k) {  // random states, further out as k grows
      StepData step = StepData::zeros(p.dims);
      const double radius = 0.05 * (1 + k / 10);
      for (int i = 0; i < p.dims.n; ++i) step.x_hat(i) = centre(i) + radius * half(i) * uni(gen);
      step.xstar.colwise() = centre + 0.9 * half;  // a target near a corner of the box: rows bind
      ASSERT_TRUE(hard->update(step).ok());
      if (hard->solve() != SolveStatus::Solved || hard->solution().multipliers.maxCoeff() < 1e-6) continue;
      cases.push_back({path.substr(path.rfind('/') + 1) + " #" + std::to_string(k), p, step});
      ++kept;
    }
    EXPECT_GE(kept, 3) << path << ": too few feasible states with a binding row";
  }
  ASSERT_GE(references, 30);
  int checked = 0;
  for (const Case& c : cases) {
    auto hard = solver_for(c.problem, GetParam());
    ASSERT_TRUE(hard->update(c.step).ok());
    ASSERT_EQ(hard->solve(), SolveStatus::Solved) << c.name;
    const double l1 = 2 * hard->solution().multipliers.cwiseAbs().maxCoeff() + 1e-3;
    for (double l2 : {0.0, 1.0}) {
      const std::string what = c.name + " l2 " + std::to_string(l2) + " (" + std::string(to_string(GetParam())) + ")";
      const Problem softened = c.problem.softened(l1, l2);
      ASSERT_GT(softened.soft_row_count(), 0) << what;
      auto soft = solver_for(softened, GetParam());
      ASSERT_TRUE(soft->update(c.step).ok());
      ASSERT_EQ(soft->solve(), SolveStatus::Solved) << what;
      EXPECT_LT(test::relative_difference(soft->solution().u, hard->solution().u), 1e-8) << what;
      EXPECT_LT(test::relative_difference(soft->solution().c, hard->solution().c), 1e-8) << what;
      EXPECT_NEAR(soft->solution().objective, hard->solution().objective,
                  1e-8 * std::max(1.0, std::abs(hard->solution().objective))) << what;
      EXPECT_FALSE(soft->info().softened) << what;
      ++checked;
    }
  }
  EXPECT_GE(checked, 2 * (references + 12));
}

// Far outside the feasible set: the example systems softened (l1 = 1e4; l2 0, and 5 where that is
// cheap) at states
// drawn at up to 1.5 times their state box's half widths, so that many rows are violated and
// capped. Every solver, with its default settings, answers every one (on such states the dense
// solver takes up to about 2200 working-set changes, past the 1000 of its earlier default:
// docs/dense.md), and the three agree: the objective to 1e-9, u0 to 1e-5 relative.
TEST(SoftFarStates, TheExampleSystemsAreAnsweredAlikeByEverySolver) {
  std::vector<std::string> systems;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(LBMPC_SOURCE_DIR) + "/examples/systems"))
    if (entry.path().string().ends_with(".problem.json")) systems.push_back(entry.path().string());
  std::sort(systems.begin(), systems.end());
  ASSERT_GE(systems.size(), 4u);
  std::mt19937 gen(36);
  std::uniform_real_distribution<double> uni(-1, 1);
  int softened = 0, solved = 0, most_changes = 0;
  for (const std::string& path : systems) {
    const Problem hard = read_problem_file(path);
    const auto [centre, half] = state_box(hard);
    for (double l2 : {0.0, 5.0}) {
      const Problem p = hard.softened(1e4, l2);
      // the dense solver's L2 rows are variables: with a thousand of them (the mass chain, the
      // quadrotor) a solve takes half a second, so those run L1 only
      if (l2 > 0 && p.soft_row_count() > 400) continue;
      std::vector<std::unique_ptr<QpSolver>> solvers;
      for (SolverKind kind : kAllSolverKinds) solvers.push_back(solver_for(p, kind));
      for (int k = 0; k < 10; ++k) {
        StepData step = StepData::zeros(p.dims);
        for (int i = 0; i < p.dims.n; ++i) step.x_hat(i) = centre(i) + 1.5 * half(i) * uni(gen);
        Eigen::VectorXd target(p.dims.n);
        for (int i = 0; i < p.dims.n; ++i) target(i) = centre(i) + 0.5 * half(i) * uni(gen);
        step.set_constant_reference(target);
        const std::string what = path.substr(path.rfind('/') + 1) + " l2 " + std::to_string(l2) + " #" + std::to_string(k);
        for (auto& s : solvers) {
          ASSERT_TRUE(s->update(step).ok()) << what;
          ASSERT_EQ(s->solve(), SolveStatus::Solved) << what << " (" << to_string(s->kind()) << ")";
        }
        const Solution& ipm = solvers[0]->solution();
        for (std::size_t j = 1; j < solvers.size(); ++j) {
          const Solution& other = solvers[j]->solution();
          EXPECT_LT(test::relative_difference(other.u0(), ipm.u0()), 1e-5) << what << " (" << to_string(solvers[j]->kind()) << ")";
          EXPECT_NEAR(other.objective, ipm.objective, 1e-9 * std::max(1.0, std::abs(ipm.objective))) << what;
        }
        softened += solvers[0]->info().softened;
        most_changes = std::max(most_changes, solvers[1]->info().iterations);
        ++solved;
      }
    }
  }
  EXPECT_GE(softened, solved / 2);  // most of them give rows up: the states are far out
  EXPECT_GT(most_changes, 1000) << "no state far enough out to need more than the old default";
  std::printf("%d states, %d softened, the dense solver's most working-set changes %d\n", solved, softened, most_changes);
}

INSTANTIATE_TEST_SUITE_P(Solvers, SoftCases,
                         ::testing::Values(SolverKind::SparseIpm, SolverKind::DenseActiveSet, SolverKind::Auto),
                         [](const auto& info) {
                           std::string name(to_string(info.param));
                           for (char& ch : name) if (ch == '-') ch = '_';
                           return name;
                         });

}  // namespace
}  // namespace lbmpc
