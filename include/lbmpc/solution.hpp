#pragma once
/// \file solution.hpp
/// Primal solution of a QP-LBMPC problem.
#include <Eigen/Dense>

namespace lbmpc {

/// The optimiser of the QP. Columns are stages; sized at solver setup.
struct Solution {
  Eigen::MatrixXd c;      ///< m x N, decision variables c_0..c_{N-1}
  Eigen::MatrixXd u;      ///< m x N, inputs u_i = K xb_i + c_i
  Eigen::VectorXd theta;  ///< m, steady-state parameter of the terminal set (not unique)
  Eigen::MatrixXd xt;     ///< n x N, learned-model predictions xt_1..xt_N
  Eigen::MatrixXd xb;     ///< n x N, nominal-model predictions xb_1..xb_N
  double objective = 0;   ///< cost including its constant terms

  /// The input to apply now, u_0 = K x_hat + c_0.
  [[nodiscard]] Eigen::VectorXd u0() const { return u.col(0); }
};

}  // namespace lbmpc
