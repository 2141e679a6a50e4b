#pragma once
// The independent constraint check of the closed loops: a row a'v <= b holds when
// a'v <= b + tolerance (1 + |b|). Used to count violations by applied inputs, true states and
// solved plans, separately from what the solvers and the SafeController believe.
#include <Eigen/Dense>
#include <cmath>

namespace lbmpc::detail {

inline bool row_holds(double value, double bound, double tolerance) {
  return value <= bound + tolerance * (1.0 + std::abs(bound));
}

// Every row of F v <= f (false for NaN). Allocates nothing.
template <class Vector>
bool rows_hold(const Eigen::MatrixXd& F, const Eigen::VectorXd& f, const Eigen::MatrixBase<Vector>& v,
               double tolerance) {
  for (Eigen::Index i = 0; i < F.rows(); ++i)
    if (!row_holds(F.row(i).dot(v), f(i), tolerance)) return false;
  return true;
}

}  // namespace lbmpc::detail
