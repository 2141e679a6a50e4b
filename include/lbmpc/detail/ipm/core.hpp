#pragma once
// Workspace and algorithm of the sparse interior-point solver (lbmpc::detail: not a public API;
// installed because the compile-time-sized solver instantiates it for the user's sizes).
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
// Barrier weights d = lambda / s of strongly active rows reach 1e15 and more near the optimum, and
// the Riccati products that hold them lose the digits of everything else; the corrector is therefore
// checked against the unregularised linearised KKT system and refined with the same factorisation
// when its residual is not negligible beside the dual tolerance (iterative refinement).
//
// The engine is a template on the state and input sizes so that the quadrotor's 10 x 3 blocks are
// fixed-size Eigen types; Eigen::Dynamic is the general fallback. State trajectories have N + 1
// columns, column k holding z_k (column 0 is the fixed z_0 = [x_hat; x_hat]).
//
// The core is also a template on the scalar (double or float) and on its storage capacities
// (storage.hpp): Eigen::Dynamic sizes everything at setup; fixed capacities put every array inside
// the object, so the compile-time-sized solver (lbmpc/embedded/fixed_ipm_solver.hpp) needs no heap.
// It reads its data through the views of lbmpc/embedded/views.hpp and never throws, allocates
// (after setup) or uses RTTI: it builds with -fno-exceptions -fno-rtti.
#include <Eigen/Dense>
#include <array>
#include <type_traits>

#include "lbmpc/detail/ipm/row_block.hpp"
#include "lbmpc/detail/ipm/small_cholesky.hpp"
#include "lbmpc/detail/ipm/storage.hpp"
#include "lbmpc/detail/sparse_product.hpp"
#include "lbmpc/embedded/views.hpp"
#include "lbmpc/settings.hpp"
#include "lbmpc/status.hpp"

namespace lbmpc::detail {

namespace ipm_detail {
template <class X>
typename X::Scalar inf_norm(const X& x) {
  return x.size() ? x.cwiseAbs().maxCoeff() : typename X::Scalar(0);
}
}  // namespace ipm_detail

template <class S, int NX, int NU, class Cap = DynamicCapacity>
class IpmCore {
  static_assert(std::is_floating_point_v<S>, "IpmCore: the scalar is float or double");
  static_assert(!Cap::fixed || (NX != Eigen::Dynamic && NU != Eigen::Dynamic),
                "IpmCore: fixed capacities need fixed state and input sizes");

 public:
  static constexpr int NZ = NX == Eigen::Dynamic ? Eigen::Dynamic : 2 * NX;
  static constexpr int MaxN = Cap::horizon;
  static constexpr int MaxN1 = Cap::horizon_plus_one;
  using Scalar = S;
  using MatNN = Eigen::Matrix<S, NX, NX>;
  using MatNU = Eigen::Matrix<S, NX, NU>;
  using MatUN = Eigen::Matrix<S, NU, NX>;
  using MatUU = Eigen::Matrix<S, NU, NU>;
  using MatZZ = Eigen::Matrix<S, NZ, NZ>;
  using MatZU = Eigen::Matrix<S, NZ, NU>;
  using MatUZ = Eigen::Matrix<S, NU, NZ>;
  using VecN = Eigen::Matrix<S, NX, 1>;
  using VecU = Eigen::Matrix<S, NU, 1>;
  using VecZ = Eigen::Matrix<S, NZ, 1>;
  using TrajZ = Eigen::Matrix<S, NZ, Eigen::Dynamic, Eigen::ColMajor, NZ, MaxN1>;
  using TrajU = Eigen::Matrix<S, NU, Eigen::Dynamic, Eigen::ColMajor, NU, MaxN>;
  using TrajN = Eigen::Matrix<S, NX, Eigen::Dynamic, Eigen::ColMajor, NX, MaxN>;
  // One entry per inequality row and per bound sigma >= 0 of a soft row's slack (the extended
  // rows: the pairs of slack and multiplier of the iteration), and one per soft row.
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, Cap::extended_rows, 1>;
  using VecS = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, Cap::soft_storage, 1>;
  using TermX = Eigen::Matrix<S, Eigen::Dynamic, NX, Eigen::ColMajor, Cap::terminal_rows, NX>;
  using TermU = Eigen::Matrix<S, Eigen::Dynamic, NU, Eigen::ColMajor, Cap::terminal_rows, NU>;
  using VecT = Eigen::Matrix<S, Eigen::Dynamic, 1, Eigen::ColMajor, Cap::terminal_rows, 1>;

