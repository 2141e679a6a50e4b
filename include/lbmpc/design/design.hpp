#pragma once
/// \file design.hpp
/// From a design spec to a QP-LBMPC problem (what `lbmpc design` runs): K and the terminal-set gain
/// K_t by dlqr, Qtf by a Riccati equation, the steady-state parameterisation, the terminal set for
/// tracking, and the per-stage constraints, all without MATLAB.
#include <string>

#include "lbmpc/design/guarantee.hpp"
#include "lbmpc/design/lqr.hpp"
#include "lbmpc/design/spec.hpp"
#include "lbmpc/design/steady_state.hpp"
#include "lbmpc/design/terminal_set.hpp"
#include "lbmpc/problem.hpp"

namespace lbmpc::design {

/// What a design computed, for the user to check.
struct DesignReport {
  double K_spectral_radius = 0;      ///< of A + B K
  double K_t_spectral_radius = 0;    ///< of A + B K_t
  double K_residual = 0;             ///< relative DARE residual of K's Riccati solution
  double K_t_residual = 0;           ///< relative DARE residual of K_t's
  double Qtf_residual = 0;           ///< relative DARE residual of Qtf
  double steady_state_residual = 0;  ///< `steady_state_residual` of the parameterisation used
  SteadyState steady;                ///< the parameterisation (its basis is theta's)
  TerminalSetMethod method = TerminalSetMethod::OneStep;  ///< which terminal set
  int terminal_rows = 0;             ///< irredundant rows of the terminal set
  /// The construction's outcome and steps of look-ahead (method Maximal only).
  MaximalSetStatus maximal_status = MaximalSetStatus::Converged;
  int maximal_iterations = 0;        ///< steps of look-ahead of the maximal set (method Maximal only)
  long maximal_lps = 0;              ///< LPs of the maximal set's construction (method Maximal only)
  /// Recursive feasibility of the written problem (guarantee.hpp), checked by LP after the design:
  /// `guarantee.holds` is what the summary prints as "invariant: yes/no".
  GuaranteeCheck guarantee;
  TerminalLaw law;                   ///< the terminal law the set and the check use
  double guarantee_seconds = 0;      ///< wall time of the check (included in `seconds`)
  /// The soft rows written (spec's "soft"): how many, their weights, and when l1 was suggested
  /// the sample that gave it (the guarantee above is the hard rows' and holds all the same).
  int soft_rows = 0;
  double soft_l1 = 0, soft_l2 = 0;
  bool soft_l1_suggested = false;
  SoftWeightSuggestion soft_suggestion;  ///< valid when soft_l1_suggested
  double seconds = 0;                ///< wall time of the design
  /// A few lines for a terminal; ends with a warning line when the guarantee does not hold.
  [[nodiscard]] std::string summary() const;
};

/// The report as a JSON object (what `lbmpc design --report` writes and what the problem file
/// carries under "design"): the figures above, the terminal law, and "invariant": true/false with
/// the worst violation and where.
std::string design_report_to_json(const DesignReport& report);

/// The problem of a spec for horizon N (N <= 0: the spec's horizon).
///
/// With `terminal.set` "maximal" (the default) the problem has the guarantee of guarantee.hpp:
/// the stage constraints are tightened along the tube (Fx[i] = X ⊖ R_{min(i, j-1)+1},
/// Fu[i] = U ⊖ K R_{min(i, j-1)}, R_k = ⊕_{l<k} (A + B K)^l W, so the true state stays in X as
/// well), and the terminal set is P ⊖ (A + B K)^(j-1) W for the maximal disturbance-invariant set
/// P of the terminal law under that disturbance. With "one-step" it is the paper's problem
/// (untightened stages, the one-step set), checked all the same; the report says whether it holds.
///
/// Throws InputError naming the field when the spec is invalid, a Riccati equation has no
/// stabilising solution ("weights.R: ..."), a tightened set is empty, the terminal set is empty,
/// the maximal set does not converge within terminal.max_iterations, or no invariant set exists
/// (the message then gives the largest scaling of W for which one does, found by bisection).
Problem design_problem(const DesignSpec& spec, int N = 0, DesignReport* report = nullptr);

}  // namespace lbmpc::design
