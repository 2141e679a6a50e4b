#pragma once
// The Riccati paths of AutoSolver (docs/performance.md): the unconstrained LQ solution, and a dual
// active-set method (Goldfarb-Idnani) started from it that uses the same Riccati factorisation.
//
// Without its inequalities the QP no longer depends on the nominal state through the cost: u_i is
// a bijection of c_i along the trajectory (c_i = u_i - K xb_i), so in the variables u the cost is
// the LQ tracking cost of the learned model (At, Bt, tt) alone, J(u) = u'H u + 2 g'u + const with
// H SPD (R SPD). A Riccati recursion over the learned state (10 states for the quadrotor, not the
// 20 of the stacked system the interior point factors) minimises it; the same factorisation
// applies H^-1 to any vector in O(N n^2). Every stage row (Fu u_i <= fu, Fx xb_{i+1} <= fx, xb
// linear in u) is a row a'u <= b; a terminal row (F_xTheta xb_j + F_theta theta <= f_xTheta) is a
// row in v = (u, theta).
//
// theta has no cost. The active set works on J(u) + rho |theta - theta_ref|^2, strictly convex in
// v, with theta_ref the previous theta, and repeats with theta_ref = the last theta until
// rho |theta - theta_ref| (the only stationarity error left for the QP itself) is below tolerance:
// proximal rounds, each of which re-solves on the same working set (O(q^2)). The answer is the QP's.
//
// Unconstrained: if u_unc = -H^-1 g satisfies every stage row, and some theta satisfies the
// terminal rows at its xb_j, all KKT conditions of the QP hold with zero multipliers: it is the
// optimum (c is unique; theta is not, any feasible one is as good).
// Active set: otherwise the dual method adds violated rows one at a time, keeping the rows of its
// working set W active and their multipliers >= 0 (dropping a row whose multiplier would become
// negative): v = v_unc - H^-1 A_W' lambda, with S = A_W H^-1 A_W' (|W| x |W|) kept as a Cholesky
// factor updated per change in O(|W|^2). Each change costs one H^-1 solve and one simulation of
// the rows, O(N (n^2 + rows n)). Stage rows come first; the terminal rows join only when no theta
// satisfies them at the stage rows' solution (then they bind).
// Hot start: the working set of the last solve, shifted one stage (the MPC shift), is factored
// first; rows whose multipliers come out negative are dropped until all are >= 0 (a dual feasible
// start), and the method goes on from there. Most steps then need no change at all.
//
// The factorisation depends only on the oracle and the weights; it is cached and redone only when
// L, M or t change, and the linear terms only when the references change. Nothing allocates after
// construction.
#include <Eigen/Dense>
#include <chrono>
#include <memory>
#include <vector>

#include "lbmpc/auto_solver.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::detail {

// Limits of the active-set part; max_changes = 0 turns it off (unconstrained solution only).
struct LqActiveSetLimits {
  double row_tolerance = 1e-9;  // a row holds when a'u - b <= tol (1 + |b|)
  int max_changes = 0;          // working-set changes (adds plus drops) per solve
  int max_working_set = 0;      // rows in the working set at once (sizes the workspace)
  bool hot_start = true;        // start from the last solve's working set, shifted one stage
  // rho = theta_regularization x the mean diagonal of R + Bt'P Bt (the curvature of u)
  double theta_regularization = 1e-6;
  // proximal rounds end when rho |theta - theta_ref| <= theta_tolerance (1 + the largest
  // |F_theta' lambda| term)
  double theta_tolerance = 1e-10;
  int max_theta_rounds = 30;
};

class LqActiveSetBase {
 public:
  virtual ~LqActiveSetBase() = default;
  // `step` has been validated. On entry `solution.theta` is the candidate theta when
  // `have_theta`; on Solved it holds a feasible theta and every other field of `solution` and
  // `objective` are the optimum's. On any other outcome `solution` is partially overwritten.
  virtual RiccatiOutcome solve(const StepData& step, bool have_theta, Solution& solution, double& objective) noexcept = 0;
  // The wall-clock deadline of the next solves (checked after every working-set change; TimeLimit
  // once past it); time_point::max() for none.
  void set_deadline(std::chrono::steady_clock::time_point deadline) noexcept { deadline_ = deadline; }
  // Forget the working set of the last solve (the next solve starts from an empty one).
  virtual void reset_working_set() noexcept = 0;
  // Rows of the working set the last solve started from (the shifted previous one).
  [[nodiscard]] int hot_start_rows() const noexcept { return hot_start_rows_; }
  // Rows in the working set at the end of the last solve, and of them terminal rows.
  [[nodiscard]] int active_rows() const noexcept { return active_rows_; }
  [[nodiscard]] int active_terminal_rows() const noexcept { return active_terminal_rows_; }
  // Proximal rounds for theta in the last solve (0: terminal rows never bound).
  [[nodiscard]] int theta_rounds() const noexcept { return theta_rounds_; }
  // Riccati factorisations since construction (one per change of the oracle).
  [[nodiscard]] long factorizations() const noexcept { return factorizations_; }
  // Working-set changes of the last solve (0: the unconstrained solution was the answer).
  [[nodiscard]] int changes() const noexcept { return changes_; }
  // Of those, rows dropped again (their multiplier reached zero).
  [[nodiscard]] int drops() const noexcept { return drops_; }
  // Largest row violation of the returned solution (<= 0 when Solved) and its multipliers' sum.
  [[nodiscard]] double max_violation() const noexcept { return max_violation_; }

