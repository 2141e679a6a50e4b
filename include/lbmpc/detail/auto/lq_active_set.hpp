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
// factor updated per change in O(|W|^2). The Riccati recursion is a factorisation H = U'D U, and
// each working row keeps its half normal w = D^-1/2 U'^-1 a: one backward pass over the row's
// stages, with S their Gram matrix (a'H^-1 b = w(a)'w(b)) and H^-1 of any combination of rows one
// forward pass. Each change costs a backward pass, a forward pass and one simulation of the rows,
// O(N (n^2 + rows n)). Stage rows come first; the terminal rows join only when no theta satisfies
// them at the stage rows' solution (then they bind).
// Hot start: the working set of the last solve, shifted one stage (the MPC shift), is factored
// first (a backward pass per row); rows whose multipliers come out negative are dropped until all
// are >= 0 (a dual feasible start), and the method goes on from there. Most steps then need no
// change at all.
// Batch start: when a jump of the reference leaves far more rows violated than the hot start
// holds, they join at once and are made dual feasible the same way, in rounds while the rounds
// keep most of their rows; the changes left are few. Any dual feasible working set is a valid start
// of the dual method, so neither start changes the answer, only the work to reach it.
//
// Soft rows (docs/problem.md): a soft row r, F_r x <= f_r + sigma at the cost l1 sigma + 1/2 l2
// sigma^2, is a row whose multiplier is bounded in the dual: with l2 = 0, 0 <= lambda <= l1; a row
// whose multiplier reaches l1 leaves the working set "capped", its multiplier fixed at l1 (its
// term l1 H^-1 a_r moves into the unconstrained point, v_unc), and it rejoins, its multiplier
// going down from l1, once the point satisfies it strictly. With l2 > 0 a working row whose
// multiplier passes l1 stays in the working set "beyond" its bound: its equation becomes
// a'v - b = (lambda - l1) / l2, a diagonal 1/l2 on S (a rank-one change of its factor) and l1 / l2
// on its right-hand side. These bounds are the only new steps of the dual method; the starts
// (hot, batch) and the factorisation are the same, and a hard problem runs the same code.
//
// The factorisation depends only on the oracle and the weights; it is cached and redone only when
// L, M or t change, and the linear terms only when the references change. Nothing allocates after
// setup.
//
// One implementation for the host and the embeddable core (as IpmCore): a template on the scalar
// (double or float), on the storage capacities of storage.hpp and on the largest working set.
// Eigen::Dynamic sizes everything at setup (AutoSolver); fixed capacities put every array inside
// the object (embedded::FixedAutoSolver, no heap). It reads the problem and the step through the
// views of lbmpc/embedded/views.hpp, and builds with -fno-exceptions -fno-rtti.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "lbmpc/detail/ipm/row_block.hpp"
#include "lbmpc/detail/ipm/small_cholesky.hpp"
#include "lbmpc/detail/ipm/storage.hpp"
#include "lbmpc/detail/sparse_product.hpp"
#include "lbmpc/embedded/views.hpp"
#include "lbmpc/riccati_outcome.hpp"
#include "lbmpc/status.hpp"

