#pragma once
// Value checks shared by Problem::validate (messages built from strings) and the compile-time-sized
// solver (no heap: fixed-size matrices, results as enums). lbmpc::detail: not a public API.
#include <Eigen/Dense>

namespace lbmpc::detail {

enum class SpdDefect { None, NotSymmetric, NotPositiveDefinite, IllConditioned };

// Symmetric to the relative `tolerance` and positive definite with a Cholesky diagonal whose
// spread is at most 1e8 (condition number 1e16): Cholesky of a barely definite matrix succeeds.
// `x` is a plain matrix (fixed-size ones need no heap).
template <class Square>
SpdDefect spd_defect(const Square& x, double tolerance) {
  using Real = typename Square::Scalar;
  const Real scale = std::max(Real(1), x.cwiseAbs().maxCoeff());
  if ((x - x.transpose()).cwiseAbs().maxCoeff() > Real(tolerance) * scale) return SpdDefect::NotSymmetric;
  const Eigen::LLT<typename Square::PlainObject> llt(Real(0.5) * (x + x.transpose()));
  if (llt.info() != Eigen::Success) return SpdDefect::NotPositiveDefinite;
  const auto d = llt.matrixLLT().diagonal();
  if (d.minCoeff() <= 0 || (d.maxCoeff() / d.minCoeff()) > Real(1e8)) return SpdDefect::IllConditioned;
  return SpdDefect::None;
}

// Numerical rank of the columns of `F` (column-pivoted QR, `threshold` relative).
template <class Tall>
int column_rank(const Tall& F, double threshold = 1e-10) {
  Eigen::ColPivHouseholderQR<typename Tall::PlainObject> qr(F);
  qr.setThreshold(static_cast<typename Tall::Scalar>(threshold));
  return static_cast<int>(qr.rank());
}

}  // namespace lbmpc::detail