  // The optimiser in the core's scalar: columns are stages (Solution's fields).
  using Result = CoreResult<S, NX, NU, MaxN, Cap::soft_storage>;

  // One search direction of the Newton system.
  struct Direction {
    TrajU du;    // m x N
    TrajZ dz;    // 2n x (N+1), column 0 stays zero
    TrajZ dpi;   // 2n x (N+1), column k+1 multiplies the dynamics of stage k
    VecU dtheta;
    Vec ds, dlam;
  };

  // Copies the (validated) problem and sizes all workspace: the only allocation, none at all
  // with fixed capacities (whose bounds the caller has checked).
  template <class T>
  void setup(const embedded::ProblemView<T>& problem, const IpmSettings& settings);
  // Copies the (validated) step data. Allocates nothing.
  template <class T>
  void update(const embedded::StepView<T>& step);
  SolveStatus solve() noexcept;
  [[nodiscard]] const Result& result() const { return result_; }
  [[nodiscard]] const SolveInfo& info() const { return info_; }
  [[nodiscard]] int horizon() const { return N_; }
  // The problem's rows as copied at setup (stage k's input and state rows, their right-hand
  // sides, the terminal rows and theirs), for the Riccati paths of embedded::FixedAutoSolver,
  // which read them here instead of keeping a second copy. Valid until the next setup.
  [[nodiscard]] const RowBlock<S, NU, Cap::input_rows>& input_rows(int k) const { return Fu_[k]; }
  [[nodiscard]] const RowBlock<S, NX, Cap::state_rows>& state_rows(int k) const { return Fx_[k]; }
  [[nodiscard]] const S* input_rhs(int k) const { return h_.data() + off_u_[k]; }
  [[nodiscard]] const S* state_rhs(int k) const { return h_.data() + off_x_[k]; }
  [[nodiscard]] const TermX& terminal_state_rows() const { return F_xTheta_; }
  [[nodiscard]] const TermU& terminal_theta_rows() const { return F_theta_; }
  [[nodiscard]] const S* terminal_rhs() const { return h_.data() + off_t_; }
  // The nominal model, the gain and the weights as copied at setup (the Riccati paths of
  // embedded::FixedAutoSolver read them here too).
  [[nodiscard]] const MatNN& nominal_A() const { return A_; }
  [[nodiscard]] const MatNU& nominal_B() const { return B_; }
  [[nodiscard]] const SparseProduct<S, NX, NX>& nominal_A_product() const { return nominal_A_; }
  [[nodiscard]] const SparseProduct<S, NX, NU>& nominal_B_product() const { return nominal_B_; }
  [[nodiscard]] const VecN& nominal_s() const { return s_nominal_; }
  [[nodiscard]] const MatUN& gain() const { return K_; }
  [[nodiscard]] const MatNN& stage_weight() const { return Qt_; }
  [[nodiscard]] const MatNN& terminal_weight() const { return Qtf_; }
  [[nodiscard]] const MatUU& input_weight() const { return R_; }
  // The soft rows (docs/problem.md): their count, their indices in the order of all rows (stage
  // k's input rows, then its state rows, k = 0..N-1, then the terminal rows) and their weights.
  [[nodiscard]] int soft_count() const { return ns_; }
  [[nodiscard]] const int* soft_rows() const { return soft_row_.data(); }
  [[nodiscard]] const S* soft_l1() const { return soft_l1_.data(); }
  [[nodiscard]] const S* soft_l2() const { return soft_l2_.data(); }
  // The rows' multipliers of the last iterate (the solution's when Solved), in row order.
  [[nodiscard]] auto multipliers() const { return lam_.head(nc_); }

  IpmSettings settings;
  bool have_previous = false;  // the last solve was Solved and its solution is stored for warm starts
  // The last solve was PrimalInfeasible with a certificate at eps_infeasible, stored in prev_* for
  // a warm start to test first (previous_certificate_holds()).
  bool have_certificate = false;
  int previous_iterations = 0;  // the iterations of that solve

