#pragma once
/// \file safe_controller.hpp
/// A controller that always has a safe input, whatever the solver does. A solved answer is applied,
/// also one that violates soft rows (docs/problem.md, "Soft constraints": reported as
/// ControlSource::Softened). LBMPC's robust recursive feasibility makes the previous plan, shifted
/// by one stage, feasible for the nominal model: when a solve fails (infeasible estimate, iteration
/// cap, time limit, numerical failure) the controller
/// applies u = K x_hat + c_k from the last solved plan (k steps after it), and once that plan is
/// used up the nominal feedback u = K x_hat + c_{N-1}. Every input it returns satisfies the stage-0
/// input rows Fu[0] u <= fu[0]: an input that violates them is projected onto them (a small QP).
#include <Eigen/Dense>
#include <memory>

#include "lbmpc/solver.hpp"

namespace lbmpc {

namespace detail {
class GoldfarbIdnani;
}

/// What to apply when the solver fails.
enum class FallbackPolicy {
  ShiftedPlan,      ///< the last solved plan shifted, then the nominal feedback once it is used up
  NominalFeedback,  ///< the nominal feedback u = K x_hat + c_{N-1} of the last solved plan at once
};
/// Where the input of a step came from.
enum class ControlSource {
  Solver,           ///< the solve succeeded: its u0
  Softened,         ///< the solve succeeded with some soft row violated (SolveInfo::softened): its u0
  ShiftedPlan,      ///< fallback: K x_hat + c_k of the plan solved k steps ago
  NominalFeedback,  ///< fallback: K x_hat + c_{N-1} of the last plan (c = 0 before any solve)
};

/// "solver", "softened", "shifted_plan", "nominal_feedback".
std::string_view to_string(ControlSource source);
/// "shifted-plan", "nominal-feedback".
std::string_view to_string(FallbackPolicy policy);
/// Inverse of `to_string(FallbackPolicy)`; empty for an unknown name.
std::optional<FallbackPolicy> fallback_policy_from_string(std::string_view name);

/// Settings of `SafeController`.
struct SafeControllerSettings {
  /// Fallback when a solve is not Solved. Default ShiftedPlan.
  FallbackPolicy policy = FallbackPolicy::ShiftedPlan;
  /// An input counts as satisfying Fu[0] u <= fu[0] when every row holds to
  /// input_tolerance (1 + |fu_i|); otherwise it is projected onto the rows. Default 1e-9.
  double input_tolerance = 1e-9;
  /// Checks ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Usage: `setup` once; every control step `update(step)`, `compute()`, then apply `input()`.
class SafeController {
 public:
  SafeController();
  ~SafeController();
  SafeController(SafeController&&) noexcept;
  SafeController& operator=(SafeController&&) noexcept;

  /// Sets up the solver of `options` and the projection; fails if the stage-0 input rows are
  /// empty as a set (no input could ever be applied safely).
  Error setup(const Problem& problem, const SolverOptions& options, const SafeControllerSettings& settings = {});
  /// Validates and passes the step to the solver. Allocates nothing.
  Error update(const StepData& step);
  /// Solves and chooses the input. Never throws, never allocates.
  ControlSource compute() noexcept;

  /// The input to apply (m); valid after `compute()`.
  [[nodiscard]] const Eigen::VectorXd& input() const { return input_; }
  /// Where `input()` came from.
  [[nodiscard]] ControlSource source() const { return source_; }
  /// True when `input()` had to be projected onto the input rows.
  [[nodiscard]] bool projected() const { return projected_; }
  /// True when the input came from the fallback (ShiftedPlan, NominalFeedback), not from a solve.
  [[nodiscard]] bool fell_back() const { return source_ == ControlSource::ShiftedPlan || source_ == ControlSource::NominalFeedback; }
  /// Consecutive steps without a Solved solve (0 after a success).
  [[nodiscard]] int steps_since_solution() const { return steps_since_solution_; }
  /// The solver, for its status, info and full solution.
  [[nodiscard]] QpSolver& solver() { return *solver_; }
  [[nodiscard]] const QpSolver& solver() const { return *solver_; }

 private:
  void project_onto_inputs() noexcept;

  std::unique_ptr<QpSolver> solver_;
  std::unique_ptr<detail::GoldfarbIdnani> projection_;
  SafeControllerSettings settings_;
  Eigen::MatrixXd K_, Fu_, Fut_, plan_c_;
  Eigen::VectorXd fu_, input_, x_hat_, gradient_, row_norm_, tolerance_;
  std::vector<int> no_rows_;
  int steps_since_solution_ = 0;
  bool have_plan_ = false, projected_ = false;
  ControlSource source_ = ControlSource::NominalFeedback;
};

}  // namespace lbmpc