namespace lbmpc::detail {

// Limits of the active-set part; max_changes = 0 turns it off (unconstrained solution only).
struct LqActiveSetLimits {
  double row_tolerance = 1e-9;  // a row holds when a'u - b <= tol (1 + |b|)
  int max_changes = 0;          // working-set changes (adds plus drops) per solve
  int max_working_set = 0;      // rows in the working set at once (sizes the workspace)
  bool hot_start = true;        // start from the last solve's working set, shifted one stage
  // when at least this many rows are violated where the method starts (after the hot start), all
  // of them join the working set at once, made dual feasible by drops, before the first change
  // (0: off). A jump of the reference violates tens of rows; one by one, each costs a change.
  int batch_start_rows = 8;
  // rho = theta_regularization x the mean diagonal of R + Bt'P Bt (the curvature of u)
  double theta_regularization = 1e-6;
  // proximal rounds end when rho |theta - theta_ref| <= theta_tolerance (1 + the largest
  // |F_theta' lambda| term)
  double theta_tolerance = 1e-10;
  int max_theta_rounds = 30;
};

// What LqActiveSet::setup is given when it keeps a copy of the problem's rows of its own.
struct OwnRows {};

// S the scalar, NX and NU the state and input sizes (or Eigen::Dynamic), Cap the capacities of
// storage.hpp, MaxWorkingSet the rows the working set can hold (Eigen::Dynamic with dynamic
// capacities: limits.max_working_set, sized at setup). OwnsRows: the object keeps its own copy of
// the problem's rows and constants (always with dynamic capacities; with fixed ones when no
// interior point holds them: embedded::FixedAutoSolver without a hand-over), else it reads those
// of the core given to setup.
template <class S, int NX, int NU, class Cap = DynamicCapacity, int MaxWorkingSet = Eigen::Dynamic,
          bool OwnsRows = !Cap::fixed>
class LqActiveSet {
  static_assert(std::is_floating_point_v<S>, "LqActiveSet: the scalar is float or double");
  static_assert(!Cap::fixed || (NX != Eigen::Dynamic && NU != Eigen::Dynamic && MaxWorkingSet != Eigen::Dynamic),
                "LqActiveSet: fixed capacities need fixed state and input sizes and a fixed working set");
  static_assert(Cap::fixed || MaxWorkingSet == Eigen::Dynamic,
                "LqActiveSet: a fixed working set needs fixed capacities");
  static_assert(OwnsRows || Cap::fixed, "LqActiveSet: dynamic capacities keep their own rows");

 public:
  LqActiveSet() = default;
  // Not copyable: the row pointers point into this object (or into the core given to setup).
  LqActiveSet(const LqActiveSet&) = delete;
  LqActiveSet& operator=(const LqActiveSet&) = delete;
  static constexpr int MaxN = Cap::horizon;
  // inputs and theta: v = (u_0 .. u_{N-1}, theta)
  static constexpr int MaxV = Cap::fixed ? (Cap::horizon + 1) * NU : Eigen::Dynamic;
  static constexpr int MaxQ = MaxWorkingSet;
  using Scalar = S;
  using MatNN = Eigen::Matrix<S, NX, NX>;
  using MatNM = Eigen::Matrix<S, NX, NU>;
  using MatMN = Eigen::Matrix<S, NU, NX>;
  using MatMM = Eigen::Matrix<S, NU, NU>;
  using VecN = Eigen::Matrix<S, NX, 1>;
  using VecM = Eigen::Matrix<S, NU, 1>;
  using TrajN = Eigen::Matrix<S, NX, Eigen::Dynamic, Eigen::ColMajor, NX, MaxN>;
  using TrajU = Eigen::Matrix<S, NU, Eigen::Dynamic, Eigen::ColMajor, NU, MaxN>;
  using RowsN = Eigen::Matrix<S, Eigen::Dynamic, NX, Eigen::ColMajor, Cap::state_rows, NX>;
  using RowsM = Eigen::Matrix<S, Eigen::Dynamic, NU, Eigen::ColMajor, Cap::input_rows, NU>;
  using VecLX = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, Cap::state_rows, 1>;
  using VecLU = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, Cap::input_rows, 1>;
  using TermN = Eigen::Matrix<S, Eigen::Dynamic, NX, Eigen::ColMajor, Cap::terminal_rows, NX>;
  using TermM = Eigen::Matrix<S, Eigen::Dynamic, NU, Eigen::ColMajor, Cap::terminal_rows, NU>;
  using VecLT = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, Cap::terminal_rows, 1>;
  using VecRows = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, Cap::rows, 1>;
  using VecV = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, MaxV, 1>;
  using VecQ = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, MaxQ, 1>;
  using MatVQ = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxV, MaxQ>;
  using MatQQ = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxQ, MaxQ>;
  static constexpr int kThetaSize = NU == Eigen::Dynamic ? Eigen::Dynamic : NU + 1;
  using MatY = Eigen::Matrix<S, kThetaSize, kThetaSize>;
  using VecY = Eigen::Matrix<S, kThetaSize, 1>;
  using TermY = Eigen::Matrix<S, Eigen::Dynamic, kThetaSize, Eigen::ColMajor, Cap::terminal_rows, kThetaSize>;
  using InputRows = RowBlock<S, NU, Cap::input_rows>;
  using StateRows = RowBlock<S, NX, Cap::state_rows>;
  // Returns true once the solve's time is up (checked after every working-set change and before
  // every row of the batch start).
  using Expired = bool (*)(const void* context);

