// The automatic solver: unconstrained path first (lbmpc/detail/auto/lq_active_set.hpp), then the
// constrained solver chosen by calibration.
#include "lbmpc/auto_solver.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "detail/lq_active_set_host.hpp"

namespace lbmpc {

namespace {

double elapsed_us(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
}

// Median wall time of `solves` (<= 100, AutoSettings::validate) cold solves of `solver` on `step`;
// `before(k)` may change the step first. Infinity when a solve does not succeed. Calibration may
// run inside update(), so it allocates nothing.
template <class Before>
double time_solves(QpSolver& solver, StepData& step, int solves, Before&& before) {
  std::array<double, 100> times{};
  for (int k = 0; k < solves; ++k) {
    before(k);
    if (!solver.update(step).ok()) return std::numeric_limits<double>::infinity();
    solver.reset_warm_start();
    const auto start = std::chrono::steady_clock::now();
    const SolveStatus status = solver.solve();
    times[k] = elapsed_us(start);
    if (status != SolveStatus::Solved) return std::numeric_limits<double>::infinity();
  }
  std::sort(times.begin(), times.begin() + solves);
  return solves % 2 ? times[solves / 2] : 0.5 * (times[solves / 2 - 1] + times[solves / 2]);
}

constexpr int kCalibrationAttempts = 3;

}  // namespace

std::string_view to_string(AutoPath path) {
  switch (path) {
    case AutoPath::None: return "none";
    case AutoPath::Unconstrained: return "unconstrained";
    case AutoPath::RiccatiActiveSet: return "riccati-active-set";
    case AutoPath::SparseIpm: return "sparse-ipm";
    case AutoPath::DenseActiveSet: return "dense-active-set";
  }
  return "?";
}

AutoSolver::AutoSolver() = default;
AutoSolver::~AutoSolver() = default;
AutoSolver::AutoSolver(AutoSolver&&) noexcept = default;
AutoSolver& AutoSolver::operator=(AutoSolver&&) noexcept = default;

Error AutoSolver::setup(const Problem& problem, const SolverOptions& options, const StepData* calibration_step) {
  set_up_ = false;
  path_.reset();
  dense_.reset();
  have_step_ = have_theta_ = false;
  last_path_ = AutoPath::None;
  riccati_outcome_ = RiccatiOutcome::NotRun;
  unconstrained_solves_ = constrained_solves_ = 0;
  if (Error e = options.automatic.validate(); !e.ok()) return e;
  if (Error e = ipm_.setup(problem, options.ipm, options.ipm_precision); !e.ok()) return e;
  settings_ = options.automatic;
  dims_ = problem.dims;
  ipm_limit_us_ = options.ipm.time_limit_us;
  active_set_limit_us_ = options.active_set.time_limit_us;
  // the condensed QP's variables: N m, and a slack per soft row with an L2 weight (docs/dense.md)
  long dense_variables = static_cast<long>(problem.dims.N) * problem.dims.m;
  const auto l2_rows = [](const SoftRows& soft) { return static_cast<long>((soft.l2.array() > 0).count()); };
  for (const StageConstraints& st : problem.stages) dense_variables += l2_rows(st.soft_x);
  dense_variables += l2_rows(problem.terminal.soft);
  const bool want_dense = settings_.constrained == AutoConstrained::DenseActiveSet ||
                          (settings_.constrained == AutoConstrained::Calibrate &&
                           dense_variables <= settings_.max_dense_variables);
  if (want_dense) {
    dense_ = std::make_unique<DenseActiveSetSolver>();
    if (Error e = dense_->setup(problem, options.active_set); !e.ok()) return e;
  }
  calibration_ = AutoCalibration{};
  calibration_.dense_available = dense_ != nullptr;
  if (settings_.constrained == AutoConstrained::DenseActiveSet)
    calibration_.dense_when_oracle_changes = calibration_.dense_when_oracle_constant = true;
  calibration_attempts_ = 0;
  calibrated_ = settings_.constrained != AutoConstrained::Calibrate || !dense_;  // else nothing to choose
  step_ = StepData::zeros(dims_);
  if (!calibrated_ && calibration_step) {
    if (Error e = calibration_step->validate(dims_); !e.ok()) return e;
    step_ = *calibration_step;
    calibrate();
  }
  if (settings_.unconstrained_first) {
    detail::LqActiveSetLimits limits;
    limits.row_tolerance = settings_.row_tolerance;
    limits.max_changes = settings_.max_riccati_changes;
    limits.max_working_set = settings_.max_riccati_working_set;
    limits.hot_start = settings_.riccati_hot_start;
    limits.batch_start_rows = settings_.riccati_batch_rows;
    path_ = detail::make_lq_active_set(problem, limits);
  }
  oracle_changed_ = true;
  const int n = dims_.n, m = dims_.m, N = dims_.N;
  solution_.c.setZero(m, N);
  solution_.u.setZero(m, N);
  solution_.theta.setZero(m);
  solution_.xt.setZero(n, N);
  solution_.xb.setZero(n, N);
  solution_.slack.setZero(problem.soft_row_count());
  solution_.multipliers.setZero(problem.dims.total_inequalities());
  solution_.objective = 0;
  info_ = SolveInfo{};
  set_up_ = true;
  return Error::none();
}

// Times the inner solvers on step_ (a copy it may change). Until both constrained solvers solve it,
// the calibration is retried on the next steps' data, at most kCalibrationAttempts times; after
// that only the interior point is used.
void AutoSolver::calibrate() noexcept {
  ++calibration_attempts_;
  const int solves = settings_.calibration_solves;
  const double ipm_us = time_solves(ipm_, step_, solves, [](int) {});
  calibration_.sparse_ipm_us = ipm_us;
  bool done = std::isfinite(ipm_us);
  if (dense_) {
    // nudging one oracle entry back and forth forces the dense solver to condense and factor
    const double l00 = step_.L(0, 0);
    calibration_.dense_refactor_us =
        time_solves(*dense_, step_, solves, [&](int k) { step_.L(0, 0) = l00 + ((k % 2) ? 1e-9 : 0.0); });
    step_.L(0, 0) = l00;
    calibration_.dense_cached_us = time_solves(*dense_, step_, solves, [](int) {});
    done = done && std::isfinite(calibration_.dense_refactor_us) && std::isfinite(calibration_.dense_cached_us);
    const double limit = settings_.dense_preference * ipm_us;
    calibration_.dense_when_oracle_changes = done && calibration_.dense_refactor_us <= limit;
    calibration_.dense_when_oracle_constant = done && calibration_.dense_cached_us <= limit;
    calibration_.dense_available = done;
    dense_->reset_warm_start();
  }
  ipm_.reset_warm_start();
  calibrated_ = done || calibration_attempts_ >= kCalibrationAttempts;
}

Error AutoSolver::update(const StepData& step) {
  if (!set_up_)
    return {ErrorCode::NotSetUp, "solver: update() called before a successful setup()"};
  if (Error e = step.validate(dims_); !e.ok()) return e;
  oracle_changed_ = !have_step_ || step.L != step_.L || step.M != step_.M;  // step_: the previous step
  if (!calibrated_) {
    step_ = step;  // same sizes: no allocation
    calibrate();
  }
  step_ = step;  // validated: same sizes, so Eigen copies in place
  have_step_ = true;
  info_ = SolveInfo{};
  return Error::none();
}

Error AutoSolver::update_settings(const IpmSettings& ipm, const ActiveSetSettings& active_set) {
  if (!set_up_) return {ErrorCode::NotSetUp, "solver: update_settings() called before a successful setup()"};
  if (Error e = ipm.validate(); !e.ok()) return e;
  if (Error e = active_set.validate(); !e.ok()) return e;
  (void)ipm_.update_settings(ipm);
  if (dense_) (void)dense_->update_settings(active_set);
  ipm_limit_us_ = ipm.time_limit_us;
  active_set_limit_us_ = active_set.time_limit_us;
  return Error::none();
}

SolveStatus AutoSolver::solve() noexcept {
  if (!have_step_) return SolveStatus::NotRun;
  const auto start = std::chrono::steady_clock::now();
  if (path_) {
    // the Riccati active set gets the whole budget; the constrained solver what it leaves
    const double limit_us = std::max(ipm_limit_us_, active_set_limit_us_);
    path_->set_deadline(limit_us > 0 ? start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                               std::chrono::duration<double, std::micro>(limit_us))
                                     : std::chrono::steady_clock::time_point::max());
    double objective = 0;
    riccati_outcome_ = path_->solve(step_, have_theta_, solution_, objective);
    if (riccati_outcome_ == RiccatiOutcome::Solved) {
      // the interior point's last solution is now a step old: shifting it by one stage at its
      // next hand-over would start it from the wrong stages, so that hand-over starts cold
      ipm_.reset_warm_start();
      have_theta_ = true;
      last_path_ = path_->changes() > 0 || path_->active_rows() > 0 ? AutoPath::RiccatiActiveSet
                                                                     : AutoPath::Unconstrained;
      ++unconstrained_solves_;
      info_ = SolveInfo{};
      info_.status = SolveStatus::Solved;
      info_.iterations = path_->changes();
      info_.primal_residual = std::max(0.0, path_->max_violation());
      info_.max_slack = path_->max_slack();
      info_.softened = path_->softened();
      info_.objective = objective;
      info_.solve_time_us = elapsed_us(start);
      return info_.status;
    }
  }
  const bool dense = dense_ && (oracle_changed_ ? calibration_.dense_when_oracle_changes
                                                : calibration_.dense_when_oracle_constant);
  QpSolver& solver = dense ? static_cast<QpSolver&>(*dense_) : static_cast<QpSolver&>(ipm_);
  // only the solver that runs gets the step (validated in update(), so this cannot fail)
  (void)solver.update(step_);
  // a wall-clock budget covers the whole solve: the constrained solver gets what the Riccati
  // paths left of it (at least a microsecond, so it still returns its first iterate)
  const double limit_us = dense ? active_set_limit_us_ : ipm_limit_us_;
  if (limit_us > 0) {
    const double left_us = std::max(1.0, limit_us - elapsed_us(start));
    if (dense) {
      ActiveSetSettings s = dense_->settings();
      s.time_limit_us = left_us;
      (void)dense_->update_settings(s);
    } else {
      IpmSettings s = ipm_.settings();
      s.time_limit_us = left_us;
      (void)ipm_.update_settings(s);
    }
  }
  const SolveStatus status = solver.solve();
  if (dense) ipm_.reset_warm_start();  // as above: its last solution is no longer the last step's
  solution_.c = solver.solution().c;
  solution_.u = solver.solution().u;
  solution_.theta = solver.solution().theta;
  solution_.xt = solver.solution().xt;
  solution_.xb = solver.solution().xb;
  solution_.slack = solver.solution().slack;
  solution_.multipliers = solver.solution().multipliers;
  solution_.objective = solver.solution().objective;
  info_ = solver.info();
  info_.solve_time_us = elapsed_us(start);
  have_theta_ = status == SolveStatus::Solved;
  last_path_ = dense ? AutoPath::DenseActiveSet : AutoPath::SparseIpm;
  ++constrained_solves_;
  return status;
}

