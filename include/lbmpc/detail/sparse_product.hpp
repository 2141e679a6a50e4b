#pragma once
// Products X M with a constant matrix M that is mostly zeros: the nominal A and B of a discretised
// mechanical system (the quadrotor's A has 21 nonzeros of 100, its B 6 of 30), in the interior
// point's factorisation. The learned At, Bt are dense in general; the nominal ones are known at
// setup, so their nonzeros are listed once and X M is a sum of scaled columns of X, vectorised
// along them. Above half full the dense product is used. Matrix-vector products (M x, M' x) go
// over the nonzeros only where Eigen has no SIMD for the scalar (a Cortex-M, where the dense
// product pays a multiply-add per entry, zero or not: the Riccati paths' row simulations at N = 30
// on the board); with SIMD a scalar loop was measured no faster than the vectorised dense product.
// The object lists the nonzeros only: the dense matrix stays with its owner, which passes it in
// (a fixed-size core holds one copy of A, not two). Header-only, no allocation for fixed sizes
// (the embeddable core uses it), no exceptions.
#include <Eigen/Core>
#include <cstdint>
#include <type_traits>

namespace lbmpc::detail {

template <class S, int Rows, int Cols>
class SparseProduct {
 public:
  static constexpr int kMaxEntries = (Rows == Eigen::Dynamic || Cols == Eigen::Dynamic) ? Eigen::Dynamic : Rows * Cols;
  using Matrix = Eigen::Matrix<S, Rows, Cols>;

  // Lists the nonzeros of `matrix` column by column (allocates for dynamic sizes only: call at setup).
  void set(const Matrix& matrix) {
    const Eigen::Index entries = matrix.size();
    row_.resize(entries);
    col_.resize(entries);
    value_.resize(entries);
    count_ = 0;
    for (Eigen::Index c = 0; c < matrix.cols(); ++c)
      for (Eigen::Index r = 0; r < matrix.rows(); ++r)
        if (matrix(r, c) != S(0)) {
          row_(count_) = static_cast<Position>(r);
          col_(count_) = static_cast<Position>(c);
          value_(count_) = matrix(r, c);
          ++count_;
        }
    sparse_ = 2 * count_ <= entries;
  }
  [[nodiscard]] bool sparse() const noexcept { return sparse_; }

  // out = X M (columns of X scaled and summed: vectorised along the rows of X); out != X. `dense`
  // is the matrix whose nonzeros set() listed.
  template <class X, class Out>
  void right_multiply(const X& x, const Matrix& dense, Out&& out) const noexcept {
    if (!sparse_) {
      out.noalias() = x * dense;
      return;
    }
    out.setZero();
    for (int k = 0; k < count_; ++k) out.col(col_(k)) += value_(k) * x.col(row_(k));
  }
  // out += X M
  template <class X, class Out>
  void add_right_multiply(const X& x, const Matrix& dense, Out&& out) const noexcept {
    if (!sparse_) {
      out.noalias() += x * dense;
      return;
    }
    for (int k = 0; k < count_; ++k) out.col(col_(k)) += value_(k) * x.col(row_(k));
  }
  // out = M x (Transposed: M' x) for vectors x, out (out != x): over the nonzeros without SIMD,
  // else the dense product.
  template <bool Transposed, class X, class Out>
  void multiply_vector(const Matrix& dense, const X& x, Out& out) const noexcept {
    if (kScalarLoop && sparse_) {
      multiply_vector_by_nonzeros<Transposed>(x, out);
    } else if constexpr (Transposed) {
      out.noalias() = dense.transpose().lazyProduct(x);
    } else {
      out.noalias() = dense.lazyProduct(x);
    }
  }
  // The same over the listed nonzeros whatever the matrix's density (what multiply_vector runs
  // without SIMD; public for its test on a host that has SIMD).
  template <bool Transposed, class X, class Out>
  void multiply_vector_by_nonzeros(const X& x, Out& out) const noexcept {
    out.setZero();
    for (int k = 0; k < count_; ++k) {
      if constexpr (Transposed)
        out(col_(k)) += value_(k) * x(row_(k));
      else
        out(row_(k)) += value_(k) * x(col_(k));
    }
  }

 private:
  // Matrix-vector products over the nonzeros: only without SIMD for S (see the top of the file).
  static constexpr bool kScalarLoop = !Eigen::internal::packet_traits<S>::Vectorizable;
  // Positions as bytes when both sizes are fixed and below 256 (the quadrotor's 10 x 10 A: 200
  // bytes instead of 800 in a fixed-size solver), else as ints.
  using Position = std::conditional_t<(Rows != Eigen::Dynamic && Cols != Eigen::Dynamic && Rows < 256 && Cols < 256),
                                      std::uint8_t, int>;
  Eigen::Matrix<Position, kMaxEntries, 1> row_, col_;
  Eigen::Matrix<S, kMaxEntries, 1> value_;
  int count_ = 0;
  bool sparse_ = false;
};

}  // namespace lbmpc::detail