 private:
  // Refinement rounds of one Newton step at most (each one solve with the same factorisation).
  static constexpr int kMaxRefinements = 3;
  // The refinement check (about one solve) runs only where the Riccati solve can lose digits: once
  // the dual residual is within kRefineWithin of its tolerance, or once a barrier weight lambda/s
  // exceeds kRefineWeight times the largest cost curvature. Elsewhere a Newton step needs only a
  // few correct digits. On the disturbed loop (N = 5..240) every step that needed refinement met
  // one of the two (the dual residual within 1.1x, or weights above 6e5); half the iterations
  // meet neither.
  static constexpr S kRefineWithin = S(10);
  static constexpr S kRefineWeight = S(1e4);
  // Iterations after an acceptable iterate (eps_mu_acceptable) that do not improve on it, before
  // the solve stops with it (iterations_impl.hpp).
  static constexpr int kStalledIterations = 3;
  // Iterations without a better iterate, none acceptable, after which a certificate of
  // infeasibility at 1e-3 ends the solve (iterations_impl.hpp).
  static constexpr int kStalledInfeasible = 8;
  // Centrality correctors (Gondzio) per iteration at most, tried when the step is below
  // kCorrectAlpha; each one solve with the same factorisation.
  static constexpr int kMaxCorrectors = 2;
  static constexpr S kCorrectAlpha = S(0.9);
  // Polishing (polish_impl.hpp): weight of a held row, relative to the largest cost curvature, and
  // rounds of the method of multipliers at most (one solve each, one factorisation for all).
  static constexpr S kPolishWeight = S(1e8);
  static constexpr int kPolishRounds = 4;
  // Attempts at most (a held row with a negative multiplier is released for the next).
  static constexpr int kPolishAttempts = 3;
  // A Solved iterate is polished when a row's slack (relative to 1 + |h|) and multiplier both
  // exceed this: its inputs can then be off by up to about 20 times that (measured on the
  // disturbed loop: 1.1e-6 from a row at 5.8e-8). About 1 solve in 6 is polished at N = 240.
  static constexpr S kPolishAmbiguity = S(1e-8);
  // A solve that stopped short (NumericalFailure, MaxIterations) is polished when its best
  // iterate's KKT error is within this factor of the tolerances: near the optimum, where the
  // guess of the active set is right; far from it a polish would cost a factorisation for nothing.
  static constexpr S kPolishNear = S(1e3);
  // Early polish (IpmSettings::early_polish): tried once the gap (relative, as eps_mu) is below
  // kEarlyPolishGap and the residuals within kEarlyPolishResidual of their tolerances, and again
  // whenever the gap has fallen by kEarlyPolishFall since the last try. On the disturbed loop at
  // N = 30 (cold, seed 1; before the two rules below): 1e-4 / 1e2 gave 5.3 iterations, 1e-2 / 1e4
  // 4.3, 1 / 1e6 3.6 but more failed tries (15 % against 1.5 %) and a slower median (375 against
  // 360 us). With the rules below, 1e-2 / 1e4 gave 5.1 iterations and 1.0 polish a solve. Once
  // the guess had its margin (kGuessMargin), the rules below are what keeps a try from being
  // early, and the gap test only held the polish back where many rows are inactive: hover at
  // N = 240, whose gap (the sum over 8 times the rows of N = 30) was still 8 when the residuals
  // were 2e3..2e4 times their tolerances, took 3 iterations + a polish against N = 30's 2. With
  // 1e2 / 1e5 it takes 2, and the disturbed replays 0.1-0.25 fewer than with 1 / 1e4, with the
  // same polishes a solve (docs/performance.md, issue 38's third round).
  static constexpr S kEarlyPolishGap = S(1e2);
  static constexpr S kEarlyPolishResidual = S(1e5);
  static constexpr S kEarlyPolishFall = S(1e-2);
  // The guess whose stillness a try waits for: the rows with lambda > kGuessMargin * s. The
  // polish itself holds every row with lambda > s, but a weakly active row (both tending to 0)
  // can cross lambda = s at every iteration, and with the margin 1 the guess changed until the
  // iterate had converged (disturbed, N = 240: tries that succeeded at once came at iteration 8,
  // with the gap at 1e-8; the residuals had met kEarlyPolishResidual from iteration 6). With 10:
  // 0.5-0.6 fewer iterations at N = 30 and 240 and -6 to -13 % on the medians (3 gave less; 30
  // 0.1 fewer iterations than 10, and no faster).
  static constexpr S kGuessMargin = S(10);
  // The cold start's complementarity products (IpmSettings::cold_start, both kinds): every row of
  // G starts with lambda = kColdProduct / s, its slack s = max(h - G w, 1) at the centred primal
  // point, so rows far from their bounds start with small multipliers, the near and violated
  // ones with kColdProduct, and every product s lambda is kColdProduct (a soft row's sigma bound
  // keeps its own nu: initial_soft_multipliers()). On the disturbed replays (seeds 1-3; issue
  // 38's fourth round in docs/performance.md) it took 0.5-0.8 fewer iterations than constant
  // multipliers of 1 at N = 5, 30 and 240, the most in one solve 17-19 at N = 240 as before;
  // 10 was within 0.1 of 5, 2 gave about half the gain, 1 was 0.05 worse than constant 1.
  // Constant multipliers of 3 had gained 0.3-0.6 but ran one N = 240 step (seed 1, k = 599) to
  // the iteration cap; this start takes 10 iterations there (8 before). Double only: in float
  // (IpmSettings::single_precision(), no polish) the CVXOPT case ref_quad_far_N60 then ended
  // with u0 1.6e-4 from the reference, past the float tests' bound of 1e-4, so float keeps
  // multipliers of 1 (and its Cortex-M4F instruction counts).
  static constexpr S kColdProduct = S(5);
  // Near-optimum tries per solve at most, each only once the guess of the active rows has held
  // still for an iteration: on the hardest steps at N = 240 (15-17 iterations) up to five tries of
  // three attempts each had doubled the solve time for no iteration saved (a single attempt per
  // try instead cost the N = 30 cold median 15 %).
  static constexpr int kEarlyPolishTries = 2;
  // A warm start at all, and with it the early polish of its first iterate, only when the
  // previous solve took at most this many iterations. More means the active set is moving (the
  // stretches after a jump at N = 240, 9-19 iterations a solve). The first polish came first
  // (kept to these warm starts, it had brought the warm start's p99 from 1.05-1.15x the cold
  // start's down; with a single attempt instead of three the median doubled, seed 2: 1370 ->
  // 2822 us). The warm start itself followed (issue 38's fourth round): after longer solves it
  // took about as many iterations as a cold one (-2 to +2) and more factorisations (failed
  // polish tries: 4-7 a solve above its iterations, against 1-5 cold), so the warm start's
  // slowest steps were slower than the cold start's (p99 1.06x at N = 240, seed 3). With 8 the
  // p99 ratios at N = 240 were 0.96-0.99 in one run and 0.97-1.04 in another (timing noise:
  // above the cold start's p99 both modes now start cold on most steps), the medians
  // unchanged; 10 left the steps after a solve of 9-10 (p99 1.02x on seed 3), 6 cost seed 3's
  // median 9 %.
  static constexpr int kWarmAfter = 8;
  // A warm start is taken only when the dual residual of its point over the first
  // kWarmGuardStages stages is at most kWarmGuard times the cold point's there: after a jump of the
  // references the previous solution is far from the new one, and unguarded a warm start took up
  // to twice the cold start's iterations. On the disturbed loop (seed 1, 2000 steps) that ratio is
  // at least 0.27 (median 1.0) at the 49 jumps and at most 0.11 (p99 0.05) at the other steps, at N = 30
  // and 240 alike. Over the whole horizon the two overlapped at N = 240 (jumps 0.05-1.1, the others'
  // p99 0.31: the shift's error at the far end), and a guard there of 0.1 let jumps through (p99
  // 1.0-1.1x the cold start's) or, at 0.05, refused half the good warm starts.
  static constexpr S kWarmGuard = S(0.2);
  static constexpr int kWarmGuardStages = 5;