const Solution& AutoSolver::solution() const { return solution_; }
const SolveInfo& AutoSolver::info() const { return info_; }

void AutoSolver::reset_warm_start() noexcept {
  ipm_.reset_warm_start();
  if (dense_) dense_->reset_warm_start();
  if (path_) path_->reset_working_set();
  have_theta_ = false;
}

int AutoSolver::riccati_drops() const noexcept { return path_ ? path_->drops() : 0; }

RiccatiStats AutoSolver::riccati_stats() const noexcept {
  RiccatiStats stats;
  if (!path_ || riccati_outcome_ == RiccatiOutcome::NotRun) return stats;
  stats.changes = path_->changes();
  stats.drops = path_->drops();
  stats.hot_start_rows = path_->hot_start_rows();
  stats.batch_rows = path_->batch_rows();
  if (riccati_outcome_ == RiccatiOutcome::Solved) {
    stats.active_rows = path_->active_rows();
    stats.active_terminal_rows = path_->active_terminal_rows();
  }
  stats.theta_rounds = path_->theta_rounds();
  if (riccati_outcome_ == RiccatiOutcome::Solved) stats.capped_rows = path_->capped_rows();
  return stats;
}

long AutoSolver::unconstrained_factorizations() const noexcept { return path_ ? path_->factorizations() : 0; }

}  // namespace lbmpc
