#pragma once
/// \file riccati_outcome.hpp
/// What the Riccati paths of the automatic solvers (`AutoSolver`, `embedded::FixedAutoSolver`)
/// found in a solve: why the constrained solver ran, if it did.
namespace lbmpc {

/// What the Riccati paths of the last solve found (why the constrained solver ran, if it did).
enum class RiccatiOutcome {
  NotRun,            ///< no solve yet, or the paths are off (AutoSettings::unconstrained_first)
  Solved,            ///< the unconstrained or active-set solution is the QP's optimum
  ActiveSetOff,      ///< rows were violated and max_riccati_changes is 0
  TooManyChanges,    ///< the active set reached max_riccati_changes
  WorkingSetFull,    ///< more rows active at once than max_riccati_working_set (or the fixed
                     ///< solver's MaxWorkingSet)
  Infeasible,        ///< a violated row that no step of the method can fix (the constrained
                     ///< solver then decides whether the QP is infeasible)
  NoTheta,           ///< terminal rows bind and the proximal rounds for theta did not make it
                     ///< stationary within their cap
  NotFinite,         ///< a non-finite number, or nearly dependent working rows
  TimeLimit,         ///< the solve's time_limit_us ran out in the active set (the constrained
                     ///< solver then returns its first iterate with TimeLimit)
};

}  // namespace lbmpc
