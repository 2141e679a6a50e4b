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

/// Polyhedral constraints of one stage i: `Fx xb_{i+1} <= fx` and `Fu u_i <= fu`.
struct StageConstraints {
  Eigen::MatrixXd Fx;  ///< lx[i] x n, acts on the nominal state xb_{i+1}
  Eigen::VectorXd fx;  ///< lx[i]
  Eigen::MatrixXd Fu;  ///< lu[i] x m, acts on the input u_i = K xb_i + c_i
  Eigen::VectorXd fu;  ///< lu[i]
};

/// Tracking terminal set `F_xTheta xb_j + F_theta theta <= f_xTheta`.
struct TerminalSet {
  Eigen::MatrixXd F_xTheta;  ///< lt x n
  Eigen::MatrixXd F_theta;   ///< lt x m, full column rank
  Eigen::VectorXd f_xTheta;  ///< lt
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
  /// `symmetry_tolerance`), full column rank of F_theta, 1 <= j <= N. The message names the field.
  [[nodiscard]] Error validate(double symmetry_tolerance = 1e-9) const;
  /// The same problem with horizon N: stage blocks repeated (stage 0's, which must then be the same
  /// for every stage, as in quad_N5.bin), terminal set unchanged, j kept (clamped to N).
  [[nodiscard]] Problem with_horizon(int N) const;
};

}  // namespace lbmpc
