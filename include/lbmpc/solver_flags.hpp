#pragma once
/// \file solver_flags.hpp
/// Solver settings by name, as the CLI's flags and the MATLAB/Octave options give them
/// (docs/cli.md, docs/matlab.md): one mapping onto `SolverOptions` for both.
#include <string>

#include "lbmpc/solver.hpp"

namespace lbmpc {

/// The common solver settings in the CLI's terms. Defaults leave each solver's own settings.
struct SolverFlags {
  /// "cold", "shifted" or "previous" for both sparse-ipm and dense-active-set; empty (default):
  /// each solver's own (sparse-ipm shifted, dense-active-set previous).
  std::string warm_start;
  /// Iteration cap of both solvers; 0 (default): each solver's.
  int max_iterations = 0;
  /// eps_primal = eps_dual (= eps_mu for sparse-ipm) of both solvers; 0 (default): each solver's.
  double eps = 0;
  /// Wall-clock budget per solve in microseconds, both solvers; 0 (default): none.
  double time_limit_us = 0;
  /// Arithmetic of sparse-ipm: "double" (default) or "float" (with IpmSettings::single_precision()
  /// tolerances, before max_iterations and eps above apply).
  std::string precision = "double";
  /// auto's solver for steps with active rows: "calibrate" (default), "sparse-ipm" or
  /// "dense-active-set".
  std::string auto_constrained = "calibrate";
  /// auto: skip the unconstrained Riccati pass; default false.
  bool no_unconstrained_first = false;
  /// auto: start the Riccati active set from an empty working set every step; default false.
  bool no_hot_start = false;
  /// auto: no batch start of the Riccati active set (AutoSettings::riccati_batch_rows 0); default false.
  bool no_batch_start = false;
};

/// The options of solver `kind` with the flags applied, validated. Throws InputError naming the
/// flag (`warm_start: expected cold, shifted or previous, got 'x'`) or the settings field.
SolverOptions solver_options(SolverKind kind, const SolverFlags& flags);

}  // namespace lbmpc
