#include "lbmpc/safe_controller.hpp"

#include <chrono>
#include <cmath>

#include "detail/goldfarb_idnani.hpp"

namespace lbmpc {

std::string_view to_string(ControlSource source) {
  switch (source) {
    case ControlSource::Solver: return "solver";
    case ControlSource::Softened: return "softened";
    case ControlSource::ShiftedPlan: return "shifted_plan";
    case ControlSource::NominalFeedback: return "nominal_feedback";
  }
  return "unknown";
}

std::string_view to_string(FallbackPolicy policy) {
  return policy == FallbackPolicy::ShiftedPlan ? "shifted-plan" : "nominal-feedback";
}

std::optional<FallbackPolicy> fallback_policy_from_string(std::string_view name) {
  if (name == "shifted-plan") return FallbackPolicy::ShiftedPlan;
  if (name == "nominal-feedback") return FallbackPolicy::NominalFeedback;
  return std::nullopt;
}

Error SafeControllerSettings::validate() const {
  if (!(std::isfinite(input_tolerance) && input_tolerance >= 0 && input_tolerance < 1))
    return Error::settings("settings.input_tolerance: must be in [0, 1)");
  return Error::none();
}

SafeController::SafeController() = default;
SafeController::~SafeController() = default;
SafeController::SafeController(SafeController&&) noexcept = default;
SafeController& SafeController::operator=(SafeController&&) noexcept = default;

Error SafeController::setup(const Problem& problem, const SolverOptions& options,
                            const SafeControllerSettings& settings) {
  if (Error e = settings.validate(); !e.ok()) return e;
  if (Error e = make_solver(problem, options, solver_); !e.ok()) return e;
  settings_ = settings;
  const int m = problem.dims.m;
  K_ = problem.K;
  Fu_ = problem.stages[0].Fu;
  fu_ = problem.stages[0].fu;
  Fut_ = Fu_.transpose();
  plan_c_.setZero(m, problem.dims.N);
  input_.setZero(m);
  x_hat_.setZero(problem.dims.n);
  gradient_.setZero(m);
  const int rows = static_cast<int>(Fu_.rows());
  row_norm_.setOnes(rows);
  tolerance_.setZero(rows);
  for (int i = 0; i < rows; ++i) {
    const double norm = Fu_.row(i).norm();
    if (norm > 0) row_norm_(i) = norm;
    tolerance_(i) = settings.input_tolerance * (1.0 + std::abs(fu_(i)));
  }
  no_rows_.assign(1, 0);
  // Projection QP: min |u - v|^2 s.t. Fu u <= fu, i.e. H = I, g = -v.
  projection_ = std::make_unique<detail::GoldfarbIdnani>();
  projection_->resize(m, rows);
  projection_->factor(Eigen::MatrixXd::Identity(m, m));
  if (rows > 0) {
    gradient_.setZero();
    projection_->start(gradient_, Fut_, fu_, no_rows_, 0);
    if (projection_->run(Fut_, fu_, row_norm_, tolerance_, 10 * (m + rows) + 10,
                         std::chrono::steady_clock::time_point::max()) != SolveStatus::Solved)
      return {ErrorCode::InvalidValue, "stages[0].Fu, stages[0].fu: no input satisfies the input rows"};
  }
  steps_since_solution_ = 0;
  have_plan_ = false;
  source_ = ControlSource::NominalFeedback;
  return Error::none();
}

Error SafeController::update(const StepData& step) {
  if (!solver_) return {ErrorCode::NotSetUp, "controller: update() called before a successful setup()"};
  if (Error e = solver_->update(step); !e.ok()) return e;
  x_hat_ = step.x_hat;
  return Error::none();
}

ControlSource SafeController::compute() noexcept {
  if (!solver_) return source_;
  const SolveStatus status = solver_->solve();
  const Solution& sol = solver_->solution();
  if (status == SolveStatus::Solved) {
    plan_c_ = sol.c;
    have_plan_ = true;
    steps_since_solution_ = 0;
    input_ = sol.u.col(0);
    source_ = solver_->info().softened ? ControlSource::Softened : ControlSource::Solver;
  } else {
    ++steps_since_solution_;
    const int N = static_cast<int>(plan_c_.cols());
    const bool shifted = have_plan_ && settings_.policy == FallbackPolicy::ShiftedPlan && steps_since_solution_ < N;
    input_.noalias() = K_ * x_hat_;
    if (shifted) {
      input_ += plan_c_.col(steps_since_solution_);
      source_ = ControlSource::ShiftedPlan;
    } else {
      if (have_plan_) input_ += plan_c_.col(N - 1);
      source_ = ControlSource::NominalFeedback;
    }
  }
  project_onto_inputs();
  return source_;
}

void SafeController::project_onto_inputs() noexcept {
  projected_ = false;
  const Eigen::Index rows = Fu_.rows();
  if (rows == 0) return;
  bool inside = input_.allFinite();
  for (Eigen::Index i = 0; inside && i < rows; ++i)
    inside = Fu_.row(i).dot(input_) - fu_(i) <= tolerance_(i);
  if (inside) return;
  if (!input_.allFinite()) input_.setZero();  // a non-finite candidate: project the origin instead
  gradient_ = -input_;
  projection_->start(gradient_, Fut_, fu_, no_rows_, 0);
  projection_->run(Fut_, fu_, row_norm_, tolerance_, static_cast<int>(10 * (input_.size() + rows) + 10),
                   std::chrono::steady_clock::time_point::max());
  input_ = projection_->w();
  projected_ = true;
}

}  // namespace lbmpc