  // The optimum in the core's scalar: columns are stages (Solution's fields).
  using Result = CoreResult<S, NX, NU, MaxN, Cap::soft_storage>;

  // Copies the (validated) problem and sizes all workspace: the only allocation, none at all with
  // fixed capacities (whose bounds the caller has checked; the working set is capped at MaxQ).
  // The constraint rows are copied too, unless `rows` is another core that keeps them in the same
  // scalar and capacities (IpmCore's row accessors: embedded::FixedAutoSolver, whose interior
  // point always holds them), which must then outlive this object's solves, set up with the same
  // problem. Fixed capacities always read them there: one copy of the rows in a heap-free solver.
  template <class T, class RowSource = OwnRows>
  void setup(const embedded::ProblemView<T>& problem, const LqActiveSetLimits& limits,
             const RowSource* rows = nullptr);
  // Copies the (validated) step and notes whether the oracle or the references changed since the
  // last solve (which keeps its factorisation or linear terms otherwise). Allocates nothing.
  template <class T>
  void update(const embedded::StepView<T>& step);
  // Solves the QP of the last update. `theta` is the candidate theta (the previous solution's)
  // when not null. On Solved, result() is the optimum (theta feasible); on any other outcome it is
  // partially overwritten.
  RiccatiOutcome solve(const VecM* theta) noexcept;
  [[nodiscard]] const Result& result() const noexcept { return result_; }

  // The plan (u: m x N, theta) evaluated on the last update's step: its trajectories from the
  // state estimate, c, every row and the objective, in result() and max_violation() (a plan no
  // solve produced: embedded::FixedAutoSolver's fallback, the last Solved plan shifted).
  void evaluate_plan(const TrajU& u, const VecM& theta) noexcept;

  // The time check of the next solves (nullptr: none).
  void set_deadline(Expired expired, const void* context) noexcept {
    expired_ = expired;
    deadline_context_ = context;
  }
  // Forget the working set of the last solve (the next solve starts from an empty one).
  void reset_working_set() noexcept { previous_working_.clear(); }
  // Rows of the working set the last solve started from (the shifted previous one).
  [[nodiscard]] int hot_start_rows() const noexcept { return hot_start_rows_; }
  // Rows that joined in the batch start of the last solve and stayed (0: no batch start).
  [[nodiscard]] int batch_rows() const noexcept { return batch_rows_; }
  // Rows in the working set at the end of the last solve, and of them terminal rows.
  [[nodiscard]] int active_rows() const noexcept { return active_rows_; }
  [[nodiscard]] int active_terminal_rows() const noexcept { return active_terminal_rows_; }
  // Proximal rounds for theta in the last solve (0: terminal rows never bound).
  [[nodiscard]] int theta_rounds() const noexcept { return theta_rounds_; }
  // Newton steps of the barrier search for theta (find_theta) in the last solve.
  [[nodiscard]] int theta_search_steps() const noexcept { return theta_search_steps_; }
  // Riccati factorisations since setup (one per change of the oracle).
  [[nodiscard]] long factorizations() const noexcept { return factorizations_; }
  // Working-set changes of the last solve (0: the unconstrained solution was the answer).
  [[nodiscard]] int changes() const noexcept { return changes_; }
  // Of those, rows dropped again (their multiplier reached zero).
  [[nodiscard]] int drops() const noexcept { return drops_; }
  // Largest violation of a hard row of the returned solution (<= 0 when Solved), relative to 1 + |b|.
  [[nodiscard]] double max_violation() const noexcept { return max_violation_; }
  // Soft rows: how many, and of the last solve's answer the rows capped at their L1 weight, the
  // largest slack (absolute) and whether some slack exceeds softened_tolerance (1 + |b|).
  [[nodiscard]] int soft_count() const noexcept {
    if constexpr (kMayBeSoft) return soft_count_;
    return 0;
  }
  [[nodiscard]] int capped_rows() const noexcept {
    if constexpr (kMayBeSoft) return static_cast<int>(capped_.size());
    return 0;
  }
  [[nodiscard]] double max_slack() const noexcept { return max_slack_; }
  [[nodiscard]] bool softened() const noexcept { return softened_; }
  // The rows' multipliers of the last Solved answer in row order (out: all rows), in the QP's
  // scale (twice the dual method's): the working rows', the capped rows' L1 weight, 0 elsewhere.
  template <class Out>
  void row_multipliers(Out& out) const noexcept {
    out.setZero();
    for (int k = 0; k < static_cast<int>(working_.size()); ++k) out[working_[k]] = S(2) * multipliers_(k);
    for (int row : capped_) out[row] = soft_l1_[soft_slot(row)];
  }
  // Rows the working set can hold (min of the limit, MaxQ and N m + m).
  [[nodiscard]] int working_set_capacity() const noexcept { return static_cast<int>(half_normals_.cols()); }

