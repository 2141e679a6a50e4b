#pragma once
// A block of inequality rows F x <= f acting on one vector (an input u_k or a nominal state xb).
// Most MPC constraints are boxes: each row has one nonzero. Such blocks are stored as (column,
// coefficient) pairs so that F x, F' y and F' D F cost O(rows) instead of O(rows * cols).
// `MaxRows` bounds the rows at compile time (inline storage) or is Eigen::Dynamic (heap, at setup).
#include <Eigen/Dense>

#include "lbmpc/detail/ipm/storage.hpp"

namespace lbmpc::detail {

template <class S, int Cols, int MaxRows = Eigen::Dynamic>
class RowBlock {
 public:
  using Rows = Eigen::Matrix<S, Eigen::Dynamic, Cols, Eigen::ColMajor, MaxRows, Cols>;

  // Copies F (rows x Cols, any scalar) and finds out whether it is a box.
  template <class Matrix>
  void assign(const Matrix& F) {
    F_ = F.template cast<S>();
    rows_ = static_cast<int>(F.rows());
    column_.assign(rows_, -1);
    coefficient_.assign(rows_, S(0));
    box_ = true;
    for (int r = 0; r < rows_; ++r) {
      int nonzeros = 0;
      for (int c = 0; c < F_.cols(); ++c)
        if (F_(r, c) != S(0)) {
          ++nonzeros;
          column_[r] = c;
          coefficient_[r] = F_(r, c);
        }
      if (nonzeros != 1) box_ = false;
    }
  }
  [[nodiscard]] int rows() const { return rows_; }
  // F itself (rows x Cols), whether or not it is a box.
  [[nodiscard]] const Rows& dense() const { return F_; }

  // out = F x
  template <class X, class Out>
  void multiply(const X& x, Out&& out) const {
    if (box_) {
      for (int r = 0; r < rows_; ++r) out[r] = coefficient_[r] * x[column_[r]];
    } else {
      out.noalias() = F_ * x;
    }
  }
  // out = F x - f (one multiply-subtract a row for a box)
  template <class X, class Rhs, class Out>
  void residual(const X& x, const Rhs& f, Out&& out) const {
    if (box_) {
      for (int r = 0; r < rows_; ++r) out[r] = coefficient_[r] * x[column_[r]] - f[r];
    } else {
      out.noalias() = F_ * x;
      out -= f;
    }
  }
  // out += F' y
  template <class Y, class Out>
  void add_transpose(const Y& y, Out&& out) const {
    if (box_) {
      for (int r = 0; r < rows_; ++r) out[column_[r]] += coefficient_[r] * y[r];
    } else {
      out.noalias() += F_.transpose() * y;
    }
  }
  // Q += F' diag(d) F
  template <class D, class Q>
  void add_weighted_gram(const D& d, Q&& q) const {
    if (box_) {
      for (int r = 0; r < rows_; ++r) q(column_[r], column_[r]) += coefficient_[r] * coefficient_[r] * d[r];
    } else {
      // one rank-one term a row, entry by entry: no scratch copy of F (a stage's F again, 800
      // bytes of a 20 x 10 block in float, in every stage of a fixed-size solver) and no
      // temporary, which a dynamic-size outer product would allocate
      for (int r = 0; r < rows_; ++r) {
        for (int c = 0; c < F_.cols(); ++c) {
          const S weighted = d[r] * F_(r, c);
          if (weighted == S(0)) continue;
          for (int i = 0; i < F_.cols(); ++i) q(i, c) += F_(r, i) * weighted;
        }
      }
    }
  }

 private:
  Rows F_;
  int rows_ = 0;
  bool box_ = true;
  StageVector<int, MaxRows> column_;
  StageVector<S, MaxRows> coefficient_;
};

}  // namespace lbmpc::detail
