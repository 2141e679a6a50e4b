#pragma once
/// \file condensed_qp.hpp
/// Condensing: both state trajectories eliminated, leaving the dense QP of lbmpc-qp.md in
/// w = [c_0; ..; c_{N-1}; theta] (size N m + m):
///
///     minimise 0.5 w' H w + g' w + constant   subject to   G w <= b.
///
/// G depends only on A, B, K and the constraint matrices, so it is built once at setup; b depends
/// on x_hat and s. H depends on the learned model (L, M) and the weights, g and the constant also on
/// x_hat, t and the references. `update()` recomputes H only when L or M changed since the last
/// update (O(N^2 n^2 m)); otherwise only the vectors (O(N n^2 + rows n)).
/// Rows of G are ordered by stage: stage i's Fu rows, then its Fx rows; the terminal rows last.
#include <Eigen/Dense>
#include <vector>

#include "lbmpc/error.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc {

/// Builds the condensed QP and maps its solution back to trajectories. All storage is allocated by
/// `setup`; `update` and `expand` allocate nothing (unless Bt is rank deficient, see StepData).
class Condenser {
 public:
  /// Validates the problem and builds G (allocates everything).
  Error setup(const Problem& problem);
  /// Validates the step and builds H (if L or M changed), g, the constant and b.
  Error update(const StepData& step);

  [[nodiscard]] int num_variables() const { return nw_; }     ///< N m + m
  [[nodiscard]] int num_constraints() const { return nc_; }   ///< rows of G
  [[nodiscard]] const Eigen::MatrixXd& H() const { return H_; }  ///< nw x nw, zero theta block
  [[nodiscard]] const Eigen::VectorXd& g() const { return g_; }  ///< nw, zero theta part
  [[nodiscard]] double constant() const { return constant_; }    ///< cost at w = 0
  [[nodiscard]] const Eigen::MatrixXd& G() const { return G_; }  ///< nc x nw
  [[nodiscard]] const Eigen::VectorXd& b() const { return b_; }  ///< nc
  /// True when the last update recomputed H (the first update, or L or M changed).
  [[nodiscard]] bool hessian_changed() const { return hessian_changed_; }
  /// Steady inputs ustar (m x N) of the last update (given or computed from the references).
  [[nodiscard]] const Eigen::MatrixXd& ustar() const { return ustar_; }

  /// Fills u, c, theta, xt, xb and the objective (from its definition) of `solution`, which must
  /// be sized for the problem (as solvers size it at setup), from w. Allocates nothing.
  void expand(const Eigen::VectorXd& w, Solution& solution) const;

 private:
  void build_constraint_matrix();
  void build_hessian();
  void build_vectors();

  Problem problem_;
  int n_ = 0, m_ = 0, N_ = 0, nw_ = 0, nc_ = 0;
  std::vector<int> row_u_, row_x_;  // first row of stage i's Fu and Fx blocks
  int row_terminal_ = 0;

  Eigen::MatrixXd Acl_;            // A + B K (nominal closed loop)
  std::vector<Eigen::MatrixXd> Pb_;  // Pb_[d] = Acl^d B, d = 0..N-1
  Eigen::MatrixXd Az_, Bz_;        // stacked [xt; xb] system in c: z+ = Az z + Bz c + bz
  Eigen::VectorXd bz_;
  std::vector<Eigen::MatrixXd> Pz_;  // Pz_[d] = Az^d Bz
  std::vector<Eigen::MatrixXd> Wz_;  // stage weight of z_i (2n x 2n), i = 0..N
  Eigen::MatrixXd Sz_;             // cross weight z-c: Kb' R (2n x m)
  Eigen::MatrixXd V_, Vnext_, tmp_zm_;
  Eigen::MatrixXd z0_;             // free response (c = 0), 2n x (N+1)
  Eigen::VectorXd v_, vnext_, qz_, tmp_z_;
  Eigen::VectorXd tmp_u_, tmp_u2_;
  Eigen::MatrixXd L_prev_, M_prev_;
  bool have_hessian_ = false, hessian_changed_ = false;

  Eigen::MatrixXd H_, G_;
  Eigen::VectorXd g_, b_;
  double constant_ = 0;

  // step data
  Eigen::MatrixXd At_, Bt_, xstar_, ustar_;
  Eigen::VectorXd tt_, x_hat_;
  Eigen::MatrixXd BtBt_;
  Eigen::LLT<Eigen::MatrixXd> BtBt_llt_;
  mutable Eigen::MatrixXd z_sim_;  // expand(): simulated trajectory
};

}  // namespace lbmpc