 private:
  // Relative pivot below which a row is taken as dependent on the working rows, and relative
  // slope below which a step along a row's normal is taken as not moving it: the method's
  // cancellation limits, at 500 and 4500 units of double's rounding; float's own (7 digits).
  static constexpr S kDependentPivot = std::is_same_v<S, float> ? S(1e-5) : S(1e-13);
  static constexpr S kFlatSlope = std::is_same_v<S, float> ? S(1e-4) : S(1e-12);
  // Batch start rounds at most (each adds the rows still violated after the last one's drops).
  static constexpr int kBatchRounds = 4;

  struct Stage {
    MatMN gain;              // u_i = gain xt_i + feedforward_i
    SmallCholesky<S, NU> quu;  // Cholesky L L' of R + Bt' P_{i+1} Bt (substitution loops: no
                               // level-3 solver's set-up, nor its code on a board)
    MatMM factor_inverse;    // L^-1 (lower triangular): the half normals apply it m x m at a time
    MatNM qxu;               // At' P_{i+1} Bt
    VecN p_next_tt;          // P_{i+1} tt
    VecM feedforward;
    // Fu u_i <= fu and Fx xb_{i+1} <= fx: in owned_rows_[i] or in the core that setup was given
    const InputRows* input_rows = nullptr;
    const StateRows* state_rows = nullptr;
    const S* fu = nullptr;
    const S* fx = nullptr;
    int lu = 0, lx = 0;
    int first_row = 0;       // global index of its first row: lu input rows, then lx state rows
    [[nodiscard]] const RowsM& Fu() const { return input_rows->dense(); }
    [[nodiscard]] const RowsN& Fx() const { return state_rows->dense(); }
  };
  // A stage's rows when this object keeps its own copy (OwnsRows).
  struct OwnedStageRows {
    InputRows input_rows;
    StateRows state_rows;
    VecLU fu;
    VecLX fx;
  };

  // lq_active_set_impl.hpp
  bool factor();
  void steady_inputs();
  void linear_pass();
  void unconstrained_inputs();
  void stage_rows(const Stage& st, int i);
  // out (=, +=, -=) M x for a matrix of run-time size: Eigen's general kernels on the host (dynamic
  // capacities, large sizes), a coefficient loop with fixed capacities (small sizes; on a board
  // the kernels' code alone was 5.5 KB of flash: GEMV three times and GEMM for find_theta's Hessian).
  enum class Into { Assign, Add, Subtract };
  template <Into into, class Out, class M, class X>
  static void product(Out&& out, const M& matrix, const X& x) noexcept {
    if constexpr (Cap::fixed) {
      if constexpr (into == Into::Assign) out.noalias() = matrix.lazyProduct(x);
      else if constexpr (into == Into::Add) out.noalias() += matrix.lazyProduct(x);
      else out.noalias() -= matrix.lazyProduct(x);
    } else {
      if constexpr (into == Into::Assign) out.noalias() = matrix * x;
      else if constexpr (into == Into::Add) out.noalias() += matrix * x;
      else out.noalias() -= matrix * x;
    }
  }
  // xt_ <- At xt_ + Bt u_i_ + tt (one step of the learned model)
  void learned_step() noexcept {
    At_product_.template multiply_vector<false>(At_, xt_, next_);
    Bt_product_.template multiply_vector<false>(Bt_, u_i_, residual_);
    xt_ = next_ + residual_ + tt_;
  }
  void terminal_rows();
  int evaluate_rows();
  int worst_row() const;
  RiccatiOutcome finish() noexcept;
  bool find_theta() noexcept;
  bool terminal_rows_hold() const noexcept;
  [[nodiscard]] bool is_terminal(int row) const noexcept { return row >= total_rows_; }
  template <class V>
  auto u_block(V& v, int i) const {
    return v.template segment<NU>(i * m_, m_);
  }
  template <class V>
  auto theta_block(V& v) const {
    return v.template segment<NU>(N_ * m_, m_);
  }

