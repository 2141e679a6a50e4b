#pragma once
// Least-squares steady inputs of the references for the learned model (lbmpc-qp.md):
//   ustar_k = pinv(Bt) (xstar_k - At xstar_k - tt).
// With Bt of full column rank (the usual case) pinv(Bt) = (Bt'Bt)^-1 Bt'; a rank-deficient Bt
// takes the complete orthogonal decomposition, of Bt's own type: on the heap for dynamic sizes
// (the one allocation of a host update), inside the object for fixed ones (a compile-time-sized
// solver allocates nothing even then, and carries no dynamic-size decomposition's code).
#include <Eigen/Dense>

namespace lbmpc::detail {

// `BtBt` (m x m), `llt` and `residual` (n) are caller-owned workspace sized at setup.
template <class MatAt, class MatBt, class VecTt, class TrajN, class MatBB, class Llt, class VecR, class TrajU>
void steady_inputs(const MatAt& At, const MatBt& Bt, const VecTt& tt, const TrajN& xstar,
                   MatBB& BtBt, Llt& llt, VecR&& residual, TrajU& ustar) {
  BtBt.noalias() = Bt.transpose() * Bt;
  llt.compute(BtBt);
  const auto diag = llt.matrixLLT().diagonal();
  using Real = typename MatBt::Scalar;
  const bool full_rank = llt.info() == Eigen::Success && diag.minCoeff() > Real(1e-7) * diag.maxCoeff();
  for (Eigen::Index k = 0; k < xstar.cols(); ++k) {
    residual = xstar.col(k) - tt;
    residual.noalias() -= At * xstar.col(k);
    if (full_rank) {
      ustar.col(k).noalias() = Bt.transpose() * residual;
      llt.solveInPlace(ustar.col(k));
    } else {
      using Dense = typename MatBt::PlainObject;
      using DenseVec = Eigen::Matrix<typename MatBt::Scalar, MatBt::RowsAtCompileTime, 1, Eigen::ColMajor,
                                     MatBt::MaxRowsAtCompileTime, 1>;
      ustar.col(k) = Eigen::CompleteOrthogonalDecomposition<Dense>(Bt).solve(DenseVec(residual));
    }
  }
}

}  // namespace lbmpc::detail