 protected:
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();
  long factorizations_ = 0;
  int changes_ = 0, drops_ = 0, hot_start_rows_ = 0, active_rows_ = 0, active_terminal_rows_ = 0, theta_rounds_ = 0;
  double max_violation_ = 0;
};

// Fixed-size blocks for the quadrotor's n = 10, m = 3, else dynamic.
std::unique_ptr<LqActiveSetBase> make_lq_active_set(const Problem& problem, const LqActiveSetLimits& limits);

// Rows with one nonzero each (bounds, as in the quadrotor's boxes): row r is coef(r) x(index(r)),
// a gather instead of a dense product. `all` is false when any row has another count.
struct BoundRows {
  bool all = false;
  Eigen::VectorXi index;
  Eigen::VectorXd coef;
  void detect(const Eigen::Ref<const Eigen::MatrixXd>& F) {
    all = true;
    index.setZero(F.rows());
    coef.setZero(F.rows());
    for (Eigen::Index r = 0; r < F.rows(); ++r) {
      Eigen::Index col = 0;
      F.row(r).cwiseAbs().maxCoeff(&col);
      all = all && (F.row(r).array() != 0).count() == 1;
      index(r) = static_cast<int>(col);
      coef(r) = F(r, col);
    }
  }
  // out = F x - f
  template <class Out, class X, class Dense>
  void residual(Out&& out, const X& x, const Dense& F, const Eigen::VectorXd& f) const {
    if (all) {
      for (Eigen::Index r = 0; r < f.size(); ++r) out(r) = coef(r) * x(index(r)) - f(r);
    } else {
      out.noalias() = F * x;
      out -= f;
    }
  }
};

template <int NX, int NU>
class LqActiveSet final : public LqActiveSetBase {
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

  LqActiveSet(const Problem& problem, const LqActiveSetLimits& limits);
  RiccatiOutcome solve(const StepData& step, bool have_theta, Solution& solution, double& objective) noexcept override;
  void reset_working_set() noexcept override { previous_working_.clear(); }

 private:
  struct Stage {
    MatMN gain;              // u_i = gain xt_i + feedforward_i
    Eigen::LLT<MatMM> quu;   // Cholesky of R + Bt' P_{i+1} Bt
    MatMM quu_inverse;       // its inverse: the H^-1 solves apply it m x m at a time
    MatNM qxu;               // At' P_{i+1} Bt
    VecN p_next_tt;          // P_{i+1} tt
    VecM feedforward;
    RowsN Fx;
    Eigen::VectorXd fx;
    RowsM Fu;
    Eigen::VectorXd fu;
    int first_row = 0;       // global index of its first row: lu input rows, then lx state rows
    BoundRows fx_bounds, fu_bounds;
  };

  // lq_active_set_impl.hpp
  bool oracle_changed(const StepData& step) const;
  bool factor();
  void steady_inputs(const StepData& step);
  void linear_pass();
  void unconstrained_inputs(const StepData& step);
  void stage_rows(const Stage& st, int i);
  void terminal_rows();
  int evaluate_rows(const StepData& step);
  int worst_row() const;
  RiccatiOutcome finish(const StepData& step, Solution& solution, double& objective) noexcept;
  bool find_theta() noexcept;
  bool terminal_rows_hold() const noexcept;
  [[nodiscard]] bool is_terminal(int row) const noexcept { return row >= total_rows_; }
  auto u_block(Eigen::VectorXd& v, int i) const { return v.template segment<NU>(i * m_, m_); }
  auto u_block(const Eigen::VectorXd& v, int i) const { return v.template segment<NU>(i * m_, m_); }
  auto theta_block(Eigen::VectorXd& v) const { return v.template segment<NU>(N_ * m_, m_); }
  auto theta_block(const Eigen::VectorXd& v) const { return v.template segment<NU>(N_ * m_, m_); }

