#pragma once
/// \file design.hpp
/// From a design spec to a QP-LBMPC problem (what `lbmpc design` runs): K and the terminal-set gain
/// K_t by dlqr, Qtf by a Riccati equation, the steady-state parameterisation, the terminal set for
/// tracking, and the per-stage constraints, all without MATLAB.
#include <string>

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
  /// The fixed-point iteration's outcome and iterations (method Maximal only).
  MaximalSetStatus maximal_status = MaximalSetStatus::Converged;
  int maximal_iterations = 0;        ///< iterations of the fixed point (method Maximal only)
  double seconds = 0;                ///< wall time of the design
  /// A few lines for a terminal.
  [[nodiscard]] std::string summary() const;
};

/// The problem of a spec for horizon N (N <= 0: the spec's horizon). Throws InputError naming the
/// field when the spec is invalid, a Riccati equation has no stabilising solution ("weights.R: ..."),
/// the terminal set is empty, or the maximal set does not converge within terminal.max_iterations
/// (the message says so and how many rows the last iterate had).
Problem design_problem(const DesignSpec& spec, int N = 0, DesignReport* report = nullptr);

}  // namespace lbmpc::design
