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
    const int m = size();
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

  // x <- L^{-1} x (the lower factor alone). Row by row over all columns: one division a row,
  // not one an entry (a division costs a dozen multiplications' latency, and the Riccati
  // factorisation solves with 2n columns at every stage).
  template <class X>
  void lower_solve_in_place(X&& x) const {
    const int m = size();
    for (int i = 0; i < m; ++i) {
      const S inverse = S(1) / L_(i, i);
      for (Eigen::Index c = 0; c < x.cols(); ++c) {
        S v = x(i, c);
        for (int k = 0; k < i; ++k) v -= L_(i, k) * x(k, c);
        x(i, c) = v * inverse;
      }
    }
  }

  // x <- L'^{-1} x (the transposed factor alone), row by row as above.
  template <class X>
  void upper_solve_in_place(X&& x) const {
    const int m = size();
    for (int i = m - 1; i >= 0; --i) {
      const S inverse = S(1) / L_(i, i);
      for (Eigen::Index c = 0; c < x.cols(); ++c) {
        S v = x(i, c);
        for (int k = i + 1; k < m; ++k) v -= L_(k, i) * x(k, c);
        x(i, c) = v * inverse;
      }
    }
  }

  // x <- A^{-1} x.
  template <class X>
  void solve_in_place(X&& x) const {
    lower_solve_in_place(x);
    upper_solve_in_place(x);
  }

 private:
  // the order, known at compile time for a fixed NU (the loops then unroll)
  [[nodiscard]] int size() const { return NU == Eigen::Dynamic ? static_cast<int>(L_.rows()) : NU; }

  Square L_;
};

}  // namespace lbmpc::detail
