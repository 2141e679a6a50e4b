#pragma once
/// \file step_data.hpp
/// The per-step data of QP-LBMPC: state estimate, oracle (L, M, t) and references.
#include <Eigen/Dense>
#include <vector>

#include "lbmpc/error.hpp"
#include "lbmpc/problem.hpp"

namespace lbmpc {

/// Data that changes every control step. Size it with `StepData::zeros(dims)` once and overwrite
/// the members in place each step, so updating a solver allocates nothing.
struct StepData {
  Eigen::VectorXd x_hat;  ///< n, state estimate: xt_0 = xb_0 = x_hat
  Eigen::MatrixXd L;      ///< n x n oracle state correction, At = A + L (zero: no learning)
  Eigen::MatrixXd M;      ///< n x m oracle input correction, Bt = B + M
  Eigen::VectorXd t;      ///< n oracle offset, tt = s + t
  Eigen::MatrixXd xstar;  ///< n x N, column i is the target of xt_{i+1}
  Eigen::MatrixXd ustar;  ///< m x N input references; used only when `has_ustar` is true
  bool has_ustar = false; ///< false: ustar_i = pinv(Bt)(xstar_i - At xstar_i - tt), computed by the solver

  /// Zero data of the right sizes (no learning, zero references, default ustar).
  static StepData zeros(const Dimensions& dims);
  /// Shapes and finiteness against the problem's dimensions; the message names the field.
  [[nodiscard]] Error validate(const Dimensions& dims) const;
  /// Sets every column of xstar to `x` (same reference for all stages).
  void set_constant_reference(const Eigen::VectorXd& x);
};

}  // namespace lbmpc
