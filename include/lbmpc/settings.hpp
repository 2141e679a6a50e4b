#pragma once
/// \file settings.hpp
/// Settings of the solvers. Every field has its default in-class; all fields take effect at the
/// next `solve()` (none needs a new setup).
#include "lbmpc/error.hpp"

namespace lbmpc {

/// How `solve()` chooses its starting point.
enum class WarmStart {
  Cold,      ///< u from the references, slacks and multipliers centred; no memory of earlier solves
  Shifted,   ///< previous solution moved one stage ahead (the MPC shift), last stage repeated
  Previous,  ///< previous solution as it is
};

/// Starting point of a cold start.
enum class ColdStart {
  Centred,   ///< u = ustar, theta = 0, slacks s = max(h - G w, 1), multipliers 5 / s (every
             ///< product s lambda 5): cheapest
  Mehrotra,  ///< one affine Newton step from there, then shifted inside: one factorisation more,
             ///< fewer iterations on strongly constrained problems
};

/// Settings of `SparseIpmSolver`. The defaults solve the quadrotor instance to about 1e-8 relative.
struct IpmSettings {
  /// Iteration cap; `solve()` returns MaxIterations when reached. Default 50, range >= 1.
  int max_iterations = 50;
  /// Wall-clock budget of one `solve()` in microseconds, checked after every iteration (so a solve
  /// overruns it by at most one iteration); on expiry `solve()` returns TimeLimit with the best
  /// iterate so far (smallest KKT error relative to the tolerances). 0 (default): no limit.
  double time_limit_us = 0;
  /// Stationarity tolerance (max-norm), relative to 1 + the largest of the cost gradient, H w and
  /// G'lambda + E'pi. Default 1e-9.
  double eps_dual = 1e-9;
  /// Inequality feasibility tolerance (max-norm), relative to 1 + the largest right-hand side.
  /// The dynamics hold exactly at every iterate. Default 1e-9.
  double eps_primal = 1e-9;
  /// Complementarity tolerance: the duality gap s'lambda, relative to 1 + |objective|. Default 1e-12.
  /// The objective of a step after a reference jump is large (1e3), and where rows are weakly
  /// active (multiplier and slack both small) u0 moves like the square root of the gap: with 1e-10,
  /// u0 differed from exact active-set answers by up to 1.3e-4 on the disturbed loop; with 1e-12 by
  /// less than 1e-6, for about 0.3 more iterations on average (docs/problem.md).
  double eps_mu = 1e-12;
  /// Acceptable gap, relative as eps_mu; max(eps_mu, eps_mu_acceptable) is used. When the iteration
  /// cannot reach eps_mu (the Newton system no longer factors, the iteration cap or the time limit
  /// is hit, or three iterations after one that met eps_primal, eps_dual and this gap do not
  /// improve on it) but an iterate met them, that iterate is returned Solved.
  /// Near the optimum of long horizons barrier weights pass 1e15 and the last digits of the gap are
  /// out of reach of double precision (N = 240 on the disturbed loop). Default 1e-10.
  double eps_mu_acceptable = 1e-10;
  /// Polish the answer: the rows the last iterate finds active (lambda > s) are held as equalities
  /// and the equality-constrained QP is solved with the same Riccati recursion (one factorisation,
  /// a few solves). The result replaces the iterate only when it passes the test of Solved, with
  /// an exact active set. Tried when a Solved iterate has weakly active rows (slack and multiplier
  /// both above 1e-8, where the iterate's inputs can be off by 20 times that), and on the best
  /// iterate when the iteration stops short near the optimum (NumericalFailure, MaxIterations with
  /// a KKT error within 1e3 of the tolerances; never on TimeLimit). Costs about one iteration.
  /// Default true; used in double arithmetic only (float lacks the digits for the penalty), and
  /// false in single_precision().
  bool polish = true;
  /// Polish during the iteration too, not only at its end: at a warm start's first iterate (the
  /// previous solution's active set, often the new one's; when the previous solve took at most 8
  /// iterations), and, at most twice a solve, once the residuals are within 1e5 times their
  /// tolerances, the gap below 1e2 (relative, as eps_mu; again after a further fall by 100) and
  /// the guess of the clearly active rows (lambda > 10 s) unchanged since the last iterate. A
  /// polished point that passes the test of Solved ends the solve; one that does not costs about
  /// one iteration, and the iteration goes on from where it was. On the disturbed loop at N = 30
  /// the mean iterations fell from 7.6 to 4.2 (plus 1.0 polish) cold (docs/performance.md).
  /// Default true; needs `polish` (double arithmetic only).
  bool early_polish = true;
  /// Fraction of the step to the boundary that is taken (0.9 .. 1); once the residuals meet their
  /// tolerances and only the gap does not, max(step_fraction, 1 - mu) is used. Default 0.995.
  double step_fraction = 0.995;
  /// First regularisation tried, relative to the diagonal scale, when the m x m Schur complement of
  /// theta (which has no cost) or a stage input block fails to factor; it grows x100 until the
  /// factorisation succeeds. Only the step is regularised: residuals are always those of the
  /// unregularised QP, so the converged answer is the QP's. Default 1e-11.
  double regularization = 1e-11;
  /// Starting point: cold (centred point from the references), or the previous solve's primal-dual
  /// solution, shifted by one stage or not, moved into the interior by `warm_start_margin`.
  /// A warm start is used only when the previous solve was Solved in at most 8 iterations (more
  /// means the active set is moving, where it does not pay), and only when the dual residual of
  /// its point over the first 5 stages is at most 0.2 of the cold point's there (not after a jump
  /// of the references). After a PrimalInfeasible solve whose certificate met
  /// eps_infeasible, a warm start first tests that certificate on the new step (one residual
  /// evaluation) and, when it still proves the step infeasible, returns PrimalInfeasible with 0
  /// iterations; otherwise it starts cold. Default Shifted (the MPC loop's: on the disturbed
  /// replays at N = 5, 30 and 240 its median is 0.23-0.38 of the cold start's, p99 and max about
  /// the cold start's; docs/performance.md). Cold for a solver that does not see a loop's steps in
  /// order, or use reset_warm_start() where the sequence breaks.
  WarmStart warm_start = WarmStart::Shifted;
  /// Starting point when no warm start is used. Default Centred (fastest on the quadrotor:
  /// docs/benchmarks.md).
  ColdStart cold_start = ColdStart::Centred;
  /// Slacks and multipliers of a warm start are raised to at least this value. Default 1e-2.
  double warm_start_margin = 1e-2;
  /// Primal infeasibility is declared when the iterate's Farkas certificate proves that every
  /// feasible point would be at least 1/eps_infeasible times larger than the iterate (docs/problem.md).
  /// Default 1e-6.
  double eps_infeasible = 1e-6;

