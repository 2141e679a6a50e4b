#pragma once
/// \file spec.hpp
/// The design spec (docs/design.md): model, weights, constraint sets, disturbance box and the
/// terminal-set choice, from which `design_problem` (design.hpp) makes a QP-LBMPC problem.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <string_view>

#include "lbmpc/design/polytope.hpp"
#include "lbmpc/design/soft_weights.hpp"
#include "lbmpc/design/terminal_set.hpp"
#include "lbmpc/error.hpp"

namespace lbmpc::design {

/// Which terminal set the design builds.
enum class TerminalSetMethod {
  OneStep,  ///< the one-step approximation of quadrotor.md (what quad_N5.bin holds); no guarantee
  Maximal,  ///< the maximal admissible disturbance-invariant set (incremental construction)
};
/// "one-step" / "maximal".
std::string_view to_string(TerminalSetMethod method);
/// Parses "one-step" / "maximal".
std::optional<TerminalSetMethod> terminal_set_method_from_string(std::string_view name);

/// How the terminal weight Qtf is computed.
enum class TerminalWeight {
  /// P of the DARE for (A, B, Q, R_scale R): the LQR cost-to-go of the nominal model.
  Dare,
  /// P of the DARE for (A + B K, B, Q, R_scale R), what the original design scripts (and
  /// quad_N5.bin) use.
  ClosedLoopDare,
};
/// "dare" / "closed-loop-dare".
std::string_view to_string(TerminalWeight weight);
/// Parses "dare" / "closed-loop-dare".
std::optional<TerminalWeight> terminal_weight_from_string(std::string_view name);

/// Soft rows of the designed problem (the spec's "soft", docs/design.md): which rows, and their
/// weights. Every row softened gets the same weights.
struct SoftDesign {
  bool state = true;     ///< soft.state: soften every stage state row (default true)
  bool terminal = true;  ///< soft.terminal: soften every terminal row on the state (default true)
  /// soft.l1: the L1 weight; empty ("auto", the default): suggest_soft_weight's on the designed
  /// problem, with `sampling`
  std::optional<double> l1;
  double l2 = 0;         ///< soft.l2: the L2 weight, >= 0 (default 0: the exact penalty alone)
  SoftWeightSettings sampling;  ///< soft.samples, soft.margin, soft.seed
};

/// Everything a design needs. Field names follow the JSON keys (docs/design.md).
struct DesignSpec {
  Eigen::MatrixXd A;        ///< model.A, n x n
  Eigen::MatrixXd B;        ///< model.B, n x m
  Eigen::VectorXd s;        ///< model.s, n (default zero)
  Eigen::MatrixXd C;        ///< model.C, p x n outputs of the steady-state parameterisation (default I)
  Eigen::MatrixXd Q;        ///< weights.Q, n x n SPD: the LQR state weight (and Qt unless given)
  Eigen::MatrixXd R;        ///< weights.R, m x m SPD, before scaling
  double R_scale = 1;       ///< weights.R_scale: K = dlqr(A, B, Q, R_scale R); the stage weight is R_scale R
  double terminal_gain_R_scale = 1;  ///< weights.terminal_gain_R_scale: K_t = dlqr(A, B, Q, this * R)
  Eigen::MatrixXd Qt;       ///< weights.Qt, n x n SPD stage weight of the learned state (empty: Q)
  TerminalWeight terminal_weight = TerminalWeight::Dare;  ///< weights.terminal_weight
  Polytope X;               ///< constraints.state, dimension n (rows become every Fx[i])
  Polytope U;               ///< constraints.input, dimension m (rows become every Fu[i])
  Eigen::VectorXd w_lower;  ///< constraints.disturbance.lower, n (finite)
  Eigen::VectorXd w_upper;  ///< constraints.disturbance.upper, n (finite, >= lower)
  int horizon = 5;          ///< horizon, N >= 1 (the CLI's --N overrides it)
  int terminal_stage = 1;   ///< terminal.stage j, 1 <= j <= N
  /// terminal.set: "maximal" (default; the set and tightened stages with the guarantee of
  /// guarantee.hpp) or "one-step" (the paper's approximation, written with a warning unless it
  /// happens to pass the check).
  TerminalSetMethod terminal_set = TerminalSetMethod::Maximal;
  MaximalSetSettings maximal;  ///< terminal.max_iterations, terminal.steady_state_margin
  /// terminal.include_s (default true): s in the terminal-set dynamics; false reproduces the
  /// original scripts (and quad_N5.bin), which left it out (`TrackingSystem::include_s`).
  bool terminal_include_s = true;
  /// terminal.theta_basis: optional [Lambda; Psi] ((n + m) x d) to use instead of the canonical
  /// null-space basis (it must span the same null space); empty when not given.
  Eigen::MatrixXd theta_basis;
  /// soft: soft state and terminal rows in the problem (absent: every row hard).
  std::optional<SoftDesign> soft;
  /// Shapes, finiteness, SPD weights, positive scales, lower <= upper, 1 <= j <= horizon,
  /// stabilisable (A, B). The message names the field by its JSON path (e.g. "weights.Q").
  [[nodiscard]] Error validate() const;
};

/// Parses a spec from JSON text (`"format": "lbmpc-design", "version": 1`) and validates it.
/// Throws InputError with one line naming the field ("weights.R: not positive definite").
DesignSpec design_spec_from_json(const std::string& text);
/// Reads a spec file (the path is added to error messages).
DesignSpec read_design_spec_file(const std::string& path);

}  // namespace lbmpc::design
