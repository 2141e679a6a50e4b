#pragma once
// Command-line flags shared by the subcommands that run solvers (solve, scenario, bench, tune).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "lbmpc/solver.hpp"

namespace lbmpc::cli {

struct SolverFlags {
  std::string warm_start;  // empty: each solver's default
  int max_iterations = 0;  // 0: each solver's default
  double eps = 0;          // 0: each solver's default
  double time_limit_us = 0;  // 0: none
  std::string precision = "double";  // sparse-ipm arithmetic: double or float
  std::string auto_constrained = "calibrate";  // auto: calibrate, sparse-ipm or dense-active-set
  bool no_unconstrained_first = false;         // auto: skip the unconstrained pass
  bool no_hot_start = false;                   // auto: Riccati active set from an empty working set
};

/// Rejects NaN and +-Inf (CLI11's PositiveNumber and Range let NaN through).
extern const CLI::Validator kFinite;

/// Registers --warm-start, --max-iterations, --eps, --time-limit-us, --precision,
/// --auto-constrained, --no-unconstrained-first and --no-hot-start on `app`.
void add_solver_flags(CLI::App& app, SolverFlags& flags);
/// The options of solver `kind` with the flags applied. Throws InputError.
SolverOptions solver_options(SolverKind kind, const SolverFlags& flags);
/// The solver named `name` (option --solver); throws InputError listing the known names.
SolverKind parse_solver(const std::string& name);
/// "all" or a comma-separated list of solver names; throws InputError naming an unknown one.
std::vector<SolverKind> parse_solver_list(const std::string& list);
/// A comma-separated list of integers >= 1; throws InputError naming `field` and the bad entry.
std::vector<int> parse_positive_list(const std::string& list, const std::string& field);
/// The solver names, comma-separated.
std::string solver_names();
/// Registers --seed, --hold and --disturbance of the disturbed loop (scenario, bench).
void add_disturbed_flags(CLI::App& app, unsigned& seed, int& hold, double& disturbance);

}  // namespace lbmpc::cli
