#pragma once
/// \file guarantee.hpp
/// What a QP-LBMPC problem guarantees: sufficient conditions, checked by LP, under which every QP
/// of the closed loop stays feasible when the plant is x+ = A x + B u + s + w with w in the box W,
/// whatever the learned model (it only enters the cost).
///
/// The argument is the standard tube one. Take the solution at step k (inputs u_i = K xb_i + c_i,
/// nominal states xb_i, theta) and the new state x' = xb_1 + w. The candidate at k + 1 keeps the
/// old inputs corrected by K along the error e_i = (A + B K)^i w up to stage j - 1, where the
/// terminal set T binds; from there it applies the terminal law u = K_t x + G theta + g. It is
/// feasible when, with E_l = (A + B K)^l W and Az, bz the terminal law's map of z = (x, theta):
///  - terminal invariance: Az (T ⊕ (E_{j-1} x {0})) + bz ⊆ T;
///  - nominal invariance: Az T + bz ⊆ T (the stages after j follow the law inside T);
///  - terminal inputs: the law maps T ⊕ E_{j-1} into Fu[j-1] and T into Fu[i], i >= j;
///  - terminal states: T lies in Fx[i] for i >= j - 1;
///  - state tube: Fx[i] ⊇ Fx[i+1] ⊕ E_{i+1} for i < j - 1 (each stage tightened enough);
///  - input tube: Fu[i] ⊇ Fu[i+1] ⊕ K E_i for i < j - 1.
/// Each is one LP per row. They hold for the sets `design_problem` builds with "maximal"; the
/// paper's one-step set usually fails the first.
#include <Eigen/Dense>
#include <string>
#include <string_view>

#include "lbmpc/design/polytope.hpp"
#include "lbmpc/problem.hpp"

namespace lbmpc::design {

/// The terminal control law u = K_t x + G theta + g (G = Psi - K_t Lambda, g = Psi0 - K_t Lambda0).
struct TerminalLaw {
  Eigen::MatrixXd K_t;  ///< m x n
  Eigen::MatrixXd G;    ///< m x m (theta has m entries)
  Eigen::VectorXd g;    ///< m
};

/// Which of the conditions (see the file comment).
enum class GuaranteeCondition {
  None,                ///< every condition holds
  EmptyTerminalSet,    ///< T has no point: no QP of the loop is feasible
  TerminalInvariance,  ///< Az (T ⊕ E_{j-1}) + bz ⊆ T
  NominalInvariance,   ///< Az T + bz ⊆ T
  TerminalInputs,      ///< the law's inputs on T (⊕ E_{j-1} at stage j - 1) satisfy Fu
  TerminalStates,      ///< T within Fx[i], i >= j - 1
  StateTube,           ///< Fx[i] ⊇ Fx[i+1] ⊕ E_{i+1}, i < j - 1
  InputTube,           ///< Fu[i] ⊇ Fu[i+1] ⊕ K E_i, i < j - 1
};
/// Lower-case name with underscores ("terminal_invariance", ...; "none").
std::string_view to_string(GuaranteeCondition condition);

/// Outcome of `check_guarantee`.
struct GuaranteeCheck {
  /// Every condition holds within the tolerance: the loop stays feasible under any w ∈ W and
  /// any learned model (what `lbmpc design` prints as "invariant: yes").
  bool holds = false;
  /// Largest violation over all rows and conditions, a distance (rows scaled to unit norm);
  /// <= tolerance when `holds`, +inf when an LP was unbounded.
  double worst_violation = 0;
  GuaranteeCondition worst_condition = GuaranteeCondition::None;  ///< where the worst violation is
  std::string worst_row;  ///< which row, e.g. "terminal row 12" or "Fx[3] row 0"
  long lps = 0;           ///< linear programs solved
};

/// Checks the conditions of the file comment on `problem` (its A, B, s, K, stages, terminal set
/// and j) for the terminal law and the disturbance box [w_lower, w_upper] (n entries each,
/// finite). `settings.tolerance` is the violation allowed (default 1e-9 there; the design uses
/// 1e-7). Throws InputError naming the field on a size mismatch or non-finite data.
GuaranteeCheck check_guarantee(const Problem& problem, const TerminalLaw& law, const Eigen::VectorXd& w_lower,
                               const Eigen::VectorXd& w_upper, const PolytopeSettings& settings = {});

}  // namespace lbmpc::design
