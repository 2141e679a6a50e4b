// The compile-time-sized solver against SparseIpmSolver (the same algorithm with storage sized at
// setup): over warm-started closed loops with a varying oracle its solutions agree to 1e-12 in
// double and 1e-6 in float, also when the problem uses less than the capacity (shorter horizon,
// fewer rows per stage); and a Problem that does not fit is refused with the field named.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <cmath>

#include "fixed_solvers.hpp"
#include "lbmpc/quadrotor.hpp"
#include "support/closed_loops.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace lbmpc {
namespace {

// static storage: the solvers are hundreds of kilobytes
test::FixedDouble fixed_double;
test::FixedFloat fixed_float;

// Largest relative difference of u, xt, xb, theta and objective over a 300-step steps loop.
template <class Fixed>
double closed_loop_difference(Fixed& fixed, const Problem& p, Precision precision, WarmStart warm_start) {
  IpmSettings settings = precision == Precision::Single ? IpmSettings::single_precision() : IpmSettings{};
  settings.warm_start = warm_start;
  SparseIpmSolver dynamic;
  EXPECT_TRUE(dynamic.setup(p, settings, precision).ok());
  EXPECT_TRUE(fixed.setup(p, settings).ok());
  StepData step = StepData::zeros(p.dims);
  quadrotor::set_constant_oracle(step);
  const StepData base = step;
  Eigen::VectorXd x = quadrotor::hover_state(-1.0), hold = x, left = x;
  left(4) = -1.0;
  double worst = 0;
  int unsolved = 0;
  for (int k = 0; k < 300; ++k) {
    test::set_varying_oracle(step, base, k);
    test::set_steps_reference(step, k, left, hold);
    step.x_hat = x;
    EXPECT_TRUE(dynamic.update(step).ok());
    EXPECT_TRUE(fixed.update(step).ok());
    unsolved += dynamic.solve() != SolveStatus::Solved;
    unsolved += fixed.solve() != SolveStatus::Solved;
    const Solution& d = dynamic.solution();
    const auto& s = fixed.solution();
    using test::largest_relative_difference;
    worst = std::max({worst, largest_relative_difference(s.u, d.u), largest_relative_difference(s.xt, d.xt),
                      largest_relative_difference(s.xb, d.xb), largest_relative_difference(s.theta, d.theta),
                      std::abs(s.objective - d.objective) / std::max(1.0, std::abs(d.objective))});
    EXPECT_EQ(fixed.info().iterations, dynamic.info().iterations);
    x = p.A * x + p.B * d.u.col(0) + p.s;
  }
  EXPECT_EQ(unsolved, 0);
  return worst;
}

TEST(FixedIpmSolver, SameAnswersAsTheDynamicSolver) {
  for (int N : {5, 30}) {
    const Problem p = quadrotor::problem(N);
    for (WarmStart warm_start : {WarmStart::Cold, WarmStart::Shifted}) {
      SCOPED_TRACE("N = " + std::to_string(N) + ", warm start " + std::to_string(static_cast<int>(warm_start)));
      const double in_double = closed_loop_difference(fixed_double, p, Precision::Double, warm_start);
      const double in_float = closed_loop_difference(fixed_float, p, Precision::Single, warm_start);
      EXPECT_LE(in_double, 1e-12);
      EXPECT_LE(in_float, 1e-6);
      const std::string key = "N" + std::to_string(N) + "_warm" + std::to_string(static_cast<int>(warm_start));
      RecordProperty(key + "_double", test::format_number(in_double));  // --gtest_output=xml shows them
      RecordProperty(key + "_float", test::format_number(in_float));
    }
  }
}

TEST(FixedIpmSolver, ProblemSmallerThanTheCapacity) {
  // 8 of the 20 state rows per stage (the first 8: pitch, roll and velocity bounds) and N = 12
  Problem p = quadrotor::problem(12);
  for (int k = 0; k < p.dims.N; ++k) {
    p.dims.lx[k] = 8;
    p.stages[k].Fx = Eigen::MatrixXd(p.stages[k].Fx.topRows(8));
    p.stages[k].fx = Eigen::VectorXd(p.stages[k].fx.head(8));
  }
  ASSERT_TRUE(p.validate().ok());
  EXPECT_LE(closed_loop_difference(fixed_double, p, Precision::Double, WarmStart::Shifted), 1e-12);
}

TEST(FixedIpmSolver, RefusesWhatDoesNotFit) {
  const Problem too_long = quadrotor::problem(31);
  embedded::Check c = fixed_double.setup(too_long);
  EXPECT_EQ(c.code, ErrorCode::InvalidDimensions);
  EXPECT_STREQ(c.field, "N");

  Problem missing_stage = quadrotor::problem(5);
  missing_stage.stages.pop_back();
  EXPECT_STREQ(fixed_double.setup(missing_stage).field, "N");

  Problem short_rhs = quadrotor::problem(5);
  short_rhs.stages[3].fx = Eigen::VectorXd::Zero(19);  // Fx has 20 rows
  c = fixed_double.setup(short_rhs);
  EXPECT_EQ(c.code, ErrorCode::InvalidDimensions);
  EXPECT_STREQ(c.field, "stages[k].fx");
  EXPECT_EQ(c.stage, 3);
  Problem wrong_r = quadrotor::problem(5);
  wrong_r.R = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_STREQ(fixed_double.setup(wrong_r).field, "R");

  Problem indefinite = quadrotor::problem(5);
  indefinite.Qtf(3, 3) = -1;
  c = fixed_double.setup(indefinite);
  EXPECT_EQ(c.code, ErrorCode::InvalidValue);
  EXPECT_STREQ(c.field, "Qtf");
  EXPECT_STREQ(c.reason, "not positive definite");
  // the allocating validation says the same
  EXPECT_NE(indefinite.validate().message.find("Qtf: not positive definite"), std::string::npos);

  ASSERT_TRUE(fixed_double.setup(quadrotor::problem(5)).ok());
  StepData wrong = StepData::zeros(quadrotor::problem(6).dims);
  c = fixed_double.update(wrong);
  EXPECT_EQ(c.code, ErrorCode::InvalidDimensions);
  EXPECT_STREQ(c.field, "step");
  StepData nan = StepData::zeros(quadrotor::problem(5).dims);
  nan.M(2, 1) = std::nan("");
  c = fixed_double.update(nan);
  EXPECT_EQ(c.code, ErrorCode::InvalidValue);
  EXPECT_STREQ(c.field, "step.M");
}

}  // namespace
}  // namespace lbmpc
