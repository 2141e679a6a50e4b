#pragma once
/// \file terminal_set.hpp
/// Terminal sets for tracking in the augmented space (x, theta) (quadrotor.md). With the
/// terminal-set gain K_t and the steady-state parameterisation, the terminal control law is
/// u = K_t x + (Psi - K_t Lambda) theta + (Psi0 - K_t Lambda0), under which
///   x+ = (A + B K_t) x + B (Psi - K_t Lambda) theta + B (Psi0 - K_t Lambda0) + s + D w,  theta+ = theta,
/// with the disturbance w in the box W and D the disturbance map (identity unless given). Two
/// constructions:
/// - `one_step_tracking_set`: the one-step approximation the paper (and quad_N5.bin) uses; no
///   invariance guarantee;
/// - `maximal_tracking_set`: the maximal admissible disturbance-invariant set, computed
///   incrementally (Gilbert and Tan; Kolmanovsky and Gilbert): the constraints of one more step of
///   look-ahead at a time, each new row tested for redundancy by one LP, stopped when a whole step
///   is redundant.
#include <Eigen/Dense>
#include <string_view>

#include "lbmpc/design/polytope.hpp"
#include "lbmpc/design/steady_state.hpp"

namespace lbmpc::design {

/// Everything the terminal-set constructions need.
struct TrackingSystem {
  Eigen::MatrixXd A;         ///< n x n nominal dynamics
  Eigen::MatrixXd B;         ///< n x m
  Eigen::VectorXd s;         ///< n affine term
  Eigen::MatrixXd K_t;       ///< m x n terminal-set gain (u = K_t x + ...), A + B K_t Schur stable
  SteadyState steady;        ///< steady-state parameterisation (d = theta dimension)
  Polytope X;                ///< state constraints, dimension n
  Polytope U;                ///< input constraints, dimension m
  Eigen::VectorXd w_lower;   ///< n, lower bounds of the disturbance box W (finite)
  Eigen::VectorXd w_upper;   ///< n, upper bounds of W (finite, >= w_lower)
  /// Whether the affine term s enters the terminal-set dynamics (it does in the model). The
  /// original design scripts left it out (x+ = (A + B K_t) x + B (Psi - K_t Lambda) theta +
  /// B (Psi0 - K_t Lambda0)); quad_N5.bin's terminal set is reproduced only with false.
  bool include_s = true;
  /// n x n map D of the disturbance in the terminal dynamics (x+ = ... + D w, w ∈ W); empty means
  /// the identity. A terminal set at stage j of a tube MPC sees (A + B K)^(j-1) W (design.hpp).
  Eigen::MatrixXd disturbance_map;
  /// Shapes, finiteness, lower <= upper; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// The closed-loop map of (x, theta) under the terminal law: z+ = Az z + bz (+ (w, 0)).
struct AugmentedDynamics {
  Eigen::MatrixXd Az;  ///< (n + d) x (n + d)
  Eigen::VectorXd bz;  ///< n + d
};
/// Az = [A + B K_t, B (Psi - K_t Lambda); 0, I], bz = [B (Psi0 - K_t Lambda0) + s; 0] (s only
/// when `include_s`).
AugmentedDynamics augmented_dynamics(const TrackingSystem& sys);

/// The admissible set in (x, theta): x ∈ X, the terminal law's input ∈ U, and the steady state
/// (Lambda0 + Lambda theta, Psi0 + Psi theta) ∈ X x U, each steady-state row tightened by
/// `steady_state_margin` (distance, rows normalised).
Polytope tracking_constraints(const TrackingSystem& sys, double steady_state_margin = 0);

/// The construction of quadrotor.md: `tracking_constraints` (no margin) ∩ {next x ∈ X ⊖ W}, then
/// the whole set ⊖ (W x {0}), then redundant rows removed. For quad_N5.bin's data: 36 rows.
Polytope one_step_tracking_set(const TrackingSystem& sys, const PolytopeSettings& settings = {});

/// Support function of the disturbance set D W in direction a (n entries): max over w ∈ W of
/// a' D w, in closed form for the box.
double disturbance_support(const TrackingSystem& sys, const Eigen::VectorXd& a);

/// The admissible set of `maximal_tracking_set`: its first X.rows() + U.rows() rows are x ∈ X and
/// the terminal law's input ∈ U (unit norm); then the steady-state rows, each tightened by the
/// limit tube ⊕_k (A + B K_t)^k D W along it and by `steady_state_margin` (zero rows dropped).
Polytope robust_tracking_constraints(const TrackingSystem& sys, double steady_state_margin);

/// P ⊖ (D W x {0}) for a polytope P in z = (x, theta): each row's right-hand side lowered by the
/// support of the disturbance along its x part.
Polytope minus_disturbance(const Polytope& P, const TrackingSystem& sys);

/// Settings of the incremental construction.
struct MaximalSetSettings {
  /// Cap on the steps of look-ahead (each adds the constraints of one more step), >= 1.
  int max_iterations = 500;
  /// Distance by which the steady-state rows are tightened beyond what the disturbance needs
  /// (units of x and u, rows normalised), >= 0. The steady-state rows are first tightened by the
  /// limit tube ⊕_k (A + B K_t)^k D W (where a trajectory that stays forever ends up), then by this
  /// margin. With 0 the construction need not terminate: theta is an integrator, and only a
  /// strictly tightened set of steady states makes the maximal set finitely determined (Gilbert
  /// and Tan). Default 1e-3.
  double steady_state_margin = 1e-3;
  PolytopeSettings polytope;         ///< LP tolerances (redundancy and the convergence test)
  /// When true, `set` is P ⊖ (D W x {0}), the terminal set of a tube design, instead of the
  /// maximal set P itself; default false. One redundancy removal serves both: a row redundant in
  /// P stays redundant in the difference (the difference of an intersection is the intersection
  /// of the differences), so the final pass runs on the lowered rows only. The difference of a
  /// converged set is never empty: it holds Az P + bz.
  bool minus_disturbance = false;
  /// Checks the ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Outcome of the construction.
enum class MaximalSetStatus {
  Converged,     ///< every row of one more step was redundant: the set is disturbance invariant
  NotConverged,  ///< `max_iterations` reached; `set` holds the rows so far (not invariant)
  Empty,         ///< an iterate became empty: no admissible invariant set under these data
  LpFailed,      ///< an LP could not be solved; `set` is the last good iterate
};
/// Lower-case name ("converged", "not_converged", "empty", "lp_failed").
std::string_view to_string(MaximalSetStatus status);

/// The maximal set, or the last iterate.
struct MaximalSetResult {
  MaximalSetStatus status = MaximalSetStatus::LpFailed;  ///< outcome
  Polytope set;               ///< in (x, theta), irredundant, rows of unit norm
  int iterations = 0;         ///< steps of look-ahead done
  /// Rows kept after each step (rows[0]: the constraints of step 0), before the final removal
  /// of rows that later steps made redundant.
  std::vector<int> rows;
  long lps = 0;               ///< linear programs solved (redundancy tests and the final pass)
};
/// The maximal admissible disturbance-invariant set for tracking: every z = (x, theta) whose
/// trajectories under the terminal law satisfy x ∈ X and u ∈ U at every step for every sequence
/// of disturbances D w, w ∈ W, with the steady state of theta inside (X x U) tightened by the
/// limit tube and `steady_state_margin`. Built step by step: the rows of step k are
/// C Az^k z <= d - C sum_{l<k} Az^l bz - sum_{l<k} h_{DW}((C Az^l)_x), each kept only when an LP
/// over the rows kept so far says it is not redundant; a step whose rows are all redundant ends
/// it (then every later step is redundant too). Throws InputError on invalid data.
MaximalSetResult maximal_tracking_set(const TrackingSystem& sys, const MaximalSetSettings& settings = {});

}  // namespace lbmpc::design
