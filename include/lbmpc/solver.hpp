#pragma once
/// \file solver.hpp
/// One interface for every QP-LBMPC solver, so the closed loop, the benchmarks and the CLI can use
/// any of them: `make_solver(problem, options)`, then every step `update(step)` and `solve()`.
#include <memory>
#include <optional>
#include <string_view>

#include "lbmpc/error.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/settings.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/status.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc {

/// The solvers of the toolkit.
enum class SolverKind {
  SparseIpm,       ///< "sparse-ipm": Riccati-based Mehrotra interior point, O(N) per iteration
  DenseActiveSet,  ///< "dense-active-set": Goldfarb-Idnani on the condensed QP, warm-started
  Auto,            ///< "auto": unconstrained Riccati pass first, then the calibrated faster of the two
};

/// "sparse-ipm", "dense-active-set", "auto".
std::string_view to_string(SolverKind kind);
/// Inverse of `to_string`; empty for an unknown name.
std::optional<SolverKind> solver_kind_from_string(std::string_view name);
/// Every solver kind, in the order above.
inline constexpr SolverKind kAllSolverKinds[] = {SolverKind::SparseIpm, SolverKind::DenseActiveSet,
                                              SolverKind::Auto};

/// What a solver does each control step. `update` and `solve` never allocate.
class QpSolver {
 public:
  virtual ~QpSolver() = default;
  /// Which solver this is.
  [[nodiscard]] virtual SolverKind kind() const noexcept = 0;
  /// Validates and copies the per-step data. Allocates nothing.
  virtual Error update(const StepData& step) = 0;
  /// Solves the QP of the last update. Never throws, never allocates.
  virtual SolveStatus solve() noexcept = 0;
  /// Solution of the last solve (the last iterate unless the status is Solved).
  [[nodiscard]] virtual const Solution& solution() const = 0;
  /// Status, iterations, residuals, objective and time of the last solve.
  [[nodiscard]] virtual const SolveInfo& info() const = 0;
  /// Forget the previous solution: the next solve starts cold.
  virtual void reset_warm_start() noexcept = 0;
};

/// Settings of every solver; `make_solver` uses the ones of the chosen kind.
struct SolverOptions {
  /// Which solver; default Auto, the fastest (it proves its answer or hands the step to the
  /// interior point or the dense active set).
  SolverKind kind = SolverKind::Auto;
  IpmSettings ipm;                          ///< used by SparseIpm
  /// Arithmetic of SparseIpm (Single: pair it with IpmSettings::single_precision()). Default Double.
  Precision ipm_precision = Precision::Double;
  ActiveSetSettings active_set;             ///< used by DenseActiveSet
  /// Used by Auto, which also passes `ipm`, `ipm_precision` and `active_set` to its inner solvers.
  AutoSettings automatic;
};

/// Validates and sets up a solver of `options.kind` into `solver` (allocates everything).
Error make_solver(const Problem& problem, const SolverOptions& options, std::unique_ptr<QpSolver>& solver);

}  // namespace lbmpc