  /// Checks ranges; the message names the field.
  [[nodiscard]] Error validate() const;
  /// The same check without allocating (for the compile-time-sized solver): the message of the
  /// first field out of range, or nullptr when all are valid.
  [[nodiscard]] const char* first_invalid() const noexcept;
  /// Defaults for single-precision arithmetic (float has 7 significant digits): eps_dual and
  /// eps_primal 1e-5, eps_mu 1e-7, regularization 1e-7, eps_infeasible 1e-4; the rest as above.
  /// They solve the quadrotor in float at every horizon of the paper (docs/embedded.md).
  [[nodiscard]] static IpmSettings single_precision();
};

/// Floating-point type of the sparse solver's arithmetic, chosen at setup. Problem, step and
/// solution stay double at the API; only the solver's internal arithmetic changes.
enum class Precision {
  Double,  ///< double (default)
  Single,  ///< float: half the memory, faster on boards with a single-precision FPU; use
           ///< IpmSettings::single_precision() tolerances
};

/// Starting working set of the dense active-set solver.
enum class ActiveSetWarmStart {
  Cold,      ///< empty working set, theta = 0
  Previous,  ///< the previous solve's active rows and theta
  Shifted,   ///< the previous active rows moved one stage ahead (stage i+1's rows become stage i's;
             ///< stage 0's dropped, the terminal rows kept; Previous when stages differ in size)
};

/// Settings of `DenseActiveSetSolver` (Goldfarb-Idnani on the condensed QP).
struct ActiveSetSettings {
  /// Cap on working-set changes (rows added plus rows dropped, soft rows capped or uncapped) per
  /// solve; `solve()` returns MaxIterations when reached. Default 10000, range >= 1. (Soft QPs
  /// far outside their feasible set took up to 2187 on the example systems, and 54 of 240 of the
  /// mass chain's and the quadrotor's ran past the earlier default of 1000: docs/dense.md.)
  int max_iterations = 10000;
  /// Wall-clock budget of one `solve()` in microseconds, including condensing and factoring,
  /// checked after every working-set change; on expiry `solve()` returns TimeLimit with the last
  /// iterate (dual feasible, not yet primal feasible). 0 (default): no limit.
  double time_limit_us = 0;
  /// A row G_i w <= b_i counts as satisfied when G_i w - b_i <= eps_primal (1 + |b_i|). Default 1e-9.
  double eps_primal = 1e-9;
  /// theta has no cost, so the dense Hessian is singular in theta. The solver adds the proximal
  /// term (rho/2)|theta - theta_ref|^2, rho = theta_regularization x the mean diagonal of the
  /// Hessian in c, and repeats with theta_ref = the last theta until rho |theta - theta_ref| (the
  /// only stationarity error left for the unregularised QP) is below eps_dual (1 + |g|). The
  /// answer is the QP's, not a regularised one. Default 1e-6, range (0, 1].
  double theta_regularization = 1e-6;
  /// Stationarity tolerance of those proximal rounds, see theta_regularization. Default 1e-9.
  double eps_dual = 1e-9;
  /// Cap on proximal rounds per solve (each after the first usually costs one re-solve on the same
  /// working set). Default 20, range >= 1.
  int max_theta_rounds = 20;
  /// Starting working set. Default Previous (docs/benchmarks.md compares them).
  ActiveSetWarmStart warm_start = ActiveSetWarmStart::Previous;