  // lq_active_set_dual.hpp
  RiccatiOutcome active_set() noexcept;
  RiccatiOutcome add_rows(int violated) noexcept;
  bool hot_start() noexcept;
  RiccatiOutcome batch_start() noexcept;
  bool prepare_row(int row) noexcept;
  bool append_row(int row, S multiplier, S unconstrained_residual, S diagonal = 0) noexcept;
  void remove_row(int k) noexcept;
  // soft rows (lq_active_set_dual.hpp)
  bool shift_diagonal(int k, S delta) noexcept;
  void set_beyond(int k, bool beyond) noexcept;
  bool cap_working_row(int k) noexcept;
  void cap_prepared_row(int row) noexcept;
  void uncap_prepared_row(int row) noexcept;
  void shift_unconstrained(const VecV& half, S weight) noexcept;
  // The slot of a row among the soft rows, -1 for a hard row: a map of the rows with dynamic
  // capacities, a binary search of the soft rows (increasing) with fixed ones (no RAM per row).
  [[nodiscard]] int soft_slot(int row) const noexcept {
    if (soft_count() == 0) return -1;
    if constexpr (!Cap::fixed) {
      return soft_slot_[row];
    } else {
      const int* end = soft_rows_ + soft_count();
      const int* at = std::lower_bound(soft_rows_, end, row);
      return at != end && *at == row ? static_cast<int>(at - soft_rows_) : -1;
    }
  }
  // The dual method's multipliers are half the QP's (its cost is u'H u + 2 g'u, whose gradient is
  // 2 (H u + g)): in them a soft row's multiplier bound is l1 / 2 and its L2 weight l2 / 2.
  [[nodiscard]] S half_l1(int slot) const noexcept { return S(0.5) * soft_l1_[slot]; }
  [[nodiscard]] S half_l2(int slot) const noexcept { return S(0.5) * soft_l2_[slot]; }
  bool equality_multipliers() noexcept;
  void inverse_hessian(const VecV& half, VecV& out) noexcept;
  S half_dot(int k) const noexcept;
  bool make_dual_feasible() noexcept;
  void move_to_multipliers() noexcept;
  bool theta_stationary() const noexcept;
  RiccatiOutcome verified() const noexcept;
  RiccatiOutcome verified_or_resolved() noexcept;
  bool refine() noexcept;
  RiccatiOutcome refined_and_verified() noexcept;
  bool proximal_round() noexcept;
  void half_normal(int row) noexcept;

