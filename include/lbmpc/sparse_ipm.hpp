#pragma once
/// \file sparse_ipm.hpp
/// Sparse primal-dual interior-point solver (Mehrotra predictor-corrector) whose iterations cost
/// O(N n^3): a Riccati recursion over the stacked state (learned xt, nominal xb), with theta
/// eliminated by a Schur complement at the terminal stage j.
#include <memory>

#include "lbmpc/error.hpp"
#include "lbmpc/problem.hpp"
#include "lbmpc/settings.hpp"
#include "lbmpc/solution.hpp"
#include "lbmpc/solver.hpp"
#include "lbmpc/status.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc {

namespace detail {
class IpmEngineBase;
}

/// Usage: `setup(problem)` once (allocates everything), then every control step `update(step)`
/// and `solve()`; neither allocates. Read `solution()` and `info()` after each solve.
class SparseIpmSolver final : public QpSolver {
 public:
  SparseIpmSolver();
  ~SparseIpmSolver() override;
  SparseIpmSolver(SparseIpmSolver&&) noexcept;
  SparseIpmSolver& operator=(SparseIpmSolver&&) noexcept;
  SparseIpmSolver(const SparseIpmSolver&) = delete;
  SparseIpmSolver& operator=(const SparseIpmSolver&) = delete;

  /// Validates the problem and settings and allocates all workspace. Discards any warm start.
  /// `precision` chooses the arithmetic inside the solver (problem, step and solution stay
  /// double); with Precision::Single pass IpmSettings::single_precision() or similar tolerances.
  Error setup(const Problem& problem, const IpmSettings& settings = {}, Precision precision = Precision::Double);
  /// Validates and copies the per-step data (oracle, x_hat, references). Allocates nothing.
  Error update(const StepData& step) override;
  /// Replaces the settings (all fields take effect at the next solve).
  Error update_settings(const IpmSettings& settings);
  /// Solves the QP of the last update. Never throws, never allocates.
  SolveStatus solve() noexcept override;

  /// Solution of the last solve (the last iterate unless the status is Solved).
  [[nodiscard]] const Solution& solution() const override;
  /// Status, iterations, residuals, objective and time of the last solve.
  [[nodiscard]] const SolveInfo& info() const override;
  /// Settings in force.
  [[nodiscard]] const IpmSettings& settings() const;
  /// Arithmetic chosen at setup.
  [[nodiscard]] Precision precision() const noexcept { return precision_; }
  /// Forget the previous solution: the next solve starts cold even with `warm_start` set.
  void reset_warm_start() noexcept override;
  [[nodiscard]] SolverKind kind() const noexcept override { return SolverKind::SparseIpm; }

 private:
  std::unique_ptr<detail::IpmEngineBase> engine_;
  Dimensions dims_;
  Precision precision_ = Precision::Double;
};

}  // namespace lbmpc
