// Dense active-set solver: condensing (condensed_qp.cpp) + Goldfarb-Idnani (goldfarb_idnani.cpp),
// with proximal rounds on theta, whose Hessian block is zero (see ActiveSetSettings).
#include "lbmpc/dense_active_set.hpp"

#include <algorithm>
#include <chrono>

#include "detail/goldfarb_idnani.hpp"
#include "lbmpc/condensed_qp.hpp"

namespace lbmpc {
namespace detail {

class DenseActiveSetEngine {
 public:
  DenseActiveSetEngine(const Problem& problem, const ActiveSetSettings& new_settings);
  Error update(const StepData& step);
  SolveStatus solve() noexcept;
  void build_warm_set();

  ActiveSetSettings settings;
  Condenser condenser;
  GoldfarbIdnani gi;
  Dimensions dims;
  int nw = 0, nc = 0, m = 0;
  Eigen::MatrixXd Gt, H_reg;
  Eigen::VectorXd row_norm, tolerance, g_reg, theta_ref, residual;
  StepData step;
  bool have_step = false, have_previous = false, factored = false;
  bool uniform_stages = false;  // same lu, lx at every stage: the shifted warm start applies
  double factored_regularization = 0, rho = 0;
  std::vector<int> previous_active, warm;
  int num_previous = 0, num_warm = 0;
  std::vector<int> stage_of_row, offset_in_stage;  // terminal rows: stage -1
  std::vector<int> first_row_u, first_row_x;
  Eigen::VectorXd theta_previous;
  Solution solution;
  SolveInfo info;
};

DenseActiveSetEngine::DenseActiveSetEngine(const Problem& problem, const ActiveSetSettings& new_settings)
    : settings(new_settings), dims(problem.dims) {
  throw_if_error(condenser.setup(problem));
  nw = condenser.num_variables();
  nc = condenser.num_constraints();
  m = dims.m;
  gi.resize(nw, nc);
  Gt = condenser.G().transpose();
  row_norm.resize(nc);
  for (int i = 0; i < nc; ++i) {
    const double norm = Gt.col(i).norm();
    row_norm(i) = norm > 0 ? norm : 1.0;
  }
  tolerance.setZero(nc);
  residual.setZero(nc);
  H_reg.setZero(nw, nw);
  g_reg.setZero(nw);
  theta_ref.setZero(m);
  theta_previous.setZero(m);
  step = StepData::zeros(dims);
  previous_active.assign(nw, 0);
  warm.assign(nw, 0);
  // Row bookkeeping for the shifted warm start (same order as the condenser's rows).
  stage_of_row.assign(nc, -1);
  offset_in_stage.assign(nc, 0);
  first_row_u.assign(dims.N, 0);
  first_row_x.assign(dims.N, 0);
  uniform_stages = std::all_of(dims.lu.begin(), dims.lu.end(), [&](int v) { return v == dims.lu[0]; }) &&
                   std::all_of(dims.lx.begin(), dims.lx.end(), [&](int v) { return v == dims.lx[0]; });
  int row = 0;
  for (int i = 0; i < dims.N; ++i) {
    first_row_u[i] = row;
    for (int r = 0; r < dims.lu[i]; ++r, ++row) {
      stage_of_row[row] = i;
      offset_in_stage[row] = r;
    }
    first_row_x[i] = row;
    for (int r = 0; r < dims.lx[i]; ++r, ++row) {
      stage_of_row[row] = i;
      offset_in_stage[row] = dims.lu[i] + r;
    }
  }
  solution.c.setZero(m, dims.N);
  solution.u.setZero(m, dims.N);
  solution.theta.setZero(m);
  solution.xt.setZero(dims.n, dims.N);
  solution.xb.setZero(dims.n, dims.N);
}

Error DenseActiveSetEngine::update(const StepData& new_step) {
  if (Error e = new_step.validate(dims); !e.ok()) return e;
  step.x_hat = new_step.x_hat;
  step.L = new_step.L;
  step.M = new_step.M;
  step.t = new_step.t;
  step.xstar = new_step.xstar;
  step.ustar = new_step.ustar;
  step.has_ustar = new_step.has_ustar;
  have_step = true;
  info = SolveInfo{};
  return Error::none();
}

void DenseActiveSetEngine::build_warm_set() {
  num_warm = 0;
  if (settings.warm_start == ActiveSetWarmStart::Cold || !have_previous) return;
  const bool shift = settings.warm_start == ActiveSetWarmStart::Shifted && uniform_stages;
  for (int k = 0; k < num_previous; ++k) {
    const int row = previous_active[k];
    if (!shift || stage_of_row[row] < 0) {
      warm[num_warm++] = row;
      continue;
    }
    const int stage = stage_of_row[row];
    if (stage == 0) continue;  // that stage has passed
    const int offset = offset_in_stage[row];
    warm[num_warm++] = offset < dims.lu[stage] ? first_row_u[stage - 1] + offset
                                               : first_row_x[stage - 1] + offset - dims.lu[stage];
  }
}

SolveStatus DenseActiveSetEngine::solve() noexcept {
  const auto start = std::chrono::steady_clock::now();
  if (!have_step) return SolveStatus::NotRun;
  SolveStatus status = SolveStatus::Solved;
  double dual_residual = 0;
  // Cannot fail: the step was validated by update() against the same dimensions.
  (void)condenser.update(step);
  const Eigen::MatrixXd& H = condenser.H();
  const int nu_all = nw - m;
  if (condenser.hessian_changed() || !factored || factored_regularization != settings.theta_regularization) {
    H_reg = H;
    rho = settings.theta_regularization * H.diagonal().head(nu_all).mean();
    H_reg.diagonal().tail(m).setConstant(rho);
    factored = gi.factor(H_reg);
    factored_regularization = settings.theta_regularization;
  }
  if (!factored) {
    status = SolveStatus::NumericalFailure;
  } else {
    const Eigen::VectorXd& b = condenser.b();
    for (int i = 0; i < nc; ++i) tolerance(i) = settings.eps_primal * (1.0 + std::abs(b(i)));
    build_warm_set();
    if (have_previous && settings.warm_start != ActiveSetWarmStart::Cold)
      theta_ref = theta_previous;
    else
      theta_ref.setZero();
    g_reg = condenser.g();
    g_reg.tail(m) = -rho * theta_ref;
    const double dual_scale = 1.0 + condenser.g().cwiseAbs().maxCoeff();
    gi.start(g_reg, Gt, b, warm, num_warm);
    const auto deadline =
        settings.time_limit_us > 0
            ? start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double, std::micro>(settings.time_limit_us))
            : std::chrono::steady_clock::time_point::max();
    for (int round = 0;; ++round) {
      status = gi.run(Gt, b, row_norm, tolerance, settings.max_iterations, deadline);
      if (status != SolveStatus::Solved) break;
      dual_residual = rho * (gi.w().tail(m) - theta_ref).cwiseAbs().maxCoeff();
      if (dual_residual <= settings.eps_dual * dual_scale) break;
      if (round + 1 >= settings.max_theta_rounds) {
        status = SolveStatus::MaxIterations;
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) {
        status = SolveStatus::TimeLimit;
        break;
      }
      theta_ref = gi.w().tail(m);
      g_reg.tail(m) = -rho * theta_ref;
      gi.change_gradient(g_reg, b);
    }
    condenser.expand(gi.w(), solution);
    residual = b;
    residual.noalias() -= Gt.transpose() * gi.w();
    info.primal_residual = std::max(0.0, -residual.minCoeff());
    if (!solution.u.allFinite()) status = SolveStatus::NumericalFailure;
  }
  info.status = status;
  info.iterations = gi.iterations();
  info.dual_residual = dual_residual;
  info.complementarity = 0;  // inactive rows have zero multipliers, active rows zero slack
  info.objective = solution.objective;
  have_previous = status == SolveStatus::Solved;
  if (have_previous) {
    num_previous = gi.num_active();
    std::copy(gi.active().begin(), gi.active().begin() + num_previous, previous_active.begin());
    theta_previous = solution.theta;
  }
  info.solve_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  return status;
}

}  // namespace detail

