#pragma once
// Dense kernels that never allocate, for the solvers on the condensed QP. Eigen's blocked LLT and
// matrix triangular solves take heap workspace above EIGEN_STACK_ALLOCATION_LIMIT, which would break
// the no-allocation guarantee of solve() at long horizons; these use level-2 operations only.
#include <Eigen/Dense>
#include <cmath>

namespace lbmpc::detail {

// a = (a + a') / 2 in place, without a temporary (covariance updates drift from symmetry).
inline void symmetrize_in_place(Eigen::MatrixXd& a) {
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = i + 1; j < a.cols(); ++j) a(i, j) = a(j, i) = 0.5 * (a(i, j) + a(j, i));
}

// In place: the lower triangle of `a` becomes L with a = L L' (strict upper triangle zeroed).
// Left-looking, one matrix-vector product per column. False when a pivot is not positive.
inline bool cholesky_in_place(Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double pivot = a(j, j) - a.row(j).head(j).squaredNorm();
    if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
    const double d = std::sqrt(pivot);
    a(j, j) = d;
    const Eigen::Index below = n - j - 1;
    if (below > 0) {
      a.col(j).tail(below).noalias() -= a.bottomLeftCorner(below, j) * a.row(j).head(j).transpose();
      a.col(j).tail(below) /= d;
    }
  }
  a.triangularView<Eigen::StrictlyUpper>().setZero();
  return true;
}

// j = L^{-T} (upper triangular) for a lower-triangular L, one triangular vector solve per column.
inline void inverse_transpose_lower(const Eigen::MatrixXd& lower, Eigen::MatrixXd& j) {
  const Eigen::Index n = lower.rows();
  j.setZero();
  for (Eigen::Index k = 0; k < n; ++k) {
    // Column k of L^{-T} solves L' x = e_k; only its first k + 1 entries are non-zero.
    auto x = j.col(k).head(k + 1);
    x(k) = 1.0;
    lower.topLeftCorner(k + 1, k + 1).transpose().triangularView<Eigen::Upper>().solveInPlace(x);
  }
}

}  // namespace lbmpc::detail
