#pragma once
/// \file status.hpp
/// Outcome of a solve and the information that goes with it.
#include <optional>
#include <string_view>

namespace lbmpc {

/// Outcome of `solve()`; distinct from misuse errors (`Error`).
enum class SolveStatus {
  NotRun,            ///< no solve yet since setup/update
  Solved,            ///< all residuals below the tolerances
  MaxIterations,     ///< iteration cap reached; the solution is the last iterate
  PrimalInfeasible,  ///< proven: no (c, theta) satisfies the constraints (a Farkas certificate for
                     ///< the interior point, an unreachable violated row for the active set).
                     ///< There is no "dual infeasible" status: validated weights (Qt, Qtf, R SPD)
                     ///< make the cost bounded below, so the QP can never be unbounded.
  TimeLimit,         ///< the wall-clock budget (settings `time_limit_us`) ran out; the best iterate
                     ///< is returned with its residuals
  NumericalFailure,  ///< a factorisation failed or the iterates became non-finite
};

/// "solved", "max_iterations", "primal_infeasible", "time_limit", "numerical_failure",
/// "not_run".
std::string_view to_string(SolveStatus status);
/// Inverse of `to_string`; empty for an unknown name.
std::optional<SolveStatus> solve_status_from_string(std::string_view name);

/// Figures of the last solve.
struct SolveInfo {
  SolveStatus status = SolveStatus::NotRun;  ///< outcome
  int iterations = 0;                        ///< interior-point iterations taken
  double primal_residual = 0;                ///< max-norm of the equality and inequality residuals
  double dual_residual = 0;                  ///< max-norm of the stationarity residual
  double complementarity = 0;                ///< mean s'lambda over the inequality rows
  double objective = 0;                      ///< cost of lbmpc-qp.md including its constant terms
  double solve_time_us = 0;                  ///< wall-clock time of solve(), microseconds
  bool polished = false;  ///< the interior point's answer was polished (IpmSettings::polish): exact active set
  int polish_attempts = 0;  ///< polishes the interior point tried (IpmSettings::early_polish), each about one iteration's cost
  /// Largest slack of a soft row in the returned solution (its violation of the softened row, in
  /// the row's units; Solution::slack has them all). 0 for a problem without soft rows.
  double max_slack = 0;
  /// Some soft row's slack exceeds softened_tolerance (1 + |f_r|) (1e-6 in double): the answer violates a softened
  /// state or terminal row, because the hard problem has no solution or its multiplier there is
  /// above the row's L1 weight. False for a problem without soft rows.
  bool softened = false;
};

/// Relative slack above which a soft row counts as violated (SolveInfo::softened), in double:
/// well above every solver's feasibility tolerance, so an exact soft answer to a feasible hard
/// problem is never reported as softened.
inline constexpr double kSoftenedTolerance = 1e-6;
/// The same for a solver computing in `T`: kSoftenedTolerance in double, 1e-4 in float (whose
/// feasibility tolerance is 1e-5, IpmSettings::single_precision()).
template <class T>
constexpr T softened_tolerance() noexcept {
  return sizeof(T) < sizeof(double) ? T(1e-4) : T(kSoftenedTolerance);
}

}  // namespace lbmpc
