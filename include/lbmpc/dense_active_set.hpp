#pragma once
/// \file dense_active_set.hpp
/// Dense active-set solver on the condensed QP (the role of qpOASES and LSSOL in the paper): the
/// Goldfarb-Idnani dual method with Givens updates of its factors, warm-started each control step
/// from the previous working set. Per step it condenses (O(N^2 n^2 m) when L or M changed, else
/// O(N n^2 + rows n)), factors the Hessian when it changed (O(N^3 m^3)) and adds or drops one row
/// per iteration (O(N^2 m^2) each).
#include <memory>

#include "lbmpc/solver.hpp"

namespace lbmpc {

namespace detail {
class DenseActiveSetEngine;
}

/// Usage as `SparseIpmSolver`: `setup` once, then every step `update(step)` and `solve()`.
class DenseActiveSetSolver final : public QpSolver {
 public:
  DenseActiveSetSolver();
  ~DenseActiveSetSolver() override;
  DenseActiveSetSolver(DenseActiveSetSolver&&) noexcept;
  DenseActiveSetSolver& operator=(DenseActiveSetSolver&&) noexcept;
  DenseActiveSetSolver(const DenseActiveSetSolver&) = delete;
  DenseActiveSetSolver& operator=(const DenseActiveSetSolver&) = delete;

  /// Validates problem and settings, builds the constant constraint matrix, allocates everything.
  Error setup(const Problem& problem, const ActiveSetSettings& settings = {});
  /// Replaces the settings (all fields take effect at the next solve).
  Error update_settings(const ActiveSetSettings& settings);
  [[nodiscard]] const ActiveSetSettings& settings() const;

  [[nodiscard]] SolverKind kind() const noexcept override { return SolverKind::DenseActiveSet; }
  Error update(const StepData& step) override;
  /// Condenses, factors when the Hessian changed, and runs the active-set method. The reported
  /// solve time includes condensing and factoring.
  SolveStatus solve() noexcept override;
  [[nodiscard]] const Solution& solution() const override;
  [[nodiscard]] const SolveInfo& info() const override;
  void reset_warm_start() noexcept override;
  /// Number of rows in the working set at the end of the last solve.
  [[nodiscard]] int num_active() const;

 private:
  std::unique_ptr<detail::DenseActiveSetEngine> engine_;
};

}  // namespace lbmpc
