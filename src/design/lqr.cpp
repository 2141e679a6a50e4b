// Riccati solver by the structured doubling algorithm. From A_0 = A, G_0 = B R^{-1} B', H_0 = Q:
//   W_k = I + G_k H_k,  A_{k+1} = A_k W_k^{-1} A_k,  G_{k+1} = G_k + A_k W_k^{-1} G_k A_k',
//   H_{k+1} = H_k + A_k' H_k W_k^{-1} A_k,
// H_k -> P quadratically (each step doubles the horizon of the underlying Riccati recursion), so
// 100 steps are far more than any well-posed problem needs; the result is then checked against
// the equation itself, since convergence of the iteration alone proves nothing about accuracy.
#include "lbmpc/design/lqr.hpp"

#include <cmath>
#include <complex>
#include <string>

#include "detail/checks.hpp"

namespace lbmpc::design {
namespace {

void check_lqr_data(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                    const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows(), m = B.cols();
  throw_if_error(detail::check_matrix("A", A, n, n));
  throw_if_error(detail::check_matrix("B", B, n, m));
  throw_if_error(detail::check_matrix("Q", Q, n, n));
  throw_if_error(detail::check_matrix("R", R, m, m));
  if (n == 0 || m == 0) throw InputError("A, B: need at least one state and one input");
}

}  // namespace

Error DareSettings::validate() const {
  if (max_iterations < 1) return Error::settings("max_iterations: must be >= 1");
  if (!(tolerance > 0 && tolerance < 1)) return Error::settings("tolerance: must be in (0, 1)");
  if (!(residual_tolerance > 0)) return Error::settings("residual_tolerance: must be > 0");
  return Error::none();
}

std::string_view to_string(DareStatus status) {
  switch (status) {
    case DareStatus::Solved: return "solved";
    case DareStatus::NotConverged: return "not_converged";
    case DareStatus::ResidualTooLarge: return "residual_too_large";
    case DareStatus::NumericalFailure: return "numerical_failure";
  }
  return "numerical_failure";
}

double dare_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& P) {
  const Eigen::MatrixXd BtPA = B.transpose() * P * A;
  const Eigen::MatrixXd S = R + B.transpose() * P * B;
  const Eigen::MatrixXd res = A.transpose() * P * A - P - BtPA.transpose() * S.ldlt().solve(BtPA) + Q;
  return res.norm() / std::max(1.0, P.norm());
}

DareResult solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& R, const DareSettings& settings) {
  check_lqr_data(A, B, Q, R);
  throw_if_error(settings.validate());
  const Eigen::Index n = A.rows();
  DareResult result;
  const Eigen::LDLT<Eigen::MatrixXd> Rf(0.5 * (R + R.transpose()));
  if (Rf.info() != Eigen::Success || !Rf.isPositive()) throw InputError("R: not positive definite");
  Eigen::MatrixXd Ak = A;
  Eigen::MatrixXd Gk = B * Rf.solve(B.transpose());
  Gk = 0.5 * (Gk + Gk.transpose());
  Eigen::MatrixXd Hk = 0.5 * (Q + Q.transpose());
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  bool converged = false;
  for (int k = 0; k < settings.max_iterations; ++k) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> W(I + Gk * Hk);
    const Eigen::MatrixXd WiA = W.solve(Ak);                 // W^{-1} A_k
    const Eigen::MatrixXd WiG = W.solve(Gk);                 // W^{-1} G_k
    Eigen::MatrixXd Hn = Hk + Ak.transpose() * Hk * WiA;
    Eigen::MatrixXd Gn = Gk + Ak * WiG * Ak.transpose();
    const Eigen::MatrixXd An = Ak * WiA;
    Hn = 0.5 * (Hn + Hn.transpose());
    Gn = 0.5 * (Gn + Gn.transpose());
    result.iterations = k + 1;
    if (!Hn.allFinite() || !Gn.allFinite() || !An.allFinite()) {
      result.status = DareStatus::NumericalFailure;
      return result;
    }
    const double change = (Hn - Hk).cwiseAbs().maxCoeff();
    Ak = An;
    Gk = Gn;
    Hk = Hn;
    if (change <= settings.tolerance * std::max(1e-300, Hk.cwiseAbs().maxCoeff())) {
      converged = true;
      break;
    }
  }
  result.P = Hk;
  result.residual = dare_residual(A, B, Q, R, Hk);
  if (!converged)
    result.status = DareStatus::NotConverged;
  else if (!(result.residual <= settings.residual_tolerance))
    result.status = DareStatus::ResidualTooLarge;
  else
    result.status = DareStatus::Solved;
  return result;
}

LqrResult dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
               const Eigen::MatrixXd& R, const DareSettings& settings) {
  const DareResult dare = solve_dare(A, B, Q, R, settings);
  LqrResult out;
  out.status = dare.status;
  out.iterations = dare.iterations;
  out.residual = dare.residual;
  out.P = dare.P;
  if (dare.P.size() == 0 || !dare.P.allFinite()) {
    out.status = DareStatus::NumericalFailure;
    return out;
  }
  const Eigen::MatrixXd S = R + B.transpose() * dare.P * B;
  out.K = -S.ldlt().solve(B.transpose() * dare.P * A);
  out.spectral_radius = spectral_radius(A + B * out.K);
  if (out.status == DareStatus::Solved && !(out.spectral_radius < 1)) out.status = DareStatus::NumericalFailure;
  return out;
}

double spectral_radius(const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols()) throw InputError("spectral_radius: matrix is not square");
  if (M.size() == 0) return 0;
  if (!M.allFinite()) return std::numeric_limits<double>::infinity();
  const Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

bool is_schur_stable(const Eigen::MatrixXd& M, double margin) { return spectral_radius(M) < 1 - margin; }

bool is_stabilisable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double margin, double rank_tolerance) {
  const Eigen::Index n = A.rows();
  if (A.cols() != n || B.rows() != n) throw InputError("is_stabilisable: A must be n x n and B n x m");
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) return false;
  const double scale = std::max({1.0, A.cwiseAbs().maxCoeff(), B.cwiseAbs().maxCoeff()});
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> lambda = es.eigenvalues()[i];
    if (std::abs(lambda) < 1 - margin) continue;
    Eigen::MatrixXcd M(n, n + B.cols());
    M.leftCols(n) = A.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(n, n);
    M.rightCols(B.cols()) = B.cast<std::complex<double>>();
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    if (svd.singularValues()[n - 1] <= rank_tolerance * scale) return false;
  }
  return true;
}

}  // namespace lbmpc::design
