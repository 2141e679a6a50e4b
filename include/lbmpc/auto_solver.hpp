#pragma once
/// \file auto_solver.hpp
/// The automatic solver (kind "auto", docs/performance.md): each step it first solves the QP
/// without its inequalities, an LQ Riccati pass on the learned model whose factorisation is kept
/// while the oracle stays the same, and returns that solution when every row holds (then it is the
/// QP's optimum, with all multipliers zero). When rows are violated, a dual active-set method on
/// the same factorisation adds them (a few changes for a saturated input). If it needs too many
/// changes, or the terminal rows would bind, it runs a constrained solver: the sparse interior
/// point or the dense active set, whichever a calibration found faster for the case at hand
/// (oracle changed since the last step or not). The interior point's warm start (IpmSettings::
/// warm_start, Shifted by default) is used only on a hand-over that follows a hand-over: when
/// another path answers a step, its last solution is older than the step the shift assumes.
#include <memory>
#include <string_view>

#include "lbmpc/dense_active_set.hpp"
#include "lbmpc/riccati_outcome.hpp"
#include "lbmpc/settings.hpp"
#include "lbmpc/solver.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace lbmpc {

namespace detail {
class LqActiveSetBase;
}

/// Which path produced the last solution of an AutoSolver.
enum class AutoPath {
  None,            ///< no solve yet
  Unconstrained,   ///< the unconstrained LQ solution satisfied every row
  RiccatiActiveSet,  ///< the dual active set on the Riccati factorisation (info().iterations changes)
  SparseIpm,       ///< the sparse interior point
  DenseActiveSet,  ///< the dense active set
};

/// "none", "unconstrained", "riccati-active-set", "sparse-ipm", "dense-active-set".
std::string_view to_string(AutoPath path);
/// True for the paths that handed the step to a constrained solver.
constexpr bool is_hand_over(AutoPath path) noexcept {
  return path == AutoPath::SparseIpm || path == AutoPath::DenseActiveSet;
}

/// What the Riccati active set did in the last solve (all zero when it did not run).
struct RiccatiStats {
  int changes = 0;               ///< working-set changes of the dual method (adds plus drops)
  int drops = 0;                 ///< rows dropped again (multiplier reached zero), the hot start's included
  int hot_start_rows = 0;        ///< rows of the shifted previous working set the solve started from
  int batch_rows = 0;            ///< rows that joined at once in the batch start and stayed (0: none)
  int active_rows = 0;           ///< rows in the working set at the end (Solved only)
  int active_terminal_rows = 0;  ///< of those, terminal rows: theta was in the working set
  int theta_rounds = 0;          ///< proximal rounds for theta (0 when no terminal row bound)
  int capped_rows = 0;           ///< soft rows at their L1 weight at the end (violated; Solved only)
};

/// Median times of the calibration solves at setup, microseconds (0 when not measured).
struct AutoCalibration {
  double sparse_ipm_us = 0;         ///< cold interior-point solve
  double dense_refactor_us = 0;     ///< dense solve after L or M changed (condense and factor)
  double dense_cached_us = 0;       ///< dense solve with its condensed matrices and factor kept
  bool dense_available = false;     ///< the dense solver is set up and solved its calibration QPs
  bool dense_when_oracle_changes = false;  ///< the choice for steps whose L or M changed
  bool dense_when_oracle_constant = false; ///< the choice for steps whose L and M did not change
};

/// Usage as the other solvers: `setup` once, then every step `update(step)` and `solve()`.
class AutoSolver final : public QpSolver {
 public:
  AutoSolver();
  ~AutoSolver() override;
  AutoSolver(AutoSolver&&) noexcept;
  AutoSolver& operator=(AutoSolver&&) noexcept;
  AutoSolver(const AutoSolver&) = delete;
  AutoSolver& operator=(const AutoSolver&) = delete;

  /// Validates problem and settings, sets up the inner solvers and allocates everything. With
  /// AutoConstrained::Calibrate it times the constrained solvers (settings.calibration_solves cold
  /// solves each) on `calibration_step`, a typical step of the application; without one, on the
  /// first step passed to update() (that update then takes the calibration's time; solve() does
  /// not). A calibration whose solves fail (e.g. an infeasible step) is retried on the next two
  /// steps, then only the interior point is used.
  Error setup(const Problem& problem, const SolverOptions& options, const StepData* calibration_step = nullptr);

  /// Replaces the inner solvers' settings (they take effect at the next solve); the AutoSettings
  /// stay those of setup.
  Error update_settings(const IpmSettings& ipm, const ActiveSetSettings& active_set);

  [[nodiscard]] SolverKind kind() const noexcept override { return SolverKind::Auto; }
  /// Validates and copies the step (the constrained solver gets it in solve(), only when it runs).
  /// Allocates nothing.
  Error update(const StepData& step) override;
  /// The Riccati paths, then if needed the constrained solver. The reported time covers all; a
  /// time_limit_us of the inner solver's settings bounds the whole solve (the Riccati paths are
  /// bounded by max_riccati_changes, the constrained solver gets what is left).
  SolveStatus solve() noexcept override;
  [[nodiscard]] const Solution& solution() const override;
  [[nodiscard]] const SolveInfo& info() const override;
  void reset_warm_start() noexcept override;

  /// Which path produced the last solution.
  [[nodiscard]] AutoPath last_path() const noexcept { return last_path_; }
  /// Rows the Riccati active set dropped again in the last solve (of its info().iterations changes).
  [[nodiscard]] int riccati_drops() const noexcept;
  /// What the Riccati active set did in the last solve.
  [[nodiscard]] RiccatiStats riccati_stats() const noexcept;
  /// What the Riccati paths found in the last solve.
  [[nodiscard]] RiccatiOutcome riccati_outcome() const noexcept { return riccati_outcome_; }
  /// What the calibration measured and chose (all zero until it ran).
  [[nodiscard]] const AutoCalibration& calibration() const noexcept { return calibration_; }
  /// Solves answered by the Riccati paths (unconstrained or active set) / by a constrained solver
  /// since setup.
  [[nodiscard]] long unconstrained_solves() const noexcept { return unconstrained_solves_; }
  [[nodiscard]] long constrained_solves() const noexcept { return constrained_solves_; }
  /// Riccati factorisations of the unconstrained path since setup (it refactors only when L, M
  /// or t change).
  [[nodiscard]] long unconstrained_factorizations() const noexcept;

 private:
  void calibrate() noexcept;

  AutoSettings settings_;
  Dimensions dims_;
  std::unique_ptr<detail::LqActiveSetBase> path_;
  SparseIpmSolver ipm_;
  std::unique_ptr<DenseActiveSetSolver> dense_;
  AutoCalibration calibration_;
  StepData step_;
  bool set_up_ = false, have_step_ = false, have_theta_ = false, oracle_changed_ = true;
  Solution solution_;
  SolveInfo info_;
  AutoPath last_path_ = AutoPath::None;
  RiccatiOutcome riccati_outcome_ = RiccatiOutcome::NotRun;
  long unconstrained_solves_ = 0, constrained_solves_ = 0;
  bool calibrated_ = true;
  double ipm_limit_us_ = 0, active_set_limit_us_ = 0;  // the users' budgets, for the whole solve
  int calibration_attempts_ = 0;
};

}  // namespace lbmpc