  // --- setup-time constants ---
  // nc_ inequality rows; ns_ of them soft, each with a slack sigma >= 0 whose bound is the extended
  // row nc_ + k (k the soft row's slot): its slack is sigma itself, its multiplier nu. nt_ = nc_ + ns_.
  int n_, m_, N_, n2_, nc_, j_;
  int ns_ = 0, nt_ = 0;
  int stage_soft_ = 0, soft_per_stage_ = 0;  // soft slots of the stages (then the terminal's), stage 0's
  bool uniform_soft_ = true;  // every stage softens the same state rows (the warm start's shift maps them)
  MatNN A_;
  MatNN A_transpose_;  // for the sweeps' products A' x in column form (no dot products)
  // A and B by their nonzeros, for the factorisation's products with them
  SparseProduct<S, NX, NX> nominal_A_;
  SparseProduct<S, NX, NU> nominal_B_;
  MatNU B_;
  VecN s_nominal_;
  MatUN K_;
  MatNN Qt_, Qtf_, H2Q_, H2Qf_;
  MatUU R_, H2R_;
  StageVector<RowBlock<S, NU, Cap::input_rows>, MaxN> Fu_;
  StageVector<RowBlock<S, NX, Cap::state_rows>, MaxN> Fx_;
  TermX F_xTheta_;
  TermU F_theta_;
  StageVector<int, MaxN> lu_, lx_;
  int lt_;
  StageVector<int, MaxN> off_u_, off_x_;  // row offsets of the stage blocks in s / lambda
  int off_t_ = 0;                   // row offset of the terminal rows
  Vec h_;                           // right-hand sides of all inequality rows (0 for the sigma bounds)
  StageVector<int, Cap::soft_rows> soft_row_;  // row of each soft slot, increasing
  VecS soft_l1_, soft_l2_;          // their weights
  S primal_scale_ = 1;
  S cost_curvature_ = 1;  // largest diagonal entry of 2R and 2Qt: the scale of barrier weights

