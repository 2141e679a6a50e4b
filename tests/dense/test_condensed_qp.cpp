// Condensing checked against direct simulation: the condensed objective and rows at random w must
// equal the cost and constraints evaluated on the trajectories simulated from w.
#include <gtest/gtest.h>

#include <random>

#include "lbmpc/condensed_qp.hpp"
#include "lbmpc/quadrotor.hpp"
#include "support/reference_cases.hpp"

namespace lbmpc {
namespace {

// Rows G w - b evaluated directly on simulated trajectories, in the condenser's order.
Eigen::VectorXd direct_rows(const Problem& p, const StepData& step, const Solution& sol) {
  Eigen::VectorXd rows(p.dims.total_inequalities());
  int r = 0;
  for (int i = 0; i < p.dims.N; ++i) {
    const auto& st = p.stages[i];
    rows.segment(r, st.Fu.rows()) = st.Fu * sol.u.col(i) - st.fu;
    r += st.Fu.rows();
    rows.segment(r, st.Fx.rows()) = st.Fx * sol.xb.col(i) - st.fx;
    r += st.Fx.rows();
  }
  const int j = p.dims.j;
  rows.tail(p.dims.lt) = p.terminal.F_xTheta * sol.xb.col(j - 1) + p.terminal.F_theta * sol.theta - p.terminal.f_xTheta;
  (void)step;
  return rows;
}

Solution sized_solution(const Dimensions& d) {
  Solution s;
  s.c.setZero(d.m, d.N);
  s.u.setZero(d.m, d.N);
  s.theta.setZero(d.m);
  s.xt.setZero(d.n, d.N);
  s.xb.setZero(d.n, d.N);
  return s;
}

void expect_consistent(const Problem& problem, const StepData& step, unsigned seed, const std::string& name) {
  Condenser condenser;
  ASSERT_TRUE(condenser.setup(problem).ok()) << name;
  ASSERT_TRUE(condenser.update(step).ok()) << name;
  const int nw = condenser.num_variables();
  ASSERT_EQ(nw, problem.dims.N * problem.dims.m + problem.dims.m);
  const Eigen::MatrixXd& H = condenser.H();
  EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12 * (1 + H.cwiseAbs().maxCoeff())) << name;
  EXPECT_EQ(H.rightCols(problem.dims.m).cwiseAbs().maxCoeff(), 0.0) << name;  // theta has no cost
  EXPECT_EQ(condenser.g().tail(problem.dims.m).cwiseAbs().maxCoeff(), 0.0) << name;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Solution sol = sized_solution(problem.dims);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd w(nw);
    for (int i = 0; i < nw; ++i) w(i) = normal(rng);
    condenser.expand(w, sol);
    const double condensed = 0.5 * w.dot(H * w) + condenser.g().dot(w) + condenser.constant();
    EXPECT_NEAR(condensed, sol.objective, 1e-9 * std::max(1.0, std::abs(sol.objective))) << name;
    const Eigen::VectorXd rows = condenser.G() * w - condenser.b();
    const Eigen::VectorXd direct = direct_rows(problem, step, sol);
    EXPECT_LT((rows - direct).cwiseAbs().maxCoeff(), 1e-9 * (1 + direct.cwiseAbs().maxCoeff())) << name;
  }
}

TEST(Condenser, MatchesSimulationOnRandomInstances) {
  const auto cases = test::load_reference_cases("random");
  ASSERT_FALSE(cases.empty());
  unsigned seed = 1;
  for (const auto& ref : cases) expect_consistent(ref.problem, ref.step, seed++, ref.name);
}

TEST(Condenser, MatchesSimulationOnTheQuadrotor) {
  for (int N : {1, 5, 30}) {
    const Problem p = quadrotor::problem(N);
    StepData step = StepData::zeros(p.dims);
    quadrotor::set_constant_oracle(step);
    step.x_hat = quadrotor::hover_state(-2.0);
    step.set_constant_reference(quadrotor::hover_state(-1.0));
    expect_consistent(p, step, 7u + N, "quad N=" + std::to_string(N));
  }
}

TEST(Condenser, RecomputesTheHessianOnlyWhenTheOracleChanges) {
  const Problem p = quadrotor::problem(10);
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  step.x_hat = quadrotor::hover_state(-2.0);
  Condenser condenser;
  ASSERT_TRUE(condenser.setup(p).ok());
  ASSERT_TRUE(condenser.update(step).ok());
  EXPECT_TRUE(condenser.hessian_changed());
  const Eigen::MatrixXd H0 = condenser.H();
  step.x_hat(8) = -1.5;
  step.t(2) = 0.3;  // t enters only the vectors
  ASSERT_TRUE(condenser.update(step).ok());
  EXPECT_FALSE(condenser.hessian_changed());
  EXPECT_EQ((condenser.H() - H0).cwiseAbs().maxCoeff(), 0.0);
  quadrotor::set_constant_oracle(step, 1.1);
  ASSERT_TRUE(condenser.update(step).ok());
  EXPECT_TRUE(condenser.hessian_changed());
  EXPECT_GT((condenser.H() - H0).cwiseAbs().maxCoeff(), 0.0);
  // The Hessian in c is positive definite: theta aside, the condensed QP is strictly convex.
  const int nu = condenser.num_variables() - p.dims.m;
  Eigen::LLT<Eigen::MatrixXd> llt(condenser.H().topLeftCorner(nu, nu));
  EXPECT_EQ(llt.info(), Eigen::Success);
}

TEST(Condenser, RejectsBadInput) {
  Condenser condenser;
  const Problem p = quadrotor::problem(5);
  StepData step = StepData::zeros(p.dims);
  EXPECT_EQ(condenser.update(step).code, ErrorCode::NotSetUp);
  ASSERT_TRUE(condenser.setup(p).ok());
  step.x_hat(3) = std::nan("");
  const Error e = condenser.update(step);
  EXPECT_FALSE(e.ok());
  EXPECT_NE(e.message.find("x_hat"), std::string::npos) << e.message;
}

}  // namespace
}  // namespace lbmpc