DenseActiveSetSolver::DenseActiveSetSolver() = default;
DenseActiveSetSolver::~DenseActiveSetSolver() = default;
DenseActiveSetSolver::DenseActiveSetSolver(DenseActiveSetSolver&&) noexcept = default;
DenseActiveSetSolver& DenseActiveSetSolver::operator=(DenseActiveSetSolver&&) noexcept = default;

Error DenseActiveSetSolver::setup(const Problem& problem, const ActiveSetSettings& settings) {
  if (Error e = problem.validate(); !e.ok()) return e;
  if (Error e = settings.validate(); !e.ok()) return e;
  engine_ = std::make_unique<detail::DenseActiveSetEngine>(problem, settings);
  return Error::none();
}

Error DenseActiveSetSolver::update_settings(const ActiveSetSettings& settings) {
  if (!engine_) return {ErrorCode::NotSetUp, "solver: update_settings() called before a successful setup()"};
  Error e = settings.validate();
  if (e.ok()) engine_->settings = settings;
  return e;
}

const ActiveSetSettings& DenseActiveSetSolver::settings() const {
  static const ActiveSetSettings defaults;
  return engine_ ? engine_->settings : defaults;
}

Error DenseActiveSetSolver::update(const StepData& step) {
  if (!engine_) return {ErrorCode::NotSetUp, "solver: update() called before a successful setup()"};
  return engine_->update(step);
}

SolveStatus DenseActiveSetSolver::solve() noexcept { return engine_ ? engine_->solve() : SolveStatus::NotRun; }

const Solution& DenseActiveSetSolver::solution() const {
  static const Solution empty;
  return engine_ ? engine_->solution : empty;
}
const SolveInfo& DenseActiveSetSolver::info() const {
  static const SolveInfo none;
  return engine_ ? engine_->info : none;
}
void DenseActiveSetSolver::reset_warm_start() noexcept {
  if (engine_) engine_->have_previous = false;
}
int DenseActiveSetSolver::num_active() const { return engine_ ? engine_->gi.num_active() : 0; }

}  // namespace lbmpc
