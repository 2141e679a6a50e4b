// Public face of the sparse interior-point solver: validation and dispatch to the engine
// instantiated for the problem's sizes (src/ipm/).
#include "lbmpc/sparse_ipm.hpp"

#include "detail/ipm_engine.hpp"

namespace lbmpc {

SparseIpmSolver::SparseIpmSolver() = default;
SparseIpmSolver::~SparseIpmSolver() = default;
SparseIpmSolver::SparseIpmSolver(SparseIpmSolver&&) noexcept = default;
SparseIpmSolver& SparseIpmSolver::operator=(SparseIpmSolver&&) noexcept = default;

Error SparseIpmSolver::setup(const Problem& problem, const IpmSettings& settings, Precision precision) {
  if (Error e = problem.validate(); !e.ok()) return e;
  if (Error e = settings.validate(); !e.ok()) return e;
  if (precision != Precision::Double && precision != Precision::Single)
    return Error::settings("precision: must be Double or Single");
  engine_ = detail::make_ipm_engine(problem, settings, precision);
  dims_ = problem.dims;
  precision_ = precision;
  return Error::none();
}

Error SparseIpmSolver::update(const StepData& step) {
  if (!engine_) return {ErrorCode::NotSetUp, "solver: update() called before a successful setup()"};
  if (Error e = step.validate(dims_); !e.ok()) return e;
  engine_->update(step);
  return Error::none();
}

Error SparseIpmSolver::update_settings(const IpmSettings& settings) {
  if (!engine_) return {ErrorCode::NotSetUp, "solver: update_settings() called before a successful setup()"};
  Error e = settings.validate();
  if (e.ok()) engine_->settings() = settings;
  return e;
}

SolveStatus SparseIpmSolver::solve() noexcept {
  return engine_ ? engine_->solve() : SolveStatus::NotRun;
}

const Solution& SparseIpmSolver::solution() const {
  static const Solution empty;
  return engine_ ? engine_->solution() : empty;
}
const SolveInfo& SparseIpmSolver::info() const {
  static const SolveInfo none;
  return engine_ ? engine_->info() : none;
}
const IpmSettings& SparseIpmSolver::settings() const {
  static const IpmSettings defaults;
  return engine_ ? engine_->settings() : defaults;
}
void SparseIpmSolver::reset_warm_start() noexcept {
  if (engine_) engine_->reset_warm_start();
}

}  // namespace lbmpc