  int n_ = 0, m_ = 0, N_ = 0, j_ = 1, lt_ = 0, total_rows_ = 0, all_rows_ = 0;
  // row states in in_working_
  static constexpr char kOut = 0, kWorking = 1, kCapped = 2;
  // Capacities that hold no soft row (a hard problem's compile-time-sized solver) make the soft
  // rows' branches constant-false, so the compiler leaves them out (flash on a board).
  static constexpr bool kMayBeSoft = !Cap::fixed || Cap::soft_rows > 0;
  // Whether working row k is past its L1 weight, and whether capped terminal rows moved theta.
  [[nodiscard]] bool is_beyond(int k) const noexcept { return kMayBeSoft && beyond_[k] != 0; }
  [[nodiscard]] bool theta_shifted() const noexcept { return kMayBeSoft && theta_shifted_; }
  [[nodiscard]] bool any_capped(bool previous = false) const noexcept {
    return kMayBeSoft && !(previous ? previous_capped_ : capped_).empty();
  }
  LqActiveSetLimits limits_;
  Expired expired_ = nullptr;
  const void* deadline_context_ = nullptr;
  long factorizations_ = 0;
  int changes_ = 0, drops_ = 0, hot_start_rows_ = 0, batch_rows_ = 0, active_rows_ = 0, active_terminal_rows_ = 0, theta_rounds_ = 0,
      theta_search_steps_ = 0;
  long batch_rounds_ = 0;  // batch rounds begun since setup (each may move the point and the rows)
  double max_violation_ = 0;
  double max_slack_ = 0;
  bool softened_ = false;
  // soft rows: their count, each row's slot (-1 hard; stored only when the problem can have soft
  // rows) and the slots' weights (here or in the core given to setup)
  using VecSoft = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, Cap::soft_storage, 1>;
  struct NoStorageSoft {};
  int soft_count_ = 0;
  std::conditional_t<Cap::fixed, NoStorageSoft, std::vector<int>> soft_slot_;
  std::conditional_t<OwnsRows, StageVector<int, Cap::soft_rows>, NoStorageSoft> owned_soft_rows_;
  std::conditional_t<OwnsRows, VecSoft, NoStorageSoft> owned_l1_, owned_l2_;
  const int* soft_rows_ = nullptr;  // the soft rows, increasing (here or in the core)
  const S* soft_l1_ = nullptr;
  const S* soft_l2_ = nullptr;
  S terminal_soft_l1_ = 0;  // the largest L1 weight of a soft terminal row (the proximal weight's floor)
  // rows capped at their L1 weight (kCapped), now and at the end of the last solve
  StageVector<int, Cap::soft_rows> capped_, previous_capped_;
  // the theta of the proximal term (theta_ref); v_unc_'s theta block is it minus the capped
  // terminal rows' share
  VecM theta_ref_;
  bool theta_shifted_ = false;  // v_unc_'s theta differs from theta_ref_ (capped terminal rows)
  MatNN At_;
  bool diagonal_weights_ = false;  // Qt, Qtf, R diagonal: the cost by elementwise products
  VecN qt_diagonal_, qtf_diagonal_;
  VecM r_diagonal_;
  MatNM Bt_;
  // At, Bt by their nonzeros, listed when the oracle changes (the passes' products on a core
  // without SIMD: the quadrotor's At has 25 of 100)
  SparseProduct<S, NX, NX> At_product_;
  SparseProduct<S, NX, NU> Bt_product_;
  MatMM BtBt_;
  VecN tt_;
  // The nominal model, gain and weights: a copy here (OwnsRows) or the core's given to setup (one
  // copy in a heap-free solver with an interior point), read through the accessors below.
  struct Constants {
    MatNN A, Qt, Qtf;
    MatNM B;
    SparseProduct<S, NX, NX> A_product;
    SparseProduct<S, NX, NU> B_product;
    MatMN K;
    MatMM R;
    VecN s;
  };
  struct NoConstants {};
  std::conditional_t<OwnsRows, Constants, NoConstants> owned_constants_;
  const MatNN *A_ = nullptr, *Qt_ = nullptr, *Qtf_ = nullptr;
  const MatNM* B_ = nullptr;
  const MatMN* K_ = nullptr;
  const MatMM* R_ = nullptr;
  const VecN* s_ = nullptr;
  // A and B by their nonzeros (the row simulations' products on a core without SIMD)
  const SparseProduct<S, NX, NX>* A_product_ = nullptr;
  const SparseProduct<S, NX, NU>* B_product_ = nullptr;
  [[nodiscard]] const MatNN& A() const noexcept { return *A_; }
  [[nodiscard]] const MatNM& B() const noexcept { return *B_; }
  [[nodiscard]] const VecN& s() const noexcept { return *s_; }
  [[nodiscard]] const MatMN& K() const noexcept { return *K_; }
  [[nodiscard]] const MatNN& Qt() const noexcept { return *Qt_; }
  [[nodiscard]] const MatNN& Qtf() const noexcept { return *Qtf_; }
  [[nodiscard]] const MatMM& R() const noexcept { return *R_; }
  // the step: the oracle (L, M, t as At, Bt, tt), the state estimate and the references
  VecN x_hat_;
  bool oracle_changed_ = true, references_changed_ = true, have_step_ = false;
  bool factored_ = false, linear_valid_ = false;
  S rho_ = 1;  // proximal weight of theta
  S theta_scale_ = 1;  // 1 / sqrt(rho_): theta's part of H^-1/2
  bool ustar_given_ = false;  // the step's ustar is used (else computed from the learned model)
  TrajU ustar_, ustar_given_values_;  // m x N input references in use, and the step's own
  // n x N state references in use: fixed-size columns, so that products with them are unrolled
  // (a column of a dynamic matrix would take the general matrix-vector kernel each time)
  TrajN xstar_;
  StageVector<Stage, MaxN> stages_;
  StageVector<int, Cap::rows> row_stage_;  // stage of each stage row
  bool uniform_stages_ = true;      // every stage has the same row counts (the shift maps rows)
  // The rows' storage when this object keeps its own copy (OwnsRows), else none: the rows of the
  // core given to setup are read (the pointers below point there, or here).
  struct NoStorage {};
  StageVector<OwnedStageRows, OwnsRows ? MaxN : 0> owned_rows_;
  std::conditional_t<OwnsRows, TermN, NoStorage> owned_F_xTheta_;
  std::conditional_t<OwnsRows, TermM, NoStorage> owned_F_theta_;
  std::conditional_t<OwnsRows, VecLT, NoStorage> owned_f_xTheta_;
  const TermN* terminal_state_rows_ = nullptr;  // F_xTheta xb_j + F_theta theta <= f_xTheta
  const TermM* terminal_theta_rows_ = nullptr;
  const S* terminal_rhs_ = nullptr;
  [[nodiscard]] const TermN& F_xTheta() const noexcept { return *terminal_state_rows_; }
  [[nodiscard]] const TermM& F_theta() const noexcept { return *terminal_theta_rows_; }
  [[nodiscard]] auto f_xTheta() const noexcept { return rhs(terminal_rhs_, lt_); }
  [[nodiscard]] static auto rhs(const S* values, int size) noexcept {
    return Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>(values, size);
  }
  bool terminal_active_ = false;    // terminal rows take part (else theta is found afterwards)
  // the current primal point v = (u, theta) and its rows
  VecV v_;                          // N m + m
  VecV v_unc_;                      // the unconstrained point (u_unc, theta_ref)
  Result result_;                   // xt, xb: the trajectories of v (xt_1..xt_N, xb_1..xb_N)
  VecRows residual_rows_;           // a'v - b of every row (stage rows, then terminal rows)
  VecRows row_inverse_scale_;       // 1 / (1 + |b|) of every row
  VecRows row_threshold_;           // row_tolerance (1 + |b|): a row holds when a'v - b <= this
  // dual active set: working set, the half normals of its rows (columns: see half_normal()) and
  // how many u blocks of each can be nonzero, the Cholesky factor of S = A_W H^-1 A_W' (the Gram
  // matrix of the half normals), multipliers, and the rows' residuals at the unconstrained point
  // (S lambda = that, for W)
  StageVector<int, MaxQ> working_, previous_working_;
  StageVector<char, Cap::rows> in_working_;
  MatVQ half_normals_;
  Eigen::Matrix<int, Eigen::Dynamic, 1, Eigen::ColMajor, MaxQ, 1> normal_blocks_;
  MatQQ schur_factor_;
  StageVector<char, MaxQ> beyond_;  // working row past its L1 weight (soft, l2 > 0): diagonal 1/l2 in S
  VecQ multipliers_, unconstrained_residuals_, schur_rhs_, schur_step_, update_;
  VecV half_normal_;                // the prepared row's half normal, nonzero in half_blocks_ u blocks and theta
  int half_blocks_ = 0;
  VecV half_step_, direction_;      // a combination of half normals, and H^-1 of it (a step in v)
  S curvature_ = 0;                 // a_p' H^-1 a_p of the prepared row
  // workspace
  MatNN P_, PA_, P_next_;
  MatNM PB_;
  MatMN qux_;
  MatMM quu_;
  VecN p_, w_, xt_, xb_, residual_, next_;
  VecM u_i_, qu_, ru_;
  Eigen::LLT<MatMM> btbt_llt_;
  VecLT theta_rhs_, theta_slack_;
  TermY theta_rows_, theta_scaled_;  // [F_theta 1]
  MatY theta_hessian_;
  VecY theta_y_, theta_gradient_, theta_step_;
  Eigen::LLT<MatY> theta_llt_;
};

}  // namespace lbmpc::detail
