// DARE, dlqr, Schur stability, stabilisability and the steady-state parameterisation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lbmpc/design/lqr.hpp"
#include "lbmpc/design/steady_state.hpp"
#include "support/input_error.hpp"

namespace lbmpc::design {
namespace {

// The Riccati recursion P <- A'PA - A'PB (R + B'PB)^{-1} B'PA + Q iterated to convergence: an
// independent (slow, linear) check of the doubling algorithm.
Eigen::MatrixXd riccati_recursion(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                  const Eigen::MatrixXd& R) {
  Eigen::MatrixXd P = Q;
  for (int k = 0; k < 200000; ++k) {
    const Eigen::MatrixXd BtPA = B.transpose() * P * A;
    Eigen::MatrixXd Pn = A.transpose() * P * A - BtPA.transpose() * (R + B.transpose() * P * B).ldlt().solve(BtPA) + Q;
    Pn = 0.5 * (Pn + Pn.transpose());
    const double change = (Pn - P).cwiseAbs().maxCoeff();
    P = Pn;
    if (change <= 1e-15 * P.cwiseAbs().maxCoeff()) break;
  }
  return P;
}

TEST(Dare, ScalarUnstableSystemMatchesTheClosedForm) {
  // a = 2, b = q = r = 1: P = 4P - 4P^2 / (1 + P) + 1, i.e. P^2 - 4P - 1 = 0, P = 2 + sqrt 5.
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  const LqrResult r = dlqr(2 * one, one, one, one);
  ASSERT_EQ(r.status, DareStatus::Solved);
  const double P = 2 + std::sqrt(5.0);
  EXPECT_NEAR(r.P(0, 0), P, 1e-13);
  EXPECT_NEAR(r.K(0, 0), -2 * P / (1 + P), 1e-13);  // u = K x (MATLAB's -dlqr)
  EXPECT_LT(std::abs(2 + r.K(0, 0)), 1.0);
  EXPECT_LT(r.residual, 1e-14);
}

TEST(Dare, RandomStabilisableSystemsAgreeWithTheRiccatiRecursion) {
  std::mt19937 gen(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 6, m = 1 + trial % 3;
    Eigen::MatrixXd A(n, n), B(n, m), L(n, n), S(m, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = normal(gen) / std::sqrt(static_cast<double>(n)) * 1.3;  // often unstable
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) B(i, j) = normal(gen);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) L(i, j) = normal(gen);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) S(i, j) = normal(gen);
    const Eigen::MatrixXd Q = L * L.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd R = S * S.transpose() + 0.1 * Eigen::MatrixXd::Identity(m, m);
    ASSERT_TRUE(is_stabilisable(A, B)) << trial;
    const LqrResult r = dlqr(A, B, Q, R);
    ASSERT_EQ(r.status, DareStatus::Solved) << trial;
    EXPECT_LT(r.residual, 1e-12) << trial;
    EXPECT_LT(dare_residual(A, B, Q, R, r.P), 1e-12) << trial;
    EXPECT_TRUE(is_schur_stable(A + B * r.K)) << trial;
    EXPECT_LT(r.iterations, 40) << trial;  // quadratic convergence
    const Eigen::MatrixXd P = riccati_recursion(A, B, Q, R);
    EXPECT_LT((P - r.P).norm() / P.norm(), 1e-9) << trial;
  }
}

TEST(Dare, UnstabilisablePairIsDetectedAndNotSolved) {
  // the unstable mode 1.5 is not reached by B
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 1.5, 0, 0, 0.5;
  B << 0, 1;
  EXPECT_FALSE(is_stabilisable(A, B));
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(2, 2), R = Eigen::MatrixXd::Identity(1, 1);
  const LqrResult r = dlqr(A, B, Q, R);
  EXPECT_NE(r.status, DareStatus::Solved);
  // a stable uncontrollable mode is fine
  A(0, 0) = 0.9;
  EXPECT_TRUE(is_stabilisable(A, B));
  EXPECT_EQ(dlqr(A, B, Q, R).status, DareStatus::Solved);
}

TEST(Dare, BadShapesNameTheField) {
  const Eigen::MatrixXd I2 = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_NE(test::error_of([&] { (void)solve_dare(I2, Eigen::MatrixXd::Ones(3, 1), I2, Eigen::MatrixXd::Ones(1, 1)); })
                .find("B"),
            std::string::npos);
  Eigen::MatrixXd Qn = I2;
  Qn(0, 1) = std::nan("");
  EXPECT_NE(test::error_of([&] { (void)solve_dare(I2, Eigen::MatrixXd::Ones(2, 1), Qn, Eigen::MatrixXd::Ones(1, 1)); })
                .find("Q[0][1]"),
            std::string::npos);
}

TEST(Schur, SpectralRadiusAndStability) {
  Eigen::MatrixXd M(2, 2);
  M << 0, 1, -0.5, 0;  // eigenvalues +-i sqrt(0.5)
  EXPECT_NEAR(spectral_radius(M), std::sqrt(0.5), 1e-14);
  EXPECT_TRUE(is_schur_stable(M));
  EXPECT_FALSE(is_schur_stable(M, 0.5));
  M << 1, 1, 0, 1;  // Jordan block at 1: not Schur stable
  EXPECT_FALSE(is_schur_stable(M));
}

TEST(SteadyState, DoubleIntegratorWithPositionOutput) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 1, 0.1, 0, 1;
  B << 0.005, 0.1;
  C << 1, 0;
  Eigen::VectorXd s(2);
  s << 0.0, -0.2;  // a constant acceleration to be cancelled: u0 = 2
  const SteadyState ss = steady_state_parameterisation(A, B, s, C);
  ASSERT_EQ(ss.Lambda.cols(), 1);
  EXPECT_LT(steady_state_residual(A, B, s, ss), 1e-14);
  // [Lambda; Psi; C Lambda] orthonormal, canonical sign: Lambda = (1/sqrt 2, 0), Psi = 0
  EXPECT_NEAR(ss.Lambda(0, 0), 1 / std::sqrt(2.0), 1e-14);
  EXPECT_NEAR(ss.Lambda(1, 0), 0, 1e-14);
  EXPECT_NEAR(ss.Psi(0, 0), 0, 1e-14);
  // minimum-norm offset: u0 = 2 cancels s, the velocity -0.1 cancels the input's position step
  // 0.005 u0, the position (free) is 0
  EXPECT_NEAR(ss.Lambda0(0), 0, 1e-12);
  EXPECT_NEAR(ss.Lambda0(1), -0.1, 1e-12);
  EXPECT_NEAR(ss.Psi0(0), 2, 1e-12);
}

TEST(SteadyState, RankDeficientPlantIsAnErrorNamingTheModel) {
  // A rank-deficient plant (no steady state for every output) is an error naming the model.
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2), B = Eigen::MatrixXd::Zero(2, 1), C(1, 2);
  C << 1, 0;
  const std::string msg = test::error_of([&] { (void)steady_state_parameterisation(A, B, Eigen::VectorXd::Ones(2), C); });
  EXPECT_NE(msg.find("model"), std::string::npos) << msg;
}

}  // namespace
}  // namespace lbmpc::design
