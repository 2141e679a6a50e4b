// Validation of problems and step data: every kind of bad input names its field.
#include <gtest/gtest.h>

#include <limits>

#include "lbmpc/quadrotor.hpp"

namespace lbmpc {
namespace {

void expect_error(const Problem& p, ErrorCode code, const std::string& field) {
  const Error e = p.validate();
  EXPECT_EQ(e.code, code) << e.message;
  EXPECT_NE(e.message.find(field), std::string::npos) << "message '" << e.message << "' should name " << field;
}

TEST(Problem, QuadrotorIsValidAtEveryHorizon) {
  for (int N : {1, 5, 240}) {
    const Problem p = quadrotor::problem(N);
    EXPECT_TRUE(p.validate().ok()) << p.validate().message;
    EXPECT_EQ(p.dims.N, N);
    EXPECT_EQ(static_cast<int>(p.stages.size()), N);
    EXPECT_EQ(p.dims.lt, 36);
  }
}

TEST(Problem, QuadrotorGainIsStabilising) {
  const Problem p = quadrotor::problem(5);
  EXPECT_LT((p.A + p.B * p.K).eigenvalues().cwiseAbs().maxCoeff(), 1.0);
}

TEST(Problem, RejectsWrongShapes) {
  Problem p = quadrotor::problem(5);
  p.A.resize(10, 9);
  expect_error(p, ErrorCode::InvalidDimensions, "A");
  p = quadrotor::problem(5);
  p.stages[3].Fx.resize(20, 9);
  expect_error(p, ErrorCode::InvalidDimensions, "stages[3].Fx");
  p = quadrotor::problem(5);
  p.stages.pop_back();
  expect_error(p, ErrorCode::InvalidDimensions, "stages");
  p = quadrotor::problem(5);
  p.terminal.f_xTheta.resize(35);
  expect_error(p, ErrorCode::InvalidDimensions, "terminal.f_xTheta");
}

TEST(Problem, RejectsNonFiniteValues) {
  Problem p = quadrotor::problem(5);
  p.B(2, 1) = std::numeric_limits<double>::infinity();
  expect_error(p, ErrorCode::InvalidValue, "B[2][1]");
  p = quadrotor::problem(5);
  p.stages[1].fu(4) = std::numeric_limits<double>::quiet_NaN();
  expect_error(p, ErrorCode::InvalidValue, "stages[1].fu[4]");
}

TEST(Problem, RejectsBadWeights) {
  Problem p = quadrotor::problem(5);
  p.Qt(0, 1) += 1.0;
  expect_error(p, ErrorCode::InvalidValue, "Qt: not symmetric");
  p = quadrotor::problem(5);
  p.R(2, 2) = -1.0;
  expect_error(p, ErrorCode::InvalidValue, "R: not positive definite");
  p = quadrotor::problem(5);
  p.Qtf.setZero();
  expect_error(p, ErrorCode::InvalidValue, "Qtf: not positive definite");
}

TEST(Problem, RejectsRankDeficientFthetaAndBadJ) {
  Problem p = quadrotor::problem(5);
  p.terminal.F_theta.col(2) = p.terminal.F_theta.col(0);
  expect_error(p, ErrorCode::InvalidValue, "terminal.F_theta");
  p = quadrotor::problem(5);
  p.dims.j = 6;
  expect_error(p, ErrorCode::InvalidDimensions, "terminal.j");
  p.dims.j = 0;
  expect_error(p, ErrorCode::InvalidDimensions, "terminal.j");
}

TEST(Problem, WithHorizonRepeatsStagesAndKeepsTheTerminalSet) {
  const Problem p5 = quadrotor::problem(5);
  const Problem p12 = p5.with_horizon(12);
  ASSERT_TRUE(p12.validate().ok());
  EXPECT_EQ(p12.stages.size(), 12u);
  EXPECT_EQ(p12.stages[11].Fx, p5.stages[0].Fx);
  EXPECT_EQ(p12.terminal.F_xTheta, p5.terminal.F_xTheta);
  EXPECT_EQ(p12.dims.j, 1);
}

TEST(StepData, ValidationNamesTheField) {
  const Problem p = quadrotor::problem(5);
  StepData s = StepData::zeros(p.dims);
  EXPECT_TRUE(s.validate(p.dims).ok());
  s.L.resize(10, 9);
  Error e = s.validate(p.dims);
  EXPECT_EQ(e.code, ErrorCode::InvalidDimensions);
  EXPECT_NE(e.message.find("step.L"), std::string::npos);
  s = StepData::zeros(p.dims);
  s.has_ustar = true;
  s.ustar(1, 2) = std::numeric_limits<double>::quiet_NaN();
  e = s.validate(p.dims);
  EXPECT_EQ(e.code, ErrorCode::InvalidValue);
  EXPECT_NE(e.message.find("step.ustar[1][2]"), std::string::npos) << e.message;
}

// Soft rows (docs/problem.md): the weights and indices are checked, naming the field.
TEST(Problem, SoftRowsAreValidatedNamingTheField) {
  const Problem soft = quadrotor::soft_problem(5);
  EXPECT_TRUE(soft.validate().ok()) << soft.validate().message;
  EXPECT_TRUE(soft.has_soft_rows());
  EXPECT_FALSE(soft.hardened().has_soft_rows());
  EXPECT_EQ(soft.with_horizon(8).soft_row_count(), 8 * 20 + 30);
  Problem p = soft;
  p.stages[2].soft_x.l1[4] = -0.5;
  expect_error(p, ErrorCode::InvalidValue, "stages[2].soft_x.l1[4]");
  p = soft;
  p.stages[2].soft_x.l2[1] = std::numeric_limits<double>::quiet_NaN();
  expect_error(p, ErrorCode::InvalidValue, "stages[2].soft_x.l2[1]");
  p = soft;
  p.stages[0].soft_x.l1[3] = 0;  // and its l2 is 0 too
  expect_error(p, ErrorCode::InvalidValue, "stages[0].soft_x[3]");
  p = soft;
  p.stages[1].soft_x.rows[5] = 25;
  expect_error(p, ErrorCode::InvalidDimensions, "stages[1].soft_x.rows[5]");
  p = soft;
  std::swap(p.stages[1].soft_x.rows[2], p.stages[1].soft_x.rows[3]);
  expect_error(p, ErrorCode::InvalidValue, "stages[1].soft_x.rows[3]");
  p = soft;
  p.stages[4].soft_x.l2.resize(3);
  expect_error(p, ErrorCode::InvalidDimensions, "stages[4].soft_x.l2");
  p = soft;
  p.terminal.soft.rows[14] = 14;  // terminal rows 14..19 act on theta alone
  expect_error(p, ErrorCode::InvalidValue, "terminal.soft.rows[14]");
  p = quadrotor::problem(5);
  p.stages[3].soft_x = SoftRows::all(20, 1.0, 0.0);
  p.stages[3].soft_x.rows.push_back(20);
  p.stages[3].soft_x.l1.conservativeResize(21);
  p.stages[3].soft_x.l2.conservativeResize(21);
  p.stages[3].soft_x.l1[20] = p.stages[3].soft_x.l2[20] = 1.0;
  expect_error(p, ErrorCode::InvalidDimensions, "stages[3].soft_x.rows[20]");
}

}  // namespace
}  // namespace lbmpc
