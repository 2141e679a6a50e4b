#pragma once
// The unconstrained-first path of AutoSolver (docs/performance.md).
//
// Drop every inequality of the QP. Then the nominal state no longer matters to the cost: u_i is a
// bijection of c_i along the trajectory (c_i = u_i - K xb_i), so the problem is the plain LQ
// tracking problem of the learned model (At, Bt, tt) in u, a 10-state Riccati recursion for the
// quadrotor instead of the 20-state stacked one of the interior point. Its solution is unique
// (R SPD); theta has no cost, so any theta works. If that solution, simulated on the nominal
// model, satisfies every inequality with a theta that satisfies the terminal rows, the KKT
// conditions of the full QP hold with all multipliers zero: it is the QP's optimum (the c part is
// unique; theta is not, so a feasible one is as good as any).
//
// Costs per solve: the Riccati factorisation depends only on the oracle (At, Bt, tt) and the
// weights, so it is cached and redone only when L, M or t change; the linear pass and the forward
// simulation with its row checks cost O(N (n^2 + rows n)). Nothing allocates after construction.
#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "lbmpc/problem.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::detail {

// Why the path did or did not give the QP's optimum.
enum class UnconstrainedOutcome {
  Solved,            // every row holds: `solution` is the optimum
  RowViolated,       // a stage row is violated: some constraint is active, solve the full QP
  NoTheta,           // no theta satisfies the terminal rows at the unconstrained xb_j (or none found)
  RankDeficientBt,   // the default ustar needs pinv of a rank-deficient Bt (allocating): decline
  NotFinite,         // the recursion produced a non-finite number: decline
};

class UnconstrainedPathBase {
 public:
  virtual ~UnconstrainedPathBase() = default;
  // `step` has been validated. On entry `solution.theta` is the candidate theta when
  // `have_theta`; on Solved it holds a feasible theta and every other field of `solution` and
  // `objective` are the optimum's. On any other outcome `solution` is partially overwritten.
  virtual UnconstrainedOutcome solve(const StepData& step, bool have_theta, Solution& solution,
                                     double& objective) noexcept = 0;
  // Factorisations redone since construction (the oracle changed), for tests and reports.
  [[nodiscard]] long factorizations() const noexcept { return factorizations_; }

 protected:
  long factorizations_ = 0;
};

// Fixed-size blocks for the quadrotor's n = 10, m = 3, else dynamic; `row_tolerance` is the
// relative slack a row may lack and still count as satisfied: F z - f <= tol (1 + |f|).
std::unique_ptr<UnconstrainedPathBase> make_unconstrained_path(const Problem& problem, double row_tolerance);

template <int NX, int NU>
class UnconstrainedPath final : public UnconstrainedPathBase {
 public:
  using MatNN = Eigen::Matrix<double, NX, NX>;
  using MatNM = Eigen::Matrix<double, NX, NU>;
  using MatMN = Eigen::Matrix<double, NU, NX>;
  using MatMM = Eigen::Matrix<double, NU, NU>;
  using VecN = Eigen::Matrix<double, NX, 1>;
  using VecM = Eigen::Matrix<double, NU, 1>;
  using RowsN = Eigen::Matrix<double, Eigen::Dynamic, NX>;
  using RowsM = Eigen::Matrix<double, Eigen::Dynamic, NU>;
  static constexpr int kThetaSize = NU == Eigen::Dynamic ? Eigen::Dynamic : NU + 1;
  using MatY = Eigen::Matrix<double, kThetaSize, kThetaSize>;
  using VecY = Eigen::Matrix<double, kThetaSize, 1>;

  UnconstrainedPath(const Problem& problem, double row_tolerance);
  UnconstrainedOutcome solve(const StepData& step, bool have_theta, Solution& solution,
                             double& objective) noexcept override;

 private:
  struct Stage {
    MatMN gain;              // u_i = gain xt_i + feedforward_i
    Eigen::LLT<MatMM> quu;   // Cholesky of R + Bt' P_{i+1} Bt
    MatNM qxu;               // At' P_{i+1} Bt
    VecN p_next_tt;          // P_{i+1} tt
    VecM feedforward;
    VecM ustar;
    RowsN Fx;
    Eigen::VectorXd fx;
    RowsM Fu;
    Eigen::VectorXd fu;
  };

  bool oracle_changed(const StepData& step) const;
  bool factor();
  bool steady_inputs(const StepData& step);
  void linear_pass(const StepData& step);
  bool find_theta(Solution& solution) noexcept;
  [[nodiscard]] bool rows_hold(const Eigen::Ref<const Eigen::VectorXd>& lhs,
                               const Eigen::VectorXd& rhs) const noexcept;

  int n_, m_, N_, j_;
  double tolerance_;
  MatNN A_, Qt_, Qtf_, At_;
  MatNM B_, Bt_;
  MatMN K_;
  MatMM R_, BtBt_;
  VecN s_, tt_;
  Eigen::MatrixXd L_cached_, M_cached_;
  Eigen::VectorXd t_cached_;
  bool factored_ = false;
  Eigen::MatrixXd xstar_cached_, ustar_cached_;  // references of the cached linear terms
  bool xstar_cached_has_ustar_ = false, linear_valid_ = false;
  std::vector<Stage> stages_;
  RowsN F_xTheta_;
  RowsM F_theta_;
  Eigen::VectorXd f_xTheta_;
  // workspace
  MatNN P_, PA_, P_next_;
  MatNM PB_;
  MatMN qux_;
  MatMM quu_;
  VecN p_, w_, xt_, xb_, residual_, next_;
  VecM u_, qu_, ru_;
  Eigen::LLT<MatMM> btbt_llt_;
  Eigen::VectorXd rows_, theta_rhs_, theta_slack_;
  Eigen::Matrix<double, Eigen::Dynamic, kThetaSize> theta_rows_, theta_scaled_;  // [F_theta 1]
  MatY theta_hessian_;
  VecY theta_y_, theta_gradient_, theta_step_;
  Eigen::LLT<MatY> theta_llt_;
};

}  // namespace lbmpc::detail
