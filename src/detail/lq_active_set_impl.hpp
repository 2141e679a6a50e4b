#pragma once
// Member definitions of LqActiveSet, included by the files that instantiate it.
#include <algorithm>
#include <cmath>

#include "detail/lq_active_set.hpp"
#include "detail/lq_active_set_dual.hpp"
#include "lbmpc/detail/ipm/steady_input.hpp"

namespace lbmpc::detail {

template <int NX, int NU>
LqActiveSet<NX, NU>::LqActiveSet(const Problem& problem, const LqActiveSetLimits& limits)
    : n_(problem.dims.n), m_(problem.dims.m), N_(problem.dims.N), j_(problem.dims.j), lt_(problem.dims.lt),
      limits_(limits) {
  const int n = n_, m = m_;
  A_ = problem.A;
  B_ = problem.B;
  s_ = problem.s;
  K_ = problem.K;
  Qt_ = problem.Qt;
  Qtf_ = problem.Qtf;
  R_ = problem.R;
  const auto is_diagonal = [](const Eigen::MatrixXd& W) { return W.isDiagonal(0.0); };
  diagonal_weights_ = is_diagonal(problem.Qt) && is_diagonal(problem.Qtf) && is_diagonal(problem.R);
  qt_diagonal_ = problem.Qt.diagonal();
  qtf_diagonal_ = problem.Qtf.diagonal();
  r_diagonal_ = problem.R.diagonal();
  At_.setZero(n, n);
  Bt_.setZero(n, m);
  tt_.setZero(n);
  BtBt_.setZero(m, m);
  L_cached_.setZero(n, n);
  M_cached_.setZero(n, m);
  t_cached_.setZero(n);
  xstar_cached_.setZero(n, N_);
  ustar_cached_.setZero(m, N_);
  ustar_.setZero(m, N_);
  xstar_.setZero(n, N_);
  stages_.resize(N_);
  for (int i = 0; i < N_; ++i) {
    Stage& st = stages_[i];
    st.gain.setZero(m, n);
    st.quu.compute(MatMM::Identity(m, m));  // sizes its storage now (no LLT copies: see Condenser)
    st.quu_inverse.setIdentity(m, m);
    st.qxu.setZero(n, m);
    st.p_next_tt.setZero(n);
    st.feedforward.setZero(m);
    st.Fx = problem.stages[i].Fx;
    st.fx = problem.stages[i].fx;
    st.Fu = problem.stages[i].Fu;
    st.fu = problem.stages[i].fu;
    st.fx_bounds.detect(st.Fx);
    st.fu_bounds.detect(st.Fu);
    st.first_row = total_rows_;
    total_rows_ += static_cast<int>(st.fu.size() + st.fx.size());
  }
  all_rows_ = total_rows_ + lt_;
  row_stage_.resize(total_rows_);
  residual_rows_.setZero(all_rows_);
  Eigen::VectorXd row_bound_scale(all_rows_);
  for (int i = 0; i < N_; ++i) {
    const Stage& st = stages_[i];
    const Eigen::Index lu = st.fu.size(), lx = st.fx.size();
    for (Eigen::Index r = 0; r < lu + lx; ++r) row_stage_[st.first_row + r] = i;
    row_bound_scale.segment(st.first_row, lu) = 1.0 + st.fu.cwiseAbs().array();
    row_bound_scale.segment(st.first_row + lu, lx) = 1.0 + st.fx.cwiseAbs().array();
    uniform_stages_ = uniform_stages_ && lu == stages_[0].fu.size() && lx == stages_[0].fx.size();
  }
  F_xTheta_ = problem.terminal.F_xTheta;
  F_theta_ = problem.terminal.F_theta;
  f_xTheta_ = problem.terminal.f_xTheta;
  row_bound_scale.tail(lt_) = 1.0 + f_xTheta_.cwiseAbs().array();
  row_inverse_scale_ = row_bound_scale.cwiseInverse();
  row_threshold_ = limits_.row_tolerance * row_bound_scale;
  // v = (u, theta); at most that many linearly independent rows can be active at once
  const Eigen::Index nv = static_cast<Eigen::Index>(N_) * m + m;
  v_.setZero(nv);
  v_unc_.setZero(nv);
  xt_traj_.setZero(n, N_);
  xb_traj_.setZero(n, N_);
  const int q = static_cast<int>(std::min<Eigen::Index>(std::max(limits_.max_working_set, 0), nv));
  working_.reserve(q);
  previous_working_.reserve(q);
  in_working_.assign(all_rows_, 0);
  hinv_normals_.setZero(nv, q);
  schur_factor_.setZero(q, q);
  multipliers_.setZero(q);
  unconstrained_residuals_.setZero(q);
  schur_rhs_.setZero(q);
  schur_step_.setZero(q);
  update_.setZero(q);
  hinv_normal_.setZero(nv);
  direction_.setZero(nv);
  response_xb_.setZero(n, N_);
  for (MatNN* mat : {&P_, &PA_, &P_next_}) mat->setZero(n, n);
  PB_.setZero(n, m);
  qux_.setZero(m, n);
  quu_.setZero(m, m);
  for (VecN* vec : {&p_, &w_, &xt_, &xb_, &residual_, &next_}) vec->setZero(n);
  for (VecM* vec : {&u_i_, &qu_, &ru_}) vec->setZero(m);
  btbt_llt_.compute(MatMM::Identity(m, m));
  const int lt = lt_;
  theta_rhs_.setZero(lt);
  theta_slack_.setZero(lt);
  theta_rows_.setZero(lt, m + 1);
  theta_rows_.leftCols(m) = F_theta_;
  theta_rows_.col(m).setOnes();
  theta_scaled_.setZero(lt, m + 1);
  theta_hessian_.setZero(m + 1, m + 1);
  theta_y_.setZero(m + 1);
  theta_gradient_.setZero(m + 1);
  theta_step_.setZero(m + 1);
  theta_llt_.compute(MatY::Identity(m + 1, m + 1));
}

template <int NX, int NU>
bool LqActiveSet<NX, NU>::oracle_changed(const StepData& step) const {
  return !factored_ || step.L != L_cached_ || step.M != M_cached_ || step.t != t_cached_;
}

// Backward Riccati recursion of the learned model with the cost of lbmpc-qp.md, V_i(x) = x'P_i x + 2 p_i'x:
// P_N = Qtf, P_i = [i >= 1] Qt + At'P At - Qxu Quu^-1 Qux with Quu = R + Bt'P Bt, Qux = Bt'P At.
template <int NX, int NU>
bool LqActiveSet<NX, NU>::factor() {
  P_ = Qtf_;
  double curvature = 0;
  for (int i = N_ - 1; i >= 0; --i) {
    Stage& st = stages_[i];
    PB_.noalias() = P_ * Bt_;
    PA_.noalias() = P_ * At_;
    quu_ = R_;
    quu_.noalias() += Bt_.transpose() * PB_;
    qux_.noalias() = PB_.transpose() * At_;
    st.quu.compute(quu_);
    if (st.quu.info() != Eigen::Success) return false;
    curvature += quu_.trace();
    st.quu_inverse.setIdentity(m_, m_);
    st.quu.solveInPlace(st.quu_inverse);
    st.gain = qux_;
    st.quu.solveInPlace(st.gain);
    st.gain *= -1.0;
    st.qxu = qux_.transpose();
    st.p_next_tt.noalias() = P_.lazyProduct(tt_);
    P_next_.noalias() = At_.transpose() * PA_;
    P_next_.noalias() += st.qxu * st.gain;
    if (i >= 1) P_next_ += Qt_;
    P_ = 0.5 * (P_next_ + P_next_.transpose());
  }
  // the proximal weight of theta, relative to the curvature of the inputs
  rho_ = limits_.theta_regularization * std::max(curvature / (static_cast<double>(N_) * m_), 1e-300);
  ++factorizations_;
  return true;
}

// ustar_i = pinv(Bt)(xstar_i - At xstar_i - tt) by the interior point's own function, so both
// solve the same QP (it allocates only for a rank-deficient Bt, as documented there).
template <int NX, int NU>
void LqActiveSet<NX, NU>::steady_inputs(const StepData& step) {
  if (step.has_ustar)
    ustar_ = step.ustar;
  else
    detail::steady_inputs(At_, Bt_, tt_, xstar_, BtBt_, btbt_llt_, residual_, ustar_);
}

// Every terminal row holds at the current (xb_j, theta) (residuals from terminal_rows()).
template <int NX, int NU>
bool LqActiveSet<NX, NU>::terminal_rows_hold() const noexcept {
  for (int r = total_rows_; r < all_rows_; ++r)
    if (!(residual_rows_(r) <= row_threshold_(r))) return false;
  return true;
}

// A theta strictly inside {theta : F_theta theta <= g}, g = f_xTheta - F_xTheta xb_j: a few
// barrier Newton steps on max tau s.t. F_theta theta + tau 1 <= g, started strictly feasible from
// the candidate theta (tau below the smallest slack). Stops once tau > 0 and the barrier's gap is
// below half of tau, so theta keeps a margin for the following steps.
template <int NX, int NU>
bool LqActiveSet<NX, NU>::find_theta() noexcept {
  const int m = m_;
  const Eigen::Index lt = theta_rhs_.size();
  if (lt == 0) return true;
  xb_ = xb_traj_.col(j_ - 1);
  theta_rhs_.noalias() = F_xTheta_ * xb_;
  theta_rhs_ = f_xTheta_ - theta_rhs_;
  theta_y_.head(m) = theta_block(v_);
  theta_slack_.noalias() = F_theta_ * theta_y_.head(m);
  theta_slack_ = theta_rhs_ - theta_slack_;
  theta_y_(m) = theta_slack_.minCoeff() - 1.0;
  double mu = std::max(1e-12, (theta_slack_.array() - theta_y_(m)).mean());
  const double scale = 1.0 + theta_rhs_.cwiseAbs().maxCoeff();
  for (int iteration = 0; iteration < 60; ++iteration) {
    theta_slack_.noalias() = theta_rows_ * theta_y_;
    theta_slack_ = theta_rhs_ - theta_slack_;  // > 0 throughout
    const double tau = theta_y_(m);
    if (tau > 0 && (static_cast<double>(lt) * mu <= 0.5 * tau || tau > 1e6 * scale)) break;
    theta_scaled_ = theta_slack_.cwiseInverse().asDiagonal() * theta_rows_;
    theta_hessian_.noalias() = theta_scaled_.transpose() * theta_scaled_;
    theta_hessian_.diagonal().array() += 1e-12 * (1.0 + theta_hessian_.diagonal().maxCoeff());
    theta_gradient_ = theta_scaled_.colwise().sum().transpose();
    theta_gradient_(m) -= 1.0 / mu;
    theta_llt_.compute(theta_hessian_);
    if (theta_llt_.info() != Eigen::Success) return false;
    theta_step_ = -theta_gradient_;
    theta_llt_.solveInPlace(theta_step_);
    // fraction to the boundary: slack - alpha (rows step) stays > 0
    double alpha = 1.0;
    for (Eigen::Index r = 0; r < lt; ++r) {
      const double ds = theta_rows_.row(r).dot(theta_step_);
      if (ds > 0) alpha = std::min(alpha, 0.95 * theta_slack_(r) / ds);
    }
    if (!std::isfinite(alpha) || alpha <= 0) return false;
    theta_y_ += alpha * theta_step_;
    mu *= 0.3;
  }
  if (!(theta_y_(m) > 0) || !theta_y_.allFinite()) return false;
  theta_block(v_) = theta_y_.head(m);
  terminal_rows();
  return true;
}

// Linear terms of the value functions, backward: p_N = -Qtf xstar_{N-1},
// p_i = At'w - [i >= 1] Qt xstar_{i-1} + Qxu k_i with w = P_{i+1} tt + p_{i+1}, and the feedforward
// k_i = -Quu^-1 (Bt'w - R ustar_i).
template <int NX, int NU>
void LqActiveSet<NX, NU>::linear_pass() {
  p_.noalias() = Qtf_ * xstar_.col(N_ - 1);
  p_ *= -1.0;
  for (int i = N_ - 1; i >= 0; --i) {
    Stage& st = stages_[i];
    w_ = st.p_next_tt + p_;
    qu_.noalias() = Bt_.transpose().lazyProduct(w_);
    qu_.noalias() -= R_.lazyProduct(ustar_.col(i));
    st.feedforward = -qu_;
    st.quu.solveInPlace(st.feedforward);
    next_.noalias() = At_.transpose().lazyProduct(w_);
    if (i >= 1) next_.noalias() -= Qt_.lazyProduct(xstar_.col(i - 1));
    next_.noalias() += st.qxu.lazyProduct(st.feedforward);
    p_ = next_;
  }
}

template <int NX, int NU>
RiccatiOutcome LqActiveSet<NX, NU>::solve(const StepData& step, bool have_theta, Solution& solution,
                                                      double& objective) noexcept {
  const bool refactored = oracle_changed(step);
  if (refactored) {
    L_cached_ = step.L;
    M_cached_ = step.M;
    t_cached_ = step.t;
    At_ = A_ + step.L;
    Bt_ = B_ + step.M;
    tt_ = s_ + step.t;
    linear_valid_ = false;
    factored_ = factor();
    if (!factored_) return RiccatiOutcome::NotFinite;
  }
  // The linear terms depend on the oracle and the references only: with both unchanged since the
  // last solve (a constant reference held), only the forward pass below is left to do.
  const bool references_same = linear_valid_ && !refactored && step.has_ustar == xstar_cached_has_ustar_ &&
                               step.xstar == xstar_cached_ && (!step.has_ustar || step.ustar == ustar_cached_);
  if (!references_same) {
    linear_valid_ = false;
    xstar_ = step.xstar;  // same sizes (validated): no allocation
    steady_inputs(step);
    linear_pass();
    xstar_cached_ = step.xstar;
    ustar_cached_ = step.ustar;
    xstar_cached_has_ustar_ = step.has_ustar;
    linear_valid_ = true;
  }
  unconstrained_inputs(step);
  // theta_ref: the candidate theta (the last solution's), the centre of the proximal term
  if (have_theta && solution.theta.allFinite())
    theta_block(v_) = solution.theta;
  else
    theta_block(v_).setZero();
  v_unc_ = v_;
  terminal_rows();
  changes_ = drops_ = hot_start_rows_ = theta_rounds_ = 0;
  for (int row : working_) in_working_[row] = 0;  // the last solve's working set
  working_.clear();
  terminal_active_ = false;
  RiccatiOutcome outcome = RiccatiOutcome::Solved;
  if (limits_.hot_start && limits_.max_changes > 0 && !previous_working_.empty()) {
    if (!hot_start()) outcome = RiccatiOutcome::NotFinite;
    if (hot_start_rows_ > 0) evaluate_rows(step);
  }
  if (outcome == RiccatiOutcome::Solved) outcome = active_set(step);
  previous_working_.clear();
  if (outcome != RiccatiOutcome::Solved) return outcome;
  previous_working_ = working_;  // capacity reserved at construction: no allocation
  active_rows_ = static_cast<int>(working_.size());
  active_terminal_rows_ = 0;
  for (int row : working_) active_terminal_rows_ += is_terminal(row);
  if (!working_.empty() || changes_ > 0) {
    // v_ moved from the unconstrained point: its learned-model trajectory
    xt_ = step.x_hat;
    for (int i = 0; i < N_; ++i) {
      next_.noalias() = At_.lazyProduct(xt_);
      next_.noalias() += Bt_.lazyProduct(u_block(v_, i));
      xt_ = next_ + tt_;
      xt_traj_.col(i) = xt_;
    }
  }
  return finish(step, solution, objective);
}

// u_unc with both trajectories and every stage row, in one pass: u_i = gain_i xt_i + feedforward_i.
template <int NX, int NU>
void LqActiveSet<NX, NU>::unconstrained_inputs(const StepData& step) {
  xt_ = step.x_hat;
  xb_ = step.x_hat;
  for (int i = 0; i < N_; ++i) {
    const Stage& st = stages_[i];
    u_i_.noalias() = st.gain.lazyProduct(xt_);
    u_i_ += st.feedforward;
    u_block(v_, i) = u_i_;
    next_.noalias() = At_.lazyProduct(xt_);
    next_.noalias() += Bt_.lazyProduct(u_i_);
    xt_ = next_ + tt_;
    xt_traj_.col(i) = xt_;
    stage_rows(st, i);
  }
}

// With u_i_ = u_i and xb_ = xb_i: advances xb_ to xb_{i+1} and writes stage i's rows a'u - b.
template <int NX, int NU>
void LqActiveSet<NX, NU>::stage_rows(const Stage& st, int i) {
  const Eigen::Index lu = st.fu.size(), lx = st.fx.size();
  st.fu_bounds.residual(residual_rows_.segment(st.first_row, lu), u_i_, st.Fu, st.fu);
  next_.noalias() = A_.lazyProduct(xb_);
  next_.noalias() += B_.lazyProduct(u_i_);
  xb_ = next_ + s_;
  xb_traj_.col(i) = xb_;
  st.fx_bounds.residual(residual_rows_.segment(st.first_row + lu, lx), xb_, st.Fx, st.fx);
}

// The terminal rows' residuals at (xb_j, theta) of the current point.
template <int NX, int NU>
void LqActiveSet<NX, NU>::terminal_rows() {
  if (lt_ == 0) return;
  auto out = residual_rows_.segment(total_rows_, lt_);
  out.noalias() = F_xTheta_ * xb_traj_.col(j_ - 1);
  out.noalias() += F_theta_ * theta_block(v_);
  out -= f_xTheta_;
}

// Simulates the nominal model with v_ and evaluates every row; returns worst_row().
template <int NX, int NU>
int LqActiveSet<NX, NU>::evaluate_rows(const StepData& step) {
  xb_ = step.x_hat;
  for (int i = 0; i < N_; ++i) {
    u_i_ = u_block(v_, i);
    stage_rows(stages_[i], i);
  }
  terminal_rows();
  return worst_row();
}

// The most violated row outside the working set (relative to 1 + |b|), or -1 if all hold; the
// terminal rows only once they take part. No division per row: rows are compared with their
// precomputed thresholds first.
template <int NX, int NU>
int LqActiveSet<NX, NU>::worst_row() const {
  int worst = -1;
  double worst_value = 0;
  const int rows = terminal_active_ ? all_rows_ : total_rows_;
  for (int r = 0; r < rows; ++r) {
    if (!(residual_rows_(r) <= row_threshold_(r)) && !in_working_[r]) {  // NaN counts as violated
      const double value = residual_rows_(r) * row_inverse_scale_(r);
      if (worst < 0 || !(value <= worst_value)) {
        worst = r;
        worst_value = std::isnan(value) ? HUGE_VAL : value;
      }
    }
  }
  return worst;
}

// The solution of v_ (its trajectories are in xt_traj_, xb_traj_, theta found): c_i = u_i - K xb_i
// and the cost of lbmpc-qp.md.
template <int NX, int NU>
RiccatiOutcome LqActiveSet<NX, NU>::finish(const StepData& step, Solution& solution, double& objective) noexcept {
  solution.theta = theta_block(v_);
  double cost = 0;
  for (int i = 0; i < N_; ++i) {
    u_i_ = u_block(v_, i);
    solution.u.col(i) = u_i_;
    solution.c.col(i) = u_i_;
    if (i == 0)
      solution.c.col(i).noalias() -= K_ * step.x_hat;
    else
      solution.c.col(i).noalias() -= K_ * xb_traj_.col(i - 1);
    qu_ = u_i_ - ustar_.col(i);
    residual_ = xt_traj_.col(i) - xstar_.col(i);
    if (diagonal_weights_) {
      cost += qu_.cwiseAbs2().dot(r_diagonal_);
      cost += residual_.cwiseAbs2().dot(i + 1 < N_ ? qt_diagonal_ : qtf_diagonal_);
    } else {
      ru_.noalias() = R_ * qu_;
      cost += qu_.dot(ru_);
      next_.noalias() = (i + 1 < N_ ? Qt_ : Qtf_) * residual_;
      cost += residual_.dot(next_);
    }
  }
  solution.xt = xt_traj_;
  solution.xb = xb_traj_;
  if (!std::isfinite(cost) || !solution.c.allFinite() || !solution.theta.allFinite()) return RiccatiOutcome::NotFinite;
  max_violation_ = all_rows_ ? (residual_rows_.array() * row_inverse_scale_.array()).maxCoeff() : -1.0;
  objective = cost;
  solution.objective = cost;
  return RiccatiOutcome::Solved;
}

}  // namespace lbmpc::detail
