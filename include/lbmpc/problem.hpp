#pragma once
/// \file problem.hpp
/// The constant part of a QP-LBMPC problem (see docs/problem.md): nominal model, gain K, weights,
/// per-stage constraints and the tracking terminal set. Dimensions come first; `Problem::zeros`
/// sizes every member from them so the data can then be filled in place.
#include <Eigen/Dense>
#include <vector>

#include "lbmpc/error.hpp"

namespace lbmpc {

/// Sizes of a QP-LBMPC problem. Per-stage constraint counts may differ between stages.
struct Dimensions {
  int n = 0;             ///< state dimension
  int m = 0;             ///< input dimension (also the dimension of theta)
  int N = 0;             ///< horizon (number of inputs c_0..c_{N-1}), >= 1
  std::vector<int> lx;   ///< rows of Fx[i] (acting on xb_{i+1}), one entry per stage i = 0..N-1
  std::vector<int> lu;   ///< rows of Fu[i] (acting on u_i), one entry per stage i = 0..N-1
  int lt = 0;            ///< rows of the terminal set
  int j = 1;             ///< stage at which the terminal set acts on xb_j, 1 <= j <= N

  /// Same constraint counts `lx`, `lu` at every stage.
  static Dimensions uniform(int n, int m, int N, int lx, int lu, int lt, int j);
  /// Total number of inequality rows (all stages plus the terminal set).
  [[nodiscard]] int total_inequalities() const;
  /// Checks counts and ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Softened rows of one block of inequality rows `F x <= f` (docs/problem.md, "Soft constraints"):
/// each listed row r becomes `F_r x <= f_r + sigma_r` with a slack `sigma_r >= 0`, and the cost gets
/// `l1_r sigma_r + 1/2 l2_r sigma_r^2`. With `l1_r` above the row's multiplier in the hard problem
/// the soft optimum is the hard one whenever the hard problem is feasible (an exact penalty).
/// Rows not listed stay hard; empty (the default): every row of the block is hard.
struct SoftRows {
  std::vector<int> rows;  ///< indices of the softened rows in the block, strictly increasing
  Eigen::VectorXd l1;     ///< L1 (exact) weight of each listed row, >= 0, in the order of `rows`
  Eigen::VectorXd l2;     ///< L2 (quadratic) weight of each listed row, >= 0; l1 + l2 > 0 row by row

  [[nodiscard]] bool empty() const noexcept { return rows.empty(); }
  [[nodiscard]] int size() const noexcept { return static_cast<int>(rows.size()); }
  /// Rows 0..count-1 softened, all with the weights l1, l2.
  static SoftRows all(int count, double l1, double l2 = 0);
};

/// Polyhedral constraints of one stage i: `Fx xb_{i+1} <= fx` and `Fu u_i <= fu`.
struct StageConstraints {
  Eigen::MatrixXd Fx;  ///< lx[i] x n, acts on the nominal state xb_{i+1}
  Eigen::VectorXd fx;  ///< lx[i]
  Eigen::MatrixXd Fu;  ///< lu[i] x m, acts on the input u_i = K xb_i + c_i
  Eigen::VectorXd fu;  ///< lu[i]
  /// Soft rows of Fx (default none: all hard). The input rows Fu are actuator limits: always hard.
  SoftRows soft_x;
};

/// Tracking terminal set `F_xTheta xb_j + F_theta theta <= f_xTheta`.
struct TerminalSet {
  Eigen::MatrixXd F_xTheta;  ///< lt x n
  Eigen::MatrixXd F_theta;   ///< lt x m, full column rank
  Eigen::VectorXd f_xTheta;  ///< lt
  /// Soft terminal rows (default none: all hard). A row on theta alone (its F_xTheta row zero)
  /// cannot be softened: it bounds the steady state, not the prediction.
  SoftRows soft;
};

/// Constant data of a QP-LBMPC problem. Validated by `validate()` and by every solver's setup.
struct Problem {
  Dimensions dims;                      ///< sizes; every member below must match them
  Eigen::MatrixXd A;                    ///< n x n nominal dynamics
  Eigen::MatrixXd B;                    ///< n x m nominal input matrix
  Eigen::VectorXd s;                    ///< n nominal affine term
  Eigen::MatrixXd K;                    ///< m x n pre-stabilising gain, u = K xb + c
  Eigen::MatrixXd Qt;                   ///< n x n SPD weight of the learned state xt_1..xt_{N-1}
  Eigen::MatrixXd Qtf;                  ///< n x n SPD terminal weight of xt_N
  Eigen::MatrixXd R;                    ///< m x m SPD input weight
  std::vector<StageConstraints> stages; ///< N entries, stage i = 0..N-1
  TerminalSet terminal;                 ///< acts at stage dims.j

  /// A problem of these dimensions with every matrix sized and zero.
  static Problem zeros(const Dimensions& dims);
  /// Dimensions, finiteness, symmetry and positive definiteness of Qt, Qtf, R (relative tolerance
  /// `symmetry_tolerance`), full column rank of F_theta, 1 <= j <= N, and the soft rows (indices in
  /// range and increasing, weights finite, >= 0 and not both 0, no terminal row on theta alone).
  /// The message names the field.
  [[nodiscard]] Error validate(double symmetry_tolerance = 1e-9) const;
  /// True when some row is soft (`soft_row_count() > 0`).
  [[nodiscard]] bool has_soft_rows() const noexcept { return soft_row_count() > 0; }
  /// Soft rows of all stages and of the terminal set.
  [[nodiscard]] int soft_row_count() const noexcept;
  /// The same problem with every stage state row (Fx) and every terminal row that acts on the
  /// state softened with weights l1, l2 (the rows on theta alone and the input rows stay hard);
  /// l1 + l2 > 0, both >= 0 (validate() checks).
  [[nodiscard]] Problem softened(double l1, double l2 = 0) const;
  /// The same problem with every row hard.
  [[nodiscard]] Problem hardened() const;
  /// The same problem with horizon N: stage blocks repeated (stage 0's, which must then be the same
  /// for every stage, as in quad_N5.bin), terminal set unchanged, j kept (clamped to N).
  [[nodiscard]] Problem with_horizon(int N) const;
};

}  // namespace lbmpc