  // lq_active_set_dual.hpp
  RiccatiOutcome active_set(const StepData& step) noexcept;
  RiccatiOutcome add_rows(const StepData& step, int violated) noexcept;
  bool hot_start() noexcept;
  bool prepare_row(int row) noexcept;
  bool append_row(int row, double multiplier, double unconstrained_residual) noexcept;
  void remove_row(int k) noexcept;
  bool equality_multipliers() noexcept;
  bool make_dual_feasible() noexcept;
  void move_to_multipliers() noexcept;
  bool theta_stationary() const noexcept;
  RiccatiOutcome verified() const noexcept;
  bool proximal_round() noexcept;
  void inverse_hessian_normal(int row) noexcept;
  double row_response(int row, const Eigen::VectorXd& direction) const noexcept;

  int n_, m_, N_, j_, lt_, total_rows_ = 0, all_rows_ = 0;
  LqActiveSetLimits limits_;
  MatNN A_, Qt_, Qtf_, At_;
  bool diagonal_weights_ = false;  // Qt, Qtf, R diagonal: the cost by elementwise products
  VecN qt_diagonal_, qtf_diagonal_;
  VecM r_diagonal_;
  MatNM B_, Bt_;
  MatMN K_;
  MatMM R_, BtBt_;
  VecN s_, tt_;
  Eigen::MatrixXd L_cached_, M_cached_;
  Eigen::VectorXd t_cached_;
  bool factored_ = false;
  double rho_ = 1;  // proximal weight of theta
  Eigen::MatrixXd xstar_cached_, ustar_cached_;  // references of the cached linear terms
  Eigen::Matrix<double, NU, Eigen::Dynamic> ustar_;  // m x N input references in use
  // n x N state references in use: fixed-size columns, so that products with them are unrolled
  // (a column of the step's dynamic matrix would take the general matrix-vector kernel each time)
  Eigen::Matrix<double, NX, Eigen::Dynamic> xstar_;
  bool xstar_cached_has_ustar_ = false, linear_valid_ = false;
  std::vector<Stage> stages_;
  std::vector<int> row_stage_;      // stage of each stage row
  bool uniform_stages_ = true;      // every stage has the same row counts (the shift maps rows)
  RowsN F_xTheta_;
  RowsM F_theta_;
  Eigen::VectorXd f_xTheta_;
  bool terminal_active_ = false;    // terminal rows take part (else theta is found afterwards)
  // the current primal point v = (u, theta) and its rows
  Eigen::VectorXd v_;               // N m + m
  Eigen::VectorXd v_unc_;           // the unconstrained point (u_unc, theta_ref)
  Eigen::Matrix<double, NX, Eigen::Dynamic> xt_traj_, xb_traj_;  // n x N: xt_1..xt_N, xb_1..xb_N of u
  Eigen::VectorXd residual_rows_;      // a'v - b of every row (stage rows, then terminal rows)
  Eigen::VectorXd row_inverse_scale_;  // 1 / (1 + |b|) of every row
  Eigen::VectorXd row_threshold_;      // row_tolerance (1 + |b|): a row holds when a'v - b <= this
  // dual active set: working set, H^-1 A_W' (columns), the Cholesky factor of S = A_W H^-1 A_W',
  // multipliers, and the rows' residuals at the unconstrained point (S lambda = that, for W)
  std::vector<int> working_, previous_working_;
  std::vector<char> in_working_;
  Eigen::MatrixXd hinv_normals_, schur_factor_;
  Eigen::VectorXd multipliers_, unconstrained_residuals_, hinv_normal_, direction_, schur_rhs_,
      schur_step_, update_;
  double curvature_ = 0;               // a_p' H^-1 a_p of the prepared row
  Eigen::MatrixXd response_xb_;        // n x N: xb response to a direction in u
  // workspace
  MatNN P_, PA_, P_next_;
  MatNM PB_;
  MatMN qux_;
  MatMM quu_;
  VecN p_, w_, xt_, xb_, residual_, next_;
  VecM u_i_, qu_, ru_;
  Eigen::LLT<MatMM> btbt_llt_;
  Eigen::VectorXd theta_rhs_, theta_slack_;
  Eigen::Matrix<double, Eigen::Dynamic, kThetaSize> theta_rows_, theta_scaled_;  // [F_theta 1]
  MatY theta_hessian_;
  VecY theta_y_, theta_gradient_, theta_step_;
  Eigen::LLT<MatY> theta_llt_;
};

}  // namespace lbmpc::detail
