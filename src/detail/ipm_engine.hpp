#pragma once
// Workspace and algorithm of the sparse interior-point solver (private).
//
// Formulation (docs/solvers.md): the decision variables are the inputs u_k (u = K xb + c is an
// invertible change of variables, so optimising over u is the same QP, and Newton's method is
// invariant under it) and theta; the stacked state z = [xt; xb] (2n) follows
//   z_{k+1} = Abar z_k + Bbar u_k + bbar,   Abar = blkdiag(At, A),  Bbar = [Bt; B],  bbar = [tt; s].
// Stage k (k = 0..N-1) owns u_k, z_{k+1} and the inequality rows that touch them:
//   Fu[k] u_k <= fu[k],  Fx[k] xb_{k+1} <= fx[k],  and at k = j-1 the terminal rows on (xb_j, theta).
// Each Newton step is an equality-constrained LQ problem solved by a Riccati recursion; theta enters
// only at z_j and is eliminated by an m x m Schur complement (its Hessian is zero in the QP, only
// barrier terms give it curvature, so the Schur complement is regularised — the step only).
//
// The engine is a template on the state and input sizes so that the quadrotor's 10 x 3 blocks are
// fixed-size Eigen types; Eigen::Dynamic is the general fallback. State trajectories have N + 1
// columns, column k holding z_k (column 0 is the fixed z_0 = [x_hat; x_hat]).
#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "detail/row_block.hpp"
#include "detail/small_cholesky.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/settings.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/status.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::detail {

// What SparseIpmSolver needs of an engine, whatever its compile-time sizes.
class IpmEngineBase {
 public:
  virtual ~IpmEngineBase() = default;
  virtual Error update(const StepData& step) = 0;
  virtual SolveStatus solve() noexcept = 0;
  const Solution& solution() const { return solution_; }
  const SolveInfo& info() const { return info_; }
  IpmSettings settings;
  bool have_previous = false;  // a Solved solution is stored for warm starts

 protected:
  Solution solution_;
  SolveInfo info_;
};

// Builds the engine with fixed sizes when the problem matches an instantiated size, else dynamic.
std::unique_ptr<IpmEngineBase> make_ipm_engine(const Problem& problem, const IpmSettings& settings);

template <int NX, int NU>
class IpmEngine final : public IpmEngineBase {
 public:
  static constexpr int NZ = NX == Eigen::Dynamic ? Eigen::Dynamic : 2 * NX;
  using MatNN = Eigen::Matrix<double, NX, NX>;
  using MatNU = Eigen::Matrix<double, NX, NU>;
  using MatUN = Eigen::Matrix<double, NU, NX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;
  using MatZZ = Eigen::Matrix<double, NZ, NZ>;
  using MatZU = Eigen::Matrix<double, NZ, NU>;
  using MatUZ = Eigen::Matrix<double, NU, NZ>;
  using VecN = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using VecZ = Eigen::Matrix<double, NZ, 1>;
  using TrajZ = Eigen::Matrix<double, NZ, Eigen::Dynamic>;
  using TrajU = Eigen::Matrix<double, NU, Eigen::Dynamic>;
  using TrajN = Eigen::Matrix<double, NX, Eigen::Dynamic>;
  using Vec = Eigen::VectorXd;

  // One search direction of the Newton system.
  struct Direction {
    TrajU du;    // m x N
    TrajZ dz;    // 2n x (N+1), column 0 stays zero
    TrajZ dpi;   // 2n x (N+1), column k+1 multiplies the dynamics of stage k
    VecU dtheta;
    Vec ds, dlam;
  };

  explicit IpmEngine(const Problem& problem, const IpmSettings& settings);
  Error update(const StepData& step) override;
  SolveStatus solve() noexcept override;

 private:
  // --- setup-time constants ---
  int n_, m_, N_, n2_, nc_, j_;
  MatNN A_;
  MatNU B_;
  VecN s_nominal_;
  MatUN K_;
  MatNN Qt_, Qtf_, H2Q_, H2Qf_;
  MatUU R_, H2R_;
  std::vector<RowBlock<NU>> Fu_;
  std::vector<RowBlock<NX>> Fx_;
  Eigen::Matrix<double, Eigen::Dynamic, NX> F_xTheta_;
  Eigen::Matrix<double, Eigen::Dynamic, NU> F_theta_;
  std::vector<int> lu_, lx_;
  int lt_;
  std::vector<int> off_u_, off_x_;  // row offsets of the stage blocks in s / lambda
  int off_t_ = 0;                   // row offset of the terminal rows
  Vec h_;                           // right-hand sides of all inequality rows
  double primal_scale_ = 1;

