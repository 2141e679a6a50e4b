#pragma once
// Cholesky factorisation of the small input-sized blocks (m x m, m = 1..~10), with solves done by
// plain substitution loops: Eigen's LLT routes matrix right-hand sides through its blocked level-3
// triangular solver, whose set-up costs more than the whole solve at these sizes.
#include <Eigen/Dense>
#include <cmath>

namespace lbmpc::detail {

template <class S, int NU>
class SmallCholesky {
 public:
  using Square = Eigen::Matrix<S, NU, NU>;

  void resize(int m) { L_.setZero(m, m); }

  // Factors the lower triangle of a (A = L L'). False if a is not numerically positive definite.
  bool factor(const Square& a) {
    const int m = static_cast<int>(a.rows());
    for (int j = 0; j < m; ++j) {
      S d = a(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(j, k);
      if (!(d > 0) || !std::isfinite(d)) return false;
      const S ljj = std::sqrt(d);
      L_(j, j) = ljj;
      for (int i = j + 1; i < m; ++i) {
        S v = a(i, j);
        for (int k = 0; k < j; ++k) v -= L_(i, k) * L_(j, k);
        L_(i, j) = v / ljj;
      }
    }
    return true;
  }

  // x <- L^{-1} x (the lower factor alone), column by column.
  template <class X>
  void lower_solve_in_place(X&& x) const {
    const int m = static_cast<int>(L_.rows());
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      for (int i = 0; i < m; ++i) {
        S v = x(i, c);
        for (int k = 0; k < i; ++k) v -= L_(i, k) * x(k, c);
        x(i, c) = v / L_(i, i);
      }
    }
  }

  // x <- A^{-1} x, column by column.
  template <class X>
  void solve_in_place(X&& x) const {
    const int m = static_cast<int>(L_.rows());
    lower_solve_in_place(x);
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      for (int i = m - 1; i >= 0; --i) {
        S v = x(i, c);
        for (int k = i + 1; k < m; ++k) v -= L_(k, i) * x(k, c);
        x(i, c) = v / L_(i, i);
      }
    }
  }

 private:
  Square L_;
};

}  // namespace lbmpc::detail
