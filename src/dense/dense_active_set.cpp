// Dense active-set solver: condensing (condensed_qp.cpp) + Goldfarb-Idnani (goldfarb_idnani.cpp),
// with proximal rounds on theta, whose Hessian block is zero (see ActiveSetSettings).
// Soft rows (docs/dense.md): a row with an L1 weight only is a row whose multiplier is bounded by
// it (GoldfarbIdnani's bounds). A row r with an L2 weight splits its penalty
// l1 max(r, 0) + 1/2 l2 max(r, 0)^2 in two: the L2 part through a free slack variable sigma
// (appended after (c, theta), cost 1/2 l2 sigma^2, the row becoming r - sigma <= 0: at the optimum
// sigma = max(r, 0)), and, when l1 > 0, the L1 part through a copy of the row (appended after the
// problem's rows) whose multiplier is bounded by l1. The slack's unconstrained optimum is 0, so a
// cold start adds only the rows that bind, as for hard rows (a bound sigma >= 0 with a linear cost
// l1 sigma would enter the active set at every soft row).
#include "lbmpc/dense_active_set.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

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
  // nw, nc: the condensed QP's variables and rows; ns2 of its rows soft with an L2 weight, each
  // with a slack variable (after the nw); nl1 of those with an L1 weight too, each with a copy of
  // its row (after the nc) whose multiplier is bounded by l1
  int nw = 0, nc = 0, m = 0, ns2 = 0, nl1 = 0;
  Eigen::MatrixXd Gt, H_reg;
  Eigen::VectorXd row_norm, tolerance, g_reg, theta_ref, residual, b_ext, w_primal;
  // soft rows: each one's row in G, L1 and L2 weights; the slack variable of each L2 row
  std::vector<int> soft_row;
  Eigen::VectorXd soft_l1, soft_l2, soft_f;  // soft_f: the row's right-hand side f (the tolerance's scale)
  std::vector<int> slack_variable;  // per soft row: index of its slack variable, or -1 (L1 only)
  std::vector<int> copy_row;        // per row of G: the row of its L1 copy (>= nc), or -1
  std::vector<int> original_row;    // per copy (row nc + j): the row of G it copies
  std::vector<char> is_soft_row;    // per row of G'
  Eigen::VectorXd multiplier_bound;  // per row (with the copies): l1 of an L1-only soft row or a copy, else +infinity
  std::vector<int> previous_capped, warm_capped;
  int num_previous_capped = 0, num_warm_capped = 0;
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
  // the soft rows in the condenser's order (stage i's Fu rows, its Fx rows; the terminal rows last)
  is_soft_row.assign(static_cast<std::size_t>(nc), 0);
  {
    int row = 0;
    std::vector<double> l1, l2, f;
    const auto add = [&](const SoftRows& soft, const Eigen::VectorXd& rhs, int first) {
      for (int k = 0; k < soft.size(); ++k) {
        const int r = soft.rows[static_cast<std::size_t>(k)];
        soft_row.push_back(first + r);
        l1.push_back(soft.l1[k]);
        l2.push_back(soft.l2[k]);
        f.push_back(rhs[r]);
      }
    };
    for (int i = 0; i < dims.N; ++i) {
      row += dims.lu[i];
      add(problem.stages[i].soft_x, problem.stages[i].fx, row);
      row += dims.lx[i];
    }
    add(problem.terminal.soft, problem.terminal.f_xTheta, row);
    const auto vector = [](const std::vector<double>& x) {
      return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size())));
    };
    soft_l1 = vector(l1);
    soft_l2 = vector(l2);
    soft_f = vector(f);
  }
  for (int r : soft_row) is_soft_row[static_cast<std::size_t>(r)] = 1;
  copy_row.assign(static_cast<std::size_t>(nc), -1);
  for (std::size_t k = 0; k < soft_row.size(); ++k) {
    const bool l2 = soft_l2[static_cast<Eigen::Index>(k)] > 0;
    slack_variable.push_back(l2 ? nw + ns2++ : -1);
    if (l2 && soft_l1[static_cast<Eigen::Index>(k)] > 0) {
      copy_row[static_cast<std::size_t>(soft_row[k])] = nc + nl1++;
      original_row.push_back(soft_row[k]);
    }
  }
  const int nv = nw + ns2, rows = nc + nl1;
  gi.resize(nv, rows);
  Gt.setZero(nv, rows);
  Gt.topLeftCorner(nw, nc) = condenser.G().transpose();
  for (std::size_t k = 0; k < soft_row.size(); ++k) {
    const int v = slack_variable[k], r = soft_row[k];
    if (v < 0) continue;
    Gt(v, r) = -1.0;  // G_r w - sigma <= b_r
    if (const int copy = copy_row[static_cast<std::size_t>(r)]; copy >= 0)
      Gt.col(copy).head(nw) = Gt.col(r).head(nw);  // G_r w <= b_r, multiplier <= l1
  }
  if (!soft_row.empty()) {
    multiplier_bound.setConstant(rows, std::numeric_limits<double>::infinity());
    for (std::size_t k = 0; k < soft_row.size(); ++k) {
      const double l1 = soft_l1[static_cast<Eigen::Index>(k)];
      if (slack_variable[k] < 0) multiplier_bound(soft_row[k]) = l1;
      else if (const int copy = copy_row[static_cast<std::size_t>(soft_row[k])]; copy >= 0) multiplier_bound(copy) = l1;
    }
    gi.set_multiplier_bounds(multiplier_bound);
  }
  row_norm.resize(rows);
  for (int i = 0; i < rows; ++i) {
    const double norm = Gt.col(i).norm();
    row_norm(i) = norm > 0 ? norm : 1.0;
  }
  tolerance.setZero(rows);
  residual.setZero(nc);
  b_ext.setZero(rows);
  w_primal.setZero(nw);
  H_reg.setZero(nv, nv);
  g_reg.setZero(nv);
  theta_ref.setZero(m);
  theta_previous.setZero(m);
  step = StepData::zeros(dims);
  previous_active.assign(nv, 0);
  warm.assign(nv, 0);
  previous_capped.assign(rows, 0);
  warm_capped.assign(rows, 0);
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
  solution.slack.setZero(static_cast<Eigen::Index>(soft_row.size()));
  solution.multipliers.setZero(nc);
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
  num_warm = num_warm_capped = 0;
  if (settings.warm_start == ActiveSetWarmStart::Cold || !have_previous) return;
  const bool shift = settings.warm_start == ActiveSetWarmStart::Shifted && uniform_stages;
  // a row of the last solve's set, moved one stage ahead when shifting (-1: its stage has passed);
  // an L1 copy (after nc) moves with its row, to that row's copy (-1 if it has none)
  const auto moved_row = [&](int row) {
    if (!shift || stage_of_row[row] < 0) return row;
    const int stage = stage_of_row[row];
    if (stage == 0) return -1;  // that stage has passed
    const int offset = offset_in_stage[row];
    return offset < dims.lu[stage] ? first_row_u[stage - 1] + offset
                                   : first_row_x[stage - 1] + offset - dims.lu[stage];
  };
  const auto moved = [&](int row) {
    if (row < nc) return moved_row(row);
    const int to = moved_row(original_row[static_cast<std::size_t>(row - nc)]);
    return to < 0 ? -1 : copy_row[static_cast<std::size_t>(to)];
  };
  for (int k = 0; k < num_previous; ++k)
    if (const int row = moved(previous_active[k]); row >= 0) warm[num_warm++] = row;
  for (int k = 0; k < num_previous_capped; ++k)
    if (const int row = moved(previous_capped[k]); row >= 0) warm_capped[num_warm_capped++] = row;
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
    if (ns2 == 0) {
      H_reg = H;
    } else {  // the slack variables' curvature l2
      H_reg.topLeftCorner(nw, nw) = H;
      for (std::size_t k = 0; k < soft_row.size(); ++k)
        if (slack_variable[k] >= 0) H_reg(slack_variable[k], slack_variable[k]) = soft_l2[static_cast<Eigen::Index>(k)];
    }
    rho = settings.theta_regularization * H.diagonal().head(nu_all).mean();
    H_reg.diagonal().segment(nu_all, m).setConstant(rho);
    factored = gi.factor(H_reg);
    factored_regularization = settings.theta_regularization;
  }
  if (!factored) {
    status = SolveStatus::NumericalFailure;
  } else {
    const Eigen::VectorXd& b_rows = condenser.b();
    if (ns2 > 0) {  // the copies' right-hand sides are their rows'
      b_ext.head(nc) = b_rows;
      for (int j = 0; j < nl1; ++j) b_ext(nc + j) = b_rows(original_row[static_cast<std::size_t>(j)]);
    }
    const Eigen::VectorXd& b = ns2 > 0 ? b_ext : b_rows;
    for (int i = 0; i < nc + nl1; ++i) tolerance(i) = settings.eps_primal * (1.0 + std::abs(b(i)));
    build_warm_set();
    if (have_previous && settings.warm_start != ActiveSetWarmStart::Cold)
      theta_ref = theta_previous;
    else
      theta_ref.setZero();
    if (ns2 == 0) {
      g_reg = condenser.g();
    } else {
      g_reg.head(nw) = condenser.g();  // the slacks' gradient stays 0 (the L1 part is the copies')
    }
    g_reg.segment(nu_all, m) = -rho * theta_ref;
    // theta's stationarity error relative to the gradient; with soft rows, a capped row's term
    // l1 G_r' is part of the gradient too, so once the rounds are spent an error relative to the
    // largest L1 weight is accepted (the strict test first: at l1 = 1e4 the loose one alone left u0
    // 1e-6 off, docs/dense.md)
    const double dual_scale = 1.0 + condenser.g().cwiseAbs().maxCoeff();
    const double dual_scale_soft =
        soft_row.empty() ? dual_scale : std::max(dual_scale, 1.0 + soft_l1.cwiseAbs().maxCoeff());
    gi.start(g_reg, Gt, b, warm, num_warm, &warm_capped, num_warm_capped);
    const auto deadline =
        settings.time_limit_us > 0
            ? start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double, std::micro>(settings.time_limit_us))
            : std::chrono::steady_clock::time_point::max();
    for (int round = 0;; ++round) {
      status = gi.run(Gt, b, row_norm, tolerance, settings.max_iterations, deadline);
      if (status != SolveStatus::Solved) break;
      dual_residual = rho * (gi.w().segment(nu_all, m) - theta_ref).cwiseAbs().maxCoeff();
      if (dual_residual <= settings.eps_dual * dual_scale) break;
      if (round + 1 >= settings.max_theta_rounds) {
        if (dual_residual > settings.eps_dual * dual_scale_soft) status = SolveStatus::MaxIterations;
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) {
        status = SolveStatus::TimeLimit;
        break;
      }
      theta_ref = gi.w().segment(nu_all, m);
      g_reg.segment(nu_all, m) = -rho * theta_ref;
      gi.change_gradient(g_reg, b);
    }
    if (ns2 == 0) {
      condenser.expand(gi.w(), solution);
      residual = b;
      residual.noalias() -= Gt.transpose() * gi.w();
    } else {
      w_primal = gi.w().head(nw);
      condenser.expand(w_primal, solution);
      residual = b_rows;
      residual.noalias() -= condenser.G() * w_primal;
    }
    if (soft_row.empty()) {
      info.primal_residual = std::max(0.0, -residual.minCoeff());
    } else {
      // the hard rows' violation; each soft row's slack max(0, G_r w - b_r) and its penalty
      double worst = 0, largest = 0, penalty = 0;
      bool softened = false;
      for (int i = 0; i < nc; ++i)
        if (!is_soft_row[static_cast<std::size_t>(i)]) worst = std::max(worst, -residual(i));
      for (std::size_t k = 0; k < soft_row.size(); ++k) {
        const int r = soft_row[k];
        const double slack = std::max(0.0, -residual(r));
        const Eigen::Index e = static_cast<Eigen::Index>(k);
        solution.slack(e) = slack;
        penalty += (soft_l1(e) + 0.5 * soft_l2(e) * slack) * slack;
        largest = std::max(largest, slack);
        softened = softened || slack > kSoftenedTolerance * (1.0 + std::abs(soft_f(e)));
      }
      info.primal_residual = worst;
      info.max_slack = largest;
      info.softened = softened;
      solution.objective += penalty;
    }
    // the rows' multipliers: the active rows', the capped rows' bounds; a copy's adds to its row's
    // (an L2 row's multiplier is l1 + l2 sigma past its L1 weight)
    solution.multipliers.setZero();
    const auto of_row = [&](int row) { return row < nc ? row : original_row[static_cast<std::size_t>(row - nc)]; };
    for (int k = 0; k < gi.num_active(); ++k)
      solution.multipliers(of_row(gi.active()[static_cast<std::size_t>(k)])) += gi.multipliers()(k);
    for (int k = 0; k < gi.num_capped(); ++k) {
      const int row = gi.capped()[static_cast<std::size_t>(k)];
      solution.multipliers(of_row(row)) += multiplier_bound(row);
    }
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
    num_previous_capped = gi.num_capped();
    std::copy(gi.capped().begin(), gi.capped().begin() + num_previous_capped, previous_capped.begin());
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
