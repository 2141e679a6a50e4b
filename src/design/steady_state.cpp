// Steady-state parameterisation by SVD of M = [A - I, B, 0; C, 0, -I]. Its null space is unique
// but the SVD's basis of it is not (any rotation is as good), so the basis is made canonical:
// pick the d best-conditioned rows of the basis by a pivoted QR, rotate so that those rows form
// an upper-triangular block with a positive diagonal (a QR of that block), and the result does not
// depend on which orthonormal basis the SVD returned.
#include "lbmpc/design/steady_state.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "detail/checks.hpp"

namespace lbmpc::design {

Error SteadyStateSettings::validate() const {
  if (!(rank_tolerance > 0 && rank_tolerance < 1)) return Error::settings("rank_tolerance: must be in (0, 1)");
  return Error::none();
}

SteadyState steady_state_parameterisation(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                          const Eigen::VectorXd& s, const Eigen::MatrixXd& C,
                                          const SteadyStateSettings& settings) {
  throw_if_error(settings.validate());
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  throw_if_error(detail::check_matrix("A", A, n, n));
  throw_if_error(detail::check_matrix("B", B, n, m));
  throw_if_error(detail::check_vector("s", s, n));
  throw_if_error(detail::check_matrix("C", C, p, n));
  const Eigen::Index rows = n + p, cols = n + m + p;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
  M.block(0, 0, n, n) = A - Eigen::MatrixXd::Identity(n, n);
  M.block(0, n, n, m) = B;
  M.block(n, 0, p, n) = C;
  M.block(n, n + m, p, p) = -Eigen::MatrixXd::Identity(p, p);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double cut = settings.rank_tolerance * std::max(1.0, sv.size() > 0 ? sv[0] : 0.0);
  Eigen::Index rank = 0;
  while (rank < sv.size() && sv[rank] > cut) ++rank;
  if (rank < rows)
    throw InputError("model: [A - I, B; C, 0] has rank " + std::to_string(rank) + " < " + std::to_string(rows) +
                     ": not every output has a steady state (check A, B, C)");
  const Eigen::Index d = cols - rank;
  Eigen::MatrixXd V = svd.matrixV().rightCols(d);
  // Canonical rotation (see the file comment).
  if (d > 0) {
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> pivot(V.transpose());
    // The selected rows in ascending order, so that theta's components follow the state order.
    std::vector<Eigen::Index> sel(static_cast<std::size_t>(d));
    for (Eigen::Index k = 0; k < d; ++k) sel[static_cast<std::size_t>(k)] = pivot.colsPermutation().indices()[k];
    std::sort(sel.begin(), sel.end());
    Eigen::MatrixXd Vsel(d, d);
    for (Eigen::Index k = 0; k < d; ++k) Vsel.row(k) = V.row(sel[static_cast<std::size_t>(k)]);
    // Vsel = Q R (Householder QR of Vsel^T gives Vsel = R^T Q^T); V Q then has the rows Vsel Q = R^T,
    // lower triangular. Flip signs for a positive diagonal.
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Vsel.transpose());
    Eigen::MatrixXd Qm = qr.householderQ() * Eigen::MatrixXd::Identity(d, d);
    Eigen::MatrixXd Vr = V * Qm;
    for (Eigen::Index k = 0; k < d; ++k)
      if (Vr(sel[static_cast<std::size_t>(k)], k) < 0) Vr.col(k) *= -1;
    V = Vr;
  }
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(rows);
  rhs.head(n) = -s;
  const Eigen::VectorXd v0 = M.completeOrthogonalDecomposition().solve(rhs);
  SteadyState ss;
  ss.Lambda = V.topRows(n);
  ss.Psi = V.middleRows(n, m);
  ss.Lambda0 = v0.head(n);
  ss.Psi0 = v0.segment(n, m);
  return ss;
}

double steady_state_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXd& s,
                             const SteadyState& ss) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd AI = A - Eigen::MatrixXd::Identity(n, n);
  const double basis = (AI * ss.Lambda + B * ss.Psi).cwiseAbs().maxCoeff();
  const double offset = (AI * ss.Lambda0 + B * ss.Psi0 + s).cwiseAbs().maxCoeff();
  return std::max(basis, offset);
}

SteadyState change_basis(const SteadyState& ss, const Eigen::MatrixXd& T) {
  if (T.rows() != ss.Lambda.cols() || T.cols() != ss.Lambda.cols())
    throw InputError("change_basis: T must be " + detail::shape(ss.Lambda.cols(), ss.Lambda.cols()));
  SteadyState out = ss;
  out.Lambda = ss.Lambda * T;
  out.Psi = ss.Psi * T;
  return out;
}

}  // namespace lbmpc::design
