// SparseProduct (products with the nominal A and B by their nonzeros) against Eigen's dense
// products, for sparse and dense matrices, fixed and dynamic sizes, double and float.
#include <gtest/gtest.h>

#include <random>

#include "lbmpc/detail/sparse_product.hpp"
#include "lbmpc/quadrotor.hpp"

namespace {

using lbmpc::detail::SparseProduct;

template <class S, int R, int C>
void expect_same_products(const Eigen::Matrix<S, R, C>& M, double tolerance) {
  SparseProduct<S, R, C> product;
  product.set(M);
  const Eigen::Index rows = M.rows(), cols = M.cols();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1, 1);
  const auto random = [&](Eigen::Index r, Eigen::Index c) {
    Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> X(r, c);
    for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = static_cast<S>(uniform(rng));
    return X;
  };
  const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> X = random(7, rows);
  const auto scale = static_cast<S>(1 + M.cwiseAbs().maxCoeff());

  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> XM = random(7, cols);
  product.right_multiply(X, M, XM);
  EXPECT_LE((XM - X * M).cwiseAbs().maxCoeff(), tolerance * scale) << "X M";
  const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> start_m = random(7, cols);
  XM = start_m;
  product.add_right_multiply(X, M, XM);
  EXPECT_LE((XM - start_m - X * M).cwiseAbs().maxCoeff(), tolerance * scale) << "+= X M";
  // M x and M' x, by the nonzeros and by the dispatch (the dense product where there is SIMD)
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const Vec x = random(cols, 1), y = random(rows, 1);
  Vec out(rows), out_t(cols);
  product.template multiply_vector_by_nonzeros<false>(x, out);
  EXPECT_LE((out - M * x).cwiseAbs().maxCoeff(), tolerance * scale) << "M x by the nonzeros";
  product.template multiply_vector_by_nonzeros<true>(y, out_t);
  EXPECT_LE((out_t - M.transpose() * y).cwiseAbs().maxCoeff(), tolerance * scale) << "M' x by the nonzeros";
  out.setConstant(S(9));
  product.template multiply_vector<false>(M, x, out);
  EXPECT_LE((out - M * x).cwiseAbs().maxCoeff(), tolerance * scale) << "M x";
  out_t.setConstant(S(9));
  product.template multiply_vector<true>(M, y, out_t);
  EXPECT_LE((out_t - M.transpose() * y).cwiseAbs().maxCoeff(), tolerance * scale) << "M' x";
}

TEST(SparseProduct, TheQuadrotorsNominalModelIsListedByItsNonzeros) {
  const lbmpc::Problem p = lbmpc::quadrotor::problem(5);
  SparseProduct<double, 10, 10> a;
  a.set(p.A);
  SparseProduct<double, 10, 3> b;
  b.set(p.B);
  EXPECT_TRUE(a.sparse());
  EXPECT_TRUE(b.sparse());
  expect_same_products<double, 10, 10>(p.A, 1e-15);
  expect_same_products<double, 10, 3>(p.B, 1e-15);
  expect_same_products<float, 10, 10>(p.A.cast<float>(), 1e-6);
}

TEST(SparseProduct, ADenseMatrixTakesTheDenseProduct) {
  Eigen::Matrix<double, 10, 10> M = Eigen::Matrix<double, 10, 10>::Random();
  SparseProduct<double, 10, 10> dense;
  dense.set(M);
  EXPECT_FALSE(dense.sparse());
  expect_same_products<double, 10, 10>(M, 1e-14);
}

TEST(SparseProduct, DynamicSizesAndAnAllZeroMatrix) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6, 4);
  M(0, 3) = 2.5;
  M(5, 0) = -1;
  M(2, 2) = 0.125;
  expect_same_products<double, Eigen::Dynamic, Eigen::Dynamic>(M, 1e-15);
  expect_same_products<double, Eigen::Dynamic, Eigen::Dynamic>(Eigen::MatrixXd::Zero(3, 5), 0);
}

}  // namespace