  // --- per-step data ---
  MatNN At_;
  // At' stored: the factorisation's products At' X then run in column form (ipm_detail::assign_product)
  MatNN At_transpose_;
  MatNU Bt_;
  // At and Bt by their nonzeros (listed at each update()), for the factorisation's products
  SparseProduct<S, NX, NX> learned_A_;
  SparseProduct<S, NX, NU> learned_B_;
  MatZU Bbar_;
  VecZ bbar_;
  MatUU BtBt_;
  Eigen::LLT<MatUU> BtBt_llt_;
  TrajU ustar_, gu_;  // m x N
  TrajZ gz_;          // 2n x (N+1), gradient of z_k in column k
  TrajN xstar_;       // n x N
  S objective_constant_ = 0;
  S dual_scale_ = 1;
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
  VecS prev_sigma_;  // with prev_u_ .. prev_lam_: the last Solved solution, or the last certificate
  // best iterate of the current solve (smallest scaled KKT error), returned on MaxIterations/TimeLimit
  TrajU best_u_;
  TrajZ best_pi_;
  VecU best_theta_;
  Vec best_s_, best_lam_;
  S best_error_ = 0;
  int best_iteration_ = -1;
  bool best_acceptable_ = false;  // the remembered iterate meets the acceptable tolerances
  // Polishing runs in double only (IpmSettings::polish): a float core keeps no storage for it.
  static constexpr bool kPolishes = std::is_same_v<S, double>;
  struct NoPolish {};
  // multipliers of the held rows while polishing (0 elsewhere)
  std::conditional_t<kPolishes, Vec, NoPolish> polish_lam_;
  // each row while polishing: kFree, kHeld (an equality; a soft row's slack 0) or kPenalised (a
  // violated soft row: its penalty l1 r + 1/2 l2 r^2 of the residual r, exact in one Newton step)
  std::conditional_t<kPolishes, StageVector<char, Cap::rows>, NoPolish> polish_kind_;
  static constexpr char kFree = 0, kHeld = 1, kPenalised = 2;

  // --- residuals ---
  TrajU ru_;
  TrajZ rz_;
  VecU rtheta_;
  Vec rin_, rc_, v_, d_;
  // soft rows: the stationarity residual of sigma (l1 + l2 sigma - lambda - nu)
  VecS rsig_;
  S farkas_dual_norm_ = 0;  // ||G' lambda + E' pi||_inf of the current iterate
  S farkas_value_ = 0;      // h' lambda + b' pi of the current iterate
  S quad_value_ = 0;        // 0.5 w'Hw + g'w of the current iterate
  S hessian_term_norm_ = 0; // ||H w||_inf of the current iterate

