#pragma once
/// \file terminal_set.hpp
/// Terminal sets for tracking in the augmented space (x, theta) (quadrotor.md). With the
/// terminal-set gain K_t and the steady-state parameterisation, the terminal control law is
/// u = K_t x + (Psi - K_t Lambda) theta + (Psi0 - K_t Lambda0), under which
///   x+ = (A + B K_t) x + B (Psi - K_t Lambda) theta + B (Psi0 - K_t Lambda0) + s + w,  theta+ = theta,
/// with the disturbance w in the box W. Two constructions:
/// - `one_step_tracking_set`: the one-step approximation the paper (and quad_N5.bin) uses;
/// - `maximal_tracking_set`: the maximal admissible disturbance-invariant set by the standard
///   fixed-point iteration O_{k+1} = O_k ∩ pre(O_k ⊖ (W x {0})), with a convergence flag.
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

/// Settings of the fixed-point iteration.
struct MaximalSetSettings {
  int max_iterations = 100;          ///< cap on the iterations (each adds one step of look-ahead), >= 1
  /// Distance by which the steady-state rows are tightened (units of x and u, rows normalised),
  /// >= 0. With 0 the iteration need not terminate: theta is an integrator, and only a strictly
  /// tightened set of steady states makes the maximal set finitely determined (Gilbert and Tan).
  double steady_state_margin = 1e-3;
  PolytopeSettings polytope;         ///< LP tolerances (redundancy and the convergence test)
  /// Checks the ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Outcome of the fixed-point iteration.
enum class MaximalSetStatus {
  Converged,     ///< O_{k+1} = O_k: the set is disturbance invariant
  NotConverged,  ///< `max_iterations` reached; `set` is the last iterate (not invariant)
  Empty,         ///< an iterate became empty: no admissible invariant set under these data
  LpFailed,      ///< an LP could not be solved; `set` is the last good iterate
};
/// Lower-case name ("converged", "not_converged", "empty", "lp_failed").
std::string_view to_string(MaximalSetStatus status);

/// The maximal set, or the last iterate.
struct MaximalSetResult {
  MaximalSetStatus status = MaximalSetStatus::LpFailed;  ///< outcome
  Polytope set;               ///< in (x, theta), irredundant, rows of unit norm
  int iterations = 0;         ///< iterations done
  std::vector<int> rows;      ///< irredundant rows after each iteration (rows[0]: the constraints)
};
/// The maximal admissible disturbance-invariant set for tracking:
/// O_0 = tracking_constraints(sys, margin), O_{k+1} = O_k ∩ {z : Az z + bz ∈ O_k ⊖ (W x {0})},
/// stopped when every new row is redundant in O_k. Throws InputError on invalid data.
MaximalSetResult maximal_tracking_set(const TrackingSystem& sys, const MaximalSetSettings& settings = {});

}  // namespace lbmpc::design
