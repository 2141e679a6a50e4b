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
  double objective = 0;   ///< cost including its constant terms and the soft rows' penalty
  /// Slack of every soft row: max(0, F_r xb - f_r) of the returned prediction (docs/problem.md,
  /// "Soft constraints"), Problem::soft_row_count() entries in problem order: stage 0's soft_x
  /// rows, stage 1's, ..., then the terminal set's. Empty for a problem without soft rows.
  Eigen::VectorXd slack;
  /// Multiplier lambda >= 0 of every inequality row, in problem order (stage 0's Fu rows, its Fx
  /// rows, stage 1's, ..., then the terminal rows): 0 at an inactive row, at most l1 + l2 sigma at
  /// a soft row. An L1 weight above a row's multiplier in the hard problem makes its penalty exact
  /// (docs/problem.md). Filled by SparseIpmSolver, DenseActiveSetSolver and AutoSolver when Solved;
  /// the compile-time-sized solvers do not keep them.
  Eigen::VectorXd multipliers;

  /// The input to apply now, u_0 = K x_hat + c_0.
  [[nodiscard]] Eigen::VectorXd u0() const { return u.col(0); }
  /// The largest slack (the worst violation of a softened row), 0 without soft rows.
  [[nodiscard]] double max_slack() const { return slack.size() ? slack.maxCoeff() : 0.0; }
};

}  // namespace lbmpc