  // --- Riccati factorisation (per iteration) ---
  // Value Hessians of z_{k+1} and z_k in the backward recursion, P_[k % 2] holding P_k: only the
  // recursion reads them (the solves use the gains), so two suffice whatever the horizon.
  std::array<MatZZ, 2> P_;
  MatNN terminal_gram_;                // F_xTheta' D F_xTheta of the terminal rows (in Qb_j)
  StageVector<MatZU, MaxN> Kfb_transpose_;  // feedback of stage k, transposed (du_k = Kfb dz_k + ...)
  StageVector<MatUU, MaxN> Ktheta_;    // feedforward sensitivity to dtheta (stages k < j)
  StageVector<SmallCholesky<S, NU>, MaxN> Rbar_chol_;
  MatUU Htt_, Rbar_, Y_, W_;
  MatNU Hxt_;
  SmallCholesky<S, NU> W_chol_;
  MatZZ T_;
  MatNN T21_;  // a transposed block of T_ in the factorisation (X of a product X A or X At)
  MatZU PB_, Ptheta_, Ptheta_prev_;
  MatUZ Sbar_;
  TrajU Kff_, rut_;
  TrajZ rzt_;
  VecU rthetat_, rbar_, tmp_u_;
  VecU ptheta_;  // theta's value gradient in the backward sweep (solve_newton)
  VecT terminal_column_;  // a column of D F_theta or D F_xTheta of the terminal rows (factor())
  // residual of a direction in the linearised stationarity (iterative refinement)
  TrajU eu_;
  TrajZ ez_;
  VecU etheta_;
  VecZ p_, p_prev_, tmp_z_;
  Vec tmp_c_;
  Direction aff_, cor_;
  Result result_;
  SolveInfo info_;

  void resize_direction(Direction& dir) const;
  void simulate_states();
  void slacks_from_primal(S floor);
  void centred_point();
  bool initial_point();
  void warm_point();
  bool choose_warm_start();
  bool previous_certificate_holds();
  S head_dual_residual_norm(int stages) const;
  void compute_residuals();
  void apply_G(const TrajU& u, const TrajZ& z, const VecU& theta, Vec& out) const;
  // The slacks' columns of the extended rows: out_r -= sigma at each soft row r, and the bound's
  // row nc_ + k gets -sigma_k, with sigma_k = sigma_source[nc_ + k] (s_ for the iterate, ds for a
  // direction: a bound's slack is sigma itself).
  void apply_sigma(const Vec& sigma_source, Vec& out) const;
  S dual_residual_norm() const;
  void apply_Gt(const Vec& y, TrajU& out_u, TrajZ& out_z, VecU& out_theta) const;
  bool factor();
  S first_regularization() const;
  void solve_newton(const TrajU& ru, const TrajZ& rz, const VecU& rtheta, const VecS* rsig, const Vec* rin,
                    const Vec* rc, Direction& dir, bool with_multipliers, bool eliminate_sigma = true);
  void soften_weights();
  // Qb_k, the barrier block of xb_k (riccati_impl.hpp): q += Qb_k, out -= Qb_k x.
  template <class Q>
  void add_barrier_block(int k, Q&& q) const;
  template <class X, class Out>
  void subtract_barrier_block(int k, const X& x, Out&& out);
  void initial_sigma();
  void initial_soft_multipliers();
  S soft_penalty(const Vec& row_values) const;
  S newton_residual(const Direction& dir);
  static void add_direction(Direction& dir, const Direction& delta, S sign);
  S max_step(const Direction& dir) const;
  S step_length(const Direction& dir, S tau, S product_floor) const;
  S correct_centrality(S alpha, S target, S tau, S product_floor);
  bool certificate_of_infeasibility(S eps) const;
  void fill_solution();
  void remember_if_best(S kkt_error, bool acceptable, int iteration);
  void restore_best();
  void remember_current();
  bool worth_polishing() const;
  bool polish(S eps_primal, S eps_dual, S eps_mu);
  bool polish_attempt(S delta, S eps_primal, S eps_dual, S eps_mu, bool& retry);
  S objective();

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