  /// Checks ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Which constrained solver `AutoSolver` runs when the unconstrained solution violates a row.
enum class AutoConstrained {
  Calibrate,       ///< time both at setup, then per step pick the faster one for it (default)
  SparseIpm,       ///< always the sparse interior point
  DenseActiveSet,  ///< always the dense active set
};

/// Settings of `AutoSolver` (solver kind "auto", docs/performance.md). The inner solvers take
/// `SolverOptions::ipm` and `SolverOptions::active_set`. All fields take effect at setup.
struct AutoSettings {
  /// Solve the QP without its inequalities first (an LQ Riccati pass on the learned model, its
  /// factorisation reused while L, M, t stay the same) and return it when every row holds: then it
  /// is the QP's optimum. Default true.
  bool unconstrained_first = true;
  /// When the unconstrained solution violates rows: working-set changes (rows added plus rows
  /// dropped) a dual active-set method on the same Riccati factorisation may make before the
  /// constrained solver takes over. Each costs O(N (n^2 + rows n)); the hot start below makes most
  /// steps need none, and a jump of the reference on the quadrotor needs up to about 80. 0 turns
  /// the method off. Default 200, range >= 0.
  int max_riccati_changes = 200;
  /// Rows that method may hold active at once, terminal rows included (sizes its workspace,
  /// (N m + m) x this; capped at N m + m, the most independent rows there can be). Default 256,
  /// range >= 1.
  int max_riccati_working_set = 256;
  /// Start the method from the last solve's working set shifted one stage (the MPC shift); rows
  /// whose multipliers come out negative are dropped first. Default true.
  bool riccati_hot_start = true;
  /// When at least this many rows are violated where the method starts (after the hot start),
  /// all of them join the working set at once, for one backward pass each, and rows are dropped
  /// until every multiplier is >= 0; the method goes on from there. A jump of the reference
  /// violates tens of rows, which one by one would cost a change each. 0 turns it off. Default 8,
  /// range >= 0.
  int riccati_batch_rows = 8;
  /// A row of the Riccati paths' solution counts as satisfied when F z - f <= row_tolerance
  /// (1 + |f|). Default 1e-9, range [0, 1e-3].
  double row_tolerance = 1e-9;
  /// Constrained solver for the other steps. Default Calibrate.
  AutoConstrained constrained = AutoConstrained::Calibrate;
  /// Calibrate: the dense solver is chosen for a step only when its calibrated time for that case
  /// (oracle changed or not) is at most this fraction of the interior point's, because each
  /// working-set change lengthens its tail. Default 0.7, range (0, 10].
  double dense_preference = 0.7;
  /// Calibrate: timed cold solves per solver and case at setup; their median counts. Default 5,
  /// range [1, 100].
  int calibration_solves = 5;
  /// Calibrate: the dense solver is not set up when its variables, N m plus one per soft row
  /// with an L2 weight, exceed this (its memory grows as their square and its factorisation as
  /// their cube). Default 360, range >= 0.
  int max_dense_variables = 360;

  /// Checks ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

}  // namespace lbmpc