  // --- per-step data ---
  MatNN At_;
  MatNU Bt_;
  MatZU Bbar_;
  VecZ bbar_;
  MatUU BtBt_;
  Eigen::LLT<MatUU> BtBt_llt_;
  TrajU ustar_, gu_;  // m x N
  TrajZ gz_;          // 2n x (N+1), gradient of z_k in column k
  TrajN xstar_;       // n x N
  double objective_constant_ = 0;
  double dual_scale_ = 1;
  bool have_step_ = false;

  // --- iterate and previous solution ---
  TrajU u_;
  TrajZ z_, pi_;
  VecU theta_;
  Vec s_, lam_;
  TrajU prev_u_;
  TrajZ prev_pi_;
  VecU prev_theta_;
  Vec prev_lam_;
  // best iterate of the current solve (smallest scaled KKT error), returned on MaxIterations/TimeLimit
  TrajU best_u_;
  TrajZ best_pi_;
  VecU best_theta_;
  Vec best_s_, best_lam_;
  double best_error_ = 0;
  int best_iteration_ = -1;

  // --- residuals ---
  TrajU ru_;
  TrajZ rz_;
  VecU rtheta_;
  Vec rin_, rc_, v_, d_;
  double farkas_dual_norm_ = 0;  // ||G' lambda + E' pi||_inf of the current iterate
  double farkas_value_ = 0;      // h' lambda + b' pi of the current iterate
  double quad_value_ = 0;        // 0.5 w'Hw + g'w of the current iterate
  double hessian_term_norm_ = 0; // ||H w||_inf of the current iterate

  // --- Riccati factorisation (per iteration) ---
  std::vector<MatZZ> P_;        // value Hessians of z_k (index k = 1..N)
  std::vector<MatNN> Qb_;       // barrier Hessian blocks of xb_k (index k = 1..N)
  std::vector<MatUZ> Kfb_;      // feedback of stage k
  std::vector<MatUU> Ktheta_;   // feedforward sensitivity to dtheta (stages k < j)
  std::vector<MatZU> Ztheta_;   // sensitivity of z_k to dtheta (k = 0..j)
  std::vector<SmallCholesky<NU>> Rbar_chol_;
  MatUU Htt_, Rbar_, Y_, W_;
  MatNU Hxt_;
  SmallCholesky<NU> W_chol_;
  MatZZ T_;
  MatZU PB_, Ptheta_, Ptheta_prev_;
  MatUZ Sbar_;
  Eigen::Matrix<double, Eigen::Dynamic, NU> scratch_tu_;
  Eigen::Matrix<double, Eigen::Dynamic, NX> scratch_tx_;
  TrajU Kff_, rut_;
  TrajZ rzt_;
  VecU rthetat_, rbar_, tmp_u_;
  VecZ p_, p_prev_, tmp_z_;
  Vec tmp_c_;
  Direction aff_, cor_;

  void resize_direction(Direction& dir) const;
  void simulate_states();
  void slacks_from_primal(double floor);
  bool initial_point();
  void warm_point();
  void compute_residuals();
  void apply_G(const TrajU& u, const TrajZ& z, const VecU& theta, Vec& out) const;
  void apply_Gt(const Vec& y, TrajU& out_u, TrajZ& out_z, VecU& out_theta) const;
  bool factor();
  void solve_newton(const Vec& rc, Direction& dir, bool with_multipliers);
  double max_step(const Direction& dir) const;
  bool certificate_of_infeasibility(double eps) const;
  void fill_solution();
  void remember_if_best(double kkt_error, int iteration);
  void restore_best();
  double objective();

  // the learned (xt) and nominal (xb) halves of a stacked state
  template <class V>
  auto xt(V&& v) const {
    return v.template segment<NX>(0, n_);
  }
  template <class V>
  auto xb(V&& v) const {
    return v.template segment<NX>(n_, n_);
  }
};

}  // namespace lbmpc::detail
