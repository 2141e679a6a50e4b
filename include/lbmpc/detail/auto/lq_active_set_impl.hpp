#pragma once
// Member definitions of LqActiveSet, included by the files that instantiate it (the host's in
// src/auto/, the compile-time-sized solver's through lbmpc/embedded/fixed_auto_solver.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "lbmpc/detail/auto/lq_active_set.hpp"
#include "lbmpc/detail/auto/lq_active_set_dual.hpp"
#include "lbmpc/detail/ipm/steady_input.hpp"

namespace lbmpc::detail {

namespace lq_detail {
template <class T>
auto map(const T* data, int rows, int cols) {
  return Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>(data, rows, cols);
}
}  // namespace lq_detail

template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
template <class T, class RowSource>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::setup(const embedded::ProblemView<T>& problem, const LqActiveSetLimits& limits,
                                              const RowSource* rows) {
  using lq_detail::map;
  constexpr bool own_rows = std::is_same_v<RowSource, OwnRows>;
  static_assert(own_rows == OwnsRows, "LqActiveSet: setup's row source must be OwnRows exactly when OwnsRows");
  n_ = problem.n;
  m_ = problem.m;
  N_ = problem.N;
  j_ = problem.j;
  lt_ = problem.lt;
  limits_ = limits;
  const int n = n_, m = m_;
  if constexpr (own_rows) {
    Constants& c = owned_constants_;
    c.A = map(problem.A, n, n).template cast<S>();
    c.B = map(problem.B, n, m).template cast<S>();
    c.s = map(problem.s, n, 1).template cast<S>();
    c.K = map(problem.K, m, n).template cast<S>();
    c.Qt = map(problem.Qt, n, n).template cast<S>();
    c.Qtf = map(problem.Qtf, n, n).template cast<S>();
    c.R = map(problem.R, m, m).template cast<S>();
    c.A_product.set(c.A);
    c.B_product.set(c.B);
    A_ = &c.A, B_ = &c.B, s_ = &c.s, K_ = &c.K, Qt_ = &c.Qt, Qtf_ = &c.Qtf, R_ = &c.R;
    A_product_ = &c.A_product, B_product_ = &c.B_product;
  } else {
    A_ = &rows->nominal_A(), B_ = &rows->nominal_B(), s_ = &rows->nominal_s(), K_ = &rows->gain();
    A_product_ = &rows->nominal_A_product(), B_product_ = &rows->nominal_B_product();
    Qt_ = &rows->stage_weight(), Qtf_ = &rows->terminal_weight(), R_ = &rows->input_weight();
  }
  diagonal_weights_ = Qt().isDiagonal(S(0)) && Qtf().isDiagonal(S(0)) && R().isDiagonal(S(0));
  qt_diagonal_ = Qt().diagonal();
  qtf_diagonal_ = Qtf().diagonal();
  r_diagonal_ = R().diagonal();
  At_.setZero(n, n);
  Bt_.setZero(n, m);
  At_product_.set(At_);  // sizes their lists (dynamic sizes: update() then allocates nothing)
  Bt_product_.set(Bt_);
  tt_.setZero(n);
  BtBt_.setZero(m, m);
  x_hat_.setZero(n);
  oracle_changed_ = references_changed_ = true;
  have_step_ = factored_ = linear_valid_ = ustar_given_ = false;
  factorizations_ = 0;
  changes_ = drops_ = hot_start_rows_ = batch_rows_ = active_rows_ = active_terminal_rows_ = theta_rounds_ = 0;
  max_violation_ = 0;
  ustar_given_values_.setZero(m, N_);
  ustar_.setZero(m, N_);
  xstar_.setZero(n, N_);
  stages_.resize(N_);
  if constexpr (own_rows) owned_rows_.resize(N_);
  total_rows_ = 0;
  for (int i = 0; i < N_; ++i) {
    Stage& st = stages_[i];
    const embedded::StageView<T>& view = problem.stages[i];
    st.gain.setZero(m, n);
    st.quu.resize(m);
    st.factor_inverse.setIdentity(m, m);
    st.qxu.setZero(n, m);
    st.p_next_tt.setZero(n);
    st.feedforward.setZero(m);
    if constexpr (own_rows) {
      OwnedStageRows& own = owned_rows_[i];
      own.input_rows.assign(map(view.Fu, view.lu, m));
      own.state_rows.assign(map(view.Fx, view.lx, n));
      own.fu = map(view.fu, view.lu, 1).template cast<S>();
      own.fx = map(view.fx, view.lx, 1).template cast<S>();
      st.input_rows = &own.input_rows;
      st.state_rows = &own.state_rows;
      st.fu = own.fu.data();
      st.fx = own.fx.data();
    } else {
      st.input_rows = &rows->input_rows(i);
      st.state_rows = &rows->state_rows(i);
      st.fu = rows->input_rhs(i);
      st.fx = rows->state_rhs(i);
    }
    st.lu = view.lu;
    st.lx = view.lx;
    st.first_row = total_rows_;
    total_rows_ += view.lu + view.lx;
  }
  all_rows_ = total_rows_ + lt_;
  row_stage_.resize(total_rows_);
  residual_rows_.setZero(all_rows_);
  row_inverse_scale_.setZero(all_rows_);  // 1 + |b| first, inverted below
  uniform_stages_ = true;
  for (int i = 0; i < N_; ++i) {
    const Stage& st = stages_[i];
    const int lu = st.lu, lx = st.lx;
    for (int r = 0; r < lu + lx; ++r) row_stage_[st.first_row + r] = i;
    row_inverse_scale_.segment(st.first_row, lu) = S(1) + rhs(st.fu, lu).cwiseAbs().array();
    row_inverse_scale_.segment(st.first_row + lu, lx) = S(1) + rhs(st.fx, lx).cwiseAbs().array();
    uniform_stages_ = uniform_stages_ && lu == stages_[0].lu && lx == stages_[0].lx;
  }
  if constexpr (own_rows) {
    owned_F_xTheta_ = map(problem.F_xTheta, lt_, n).template cast<S>();
    owned_F_theta_ = map(problem.F_theta, lt_, m).template cast<S>();
    owned_f_xTheta_ = map(problem.f_xTheta, lt_, 1).template cast<S>();
    terminal_state_rows_ = &owned_F_xTheta_;
    terminal_theta_rows_ = &owned_F_theta_;
    terminal_rhs_ = owned_f_xTheta_.data();
  } else {
    terminal_state_rows_ = &rows->terminal_state_rows();
    terminal_theta_rows_ = &rows->terminal_theta_rows();
    terminal_rhs_ = rows->terminal_rhs();
  }
  row_inverse_scale_.tail(lt_) = S(1) + f_xTheta().cwiseAbs().array();
  // soft rows in row order (each stage's state rows, then the terminal rows), their weights
  // copied or read in the core
  soft_count_ = problem.terminal_soft.count;
  for (int i = 0; i < N_; ++i) soft_count_ += problem.stages[i].soft_x.count;
  if constexpr (own_rows) {
    owned_soft_rows_.resize(static_cast<std::size_t>(soft_count_));
    owned_l1_.resize(soft_count_);
    owned_l2_.resize(soft_count_);
    int slot = 0;
    const auto add = [&](const embedded::SoftView<T>& soft, int first) {
      for (int r = 0; r < soft.count; ++r, ++slot) {
        owned_soft_rows_[static_cast<std::size_t>(slot)] = first + soft.rows[r];
        owned_l1_[slot] = static_cast<S>(soft.l1[r]);
        owned_l2_[slot] = static_cast<S>(soft.l2[r]);
      }
    };
    for (int i = 0; i < N_; ++i) add(problem.stages[i].soft_x, stages_[i].first_row + stages_[i].lu);
    add(problem.terminal_soft, total_rows_);
    soft_rows_ = owned_soft_rows_.data();
    soft_l1_ = owned_l1_.data();
    soft_l2_ = owned_l2_.data();
    if constexpr (!Cap::fixed) {  // fixed capacities find a slot by a binary search (soft_slot)
      soft_slot_.assign(soft_count_ > 0 ? static_cast<std::size_t>(all_rows_) : 0, -1);
      for (int k = 0; k < soft_count_; ++k) soft_slot_[static_cast<std::size_t>(soft_rows_[k])] = k;
    }
  } else {
    soft_rows_ = rows->soft_rows();
    soft_l1_ = rows->soft_l1();
    soft_l2_ = rows->soft_l2();
  }
  terminal_soft_l1_ = 0;
  for (int k = 0; k < soft_count_; ++k)
    if (is_terminal(soft_rows_[k])) terminal_soft_l1_ = std::max(terminal_soft_l1_, soft_l1_[k]);
  capped_.clear();
  previous_capped_.clear();
  capped_.reserve(soft_count_);
  previous_capped_.reserve(soft_count_);
  theta_ref_.setZero(m);
  theta_shifted_ = false;
  max_slack_ = 0;
  softened_ = false;
  row_threshold_ = S(limits_.row_tolerance) * row_inverse_scale_;
  row_inverse_scale_ = row_inverse_scale_.cwiseInverse();
  // v = (u, theta); at most that many linearly independent rows can be active at once
  const int nv = N_ * m + m;
  v_.setZero(nv);
  v_unc_.setZero(nv);
  result_.c.setZero(m, N_);
  result_.u.setZero(m, N_);
  result_.theta.setZero(m);
  result_.xt.setZero(n, N_);
  result_.xb.setZero(n, N_);
  result_.slack.setZero(soft_count_);
  result_.objective = 0;
  // soft rows beyond their L1 weight (l2 > 0) add a diagonal to S: those can be active beyond nv
  int beyond_rows = 0;
  for (int k = 0; k < soft_count_; ++k) beyond_rows += soft_l2_[k] > 0;
  int q = std::min(std::max(limits_.max_working_set, 0), nv + beyond_rows);
  if constexpr (MaxQ != Eigen::Dynamic) q = std::min(q, MaxQ);
  working_.clear();
  previous_working_.clear();
  working_.reserve(q);
  previous_working_.reserve(q);
  in_working_.assign(all_rows_, 0);
  half_normals_.setZero(nv, q);
  normal_blocks_.setZero(q);
  schur_factor_.setZero(q, q);
  beyond_.assign(q, 0);
  multipliers_.setZero(q);
  unconstrained_residuals_.setZero(q);
  schur_rhs_.setZero(q);
  schur_step_.setZero(q);
  update_.setZero(q);
  half_normal_.setZero(nv);
  half_blocks_ = 0;
  half_step_.setZero(nv);
  direction_.setZero(nv);
  for (MatNN* mat : {&P_, &PA_, &P_next_}) mat->setZero(n, n);
  PB_.setZero(n, m);
  qux_.setZero(m, n);
  quu_.setZero(m, m);
  for (VecN* vec : {&p_, &w_, &xt_, &xb_, &residual_, &next_}) vec->setZero(n);
  for (VecM* vec : {&u_i_, &qu_, &ru_}) vec->setZero(m);
  btbt_llt_.compute(MatMM::Identity(m, m));
  theta_rhs_.setZero(lt_);
  theta_slack_.setZero(lt_);
  theta_rows_.setZero(lt_, m + 1);
  theta_rows_.leftCols(m) = F_theta();
  theta_rows_.col(m).setOnes();
  theta_scaled_.setZero(lt_, m + 1);
  theta_hessian_.setZero(m + 1, m + 1);
  theta_y_.setZero(m + 1);
  theta_gradient_.setZero(m + 1);
  theta_step_.setZero(m + 1);
  theta_llt_.compute(MatY::Identity(m + 1, m + 1));
}

// The learned model of the step is compared with the one in use (At = A + L is the factorisation's
// input, so an unchanged At, Bt, tt needs no new factorisation), and the references likewise.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
template <class T>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::update(const embedded::StepView<T>& step) {
  using lq_detail::map;
  const int n = n_, m = m_;
  x_hat_ = map(step.x_hat, n, 1).template cast<S>();
  P_next_ = A() + map(step.L, n, n).template cast<S>();
  PB_ = B() + map(step.M, n, m).template cast<S>();
  next_ = s() + map(step.t, n, 1).template cast<S>();
  if (!have_step_ || P_next_ != At_ || PB_ != Bt_ || next_ != tt_) {
    At_ = P_next_;
    Bt_ = PB_;
    tt_ = next_;
    At_product_.set(At_);  // 100 comparisons: nothing beside the factorisation that follows
    Bt_product_.set(Bt_);
    oracle_changed_ = true;
  }
  const auto xstar = map(step.xstar, n, N_).template cast<S>();
  if (!have_step_ || xstar_ != xstar) {
    xstar_ = xstar;
    references_changed_ = true;
  }
  const bool given = step.ustar != nullptr;
  if (given != ustar_given_) references_changed_ = true;
  ustar_given_ = given;
  if (given) {
    const auto ustar = map(step.ustar, m, N_).template cast<S>();
    if (ustar_given_values_ != ustar) {
      ustar_given_values_ = ustar;
      references_changed_ = true;
    }
  }
  have_step_ = true;
}

// Backward Riccati recursion of the learned model with the cost of lbmpc-qp.md, V_i(x) = x'P_i x + 2 p_i'x:
// P_N = Qtf, P_i = [i >= 1] Qt + At'P At - Qxu Quu^-1 Qux with Quu = R + Bt'P Bt, Qux = Bt'P At.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::factor() {
  P_ = Qtf();
  S curvature = 0;
  for (int i = N_ - 1; i >= 0; --i) {
    Stage& st = stages_[i];
    PB_.noalias() = P_ * Bt_;
    PA_.noalias() = P_ * At_;
    quu_ = R();
    quu_.noalias() += Bt_.transpose() * PB_;
    qux_.noalias() = PB_.transpose() * At_;
    if (!st.quu.factor(quu_)) return false;
    curvature += quu_.trace();
    st.factor_inverse.setIdentity(m_, m_);
    st.quu.lower_solve_in_place(st.factor_inverse);
    st.gain = qux_;
    st.quu.solve_in_place(st.gain);
    st.gain *= S(-1);
    st.qxu = qux_.transpose();
    st.p_next_tt.noalias() = P_.lazyProduct(tt_);
    P_next_.noalias() = At_.transpose() * PA_;
    P_next_.noalias() += st.qxu * st.gain;
    if (i >= 1) P_next_ += Qt();
    P_ = S(0.5) * (P_next_ + P_next_.transpose());
  }
  // the proximal weight of theta, relative to the curvature of the inputs
  rho_ = S(limits_.theta_regularization) * std::max(curvature / S(N_ * m_), std::numeric_limits<S>::min());
  // A soft terminal row capped at its L1 weight pushes theta by l1 / (2 rho) in v_unc, against the
  // rows on theta alone that hold it: with l1 far above the inputs' curvature those terms cancel
  // to a few digits (1e10 against 1e-9 on the soft quadrotor). rho at least theta_regularization
  // times that weight keeps them at the inputs' scale; the proximal rounds then make theta
  // stationary as before.
  if (terminal_soft_l1_ > 0) rho_ = std::max(rho_, S(limits_.theta_regularization) * terminal_soft_l1_);
  theta_scale_ = S(1) / std::sqrt(rho_);
  ++factorizations_;
  return true;
}

// ustar_i = pinv(Bt)(xstar_i - At xstar_i - tt) by the interior point's own function, so both
// solve the same QP (it allocates only for a rank-deficient Bt, as documented there).
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::steady_inputs() {
  if (ustar_given_)
    ustar_ = ustar_given_values_;
  else
    detail::steady_inputs(At_, Bt_, tt_, xstar_, BtBt_, btbt_llt_, residual_, ustar_);
}

// Every terminal row holds at the current (xb_j, theta) (residuals from terminal_rows()).
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::terminal_rows_hold() const noexcept {
  for (int r = total_rows_; r < all_rows_; ++r)
    if (!(residual_rows_(r) <= row_threshold_(r))) return false;
  return true;
}

// A theta strictly inside {theta : F_theta theta <= g}, g = f_xTheta - F_xTheta xb_j: a few
// barrier Newton steps on max tau s.t. F_theta theta + tau 1 <= g, started strictly feasible from
// the candidate theta (tau below the smallest slack). Stops once tau > 0 and the barrier's gap is
// below half of tau, so theta keeps a margin for the following steps. Gives up (false: the
// terminal rows join the working set, which finds theta whatever the answer here) once tau < 0
// with the gap below a tenth of |tau|: near the central path max tau <= tau + lt mu, so no theta
// is strictly inside. Before that rule an empty set ran all 60 steps, and in float its slacks
// reached zero and the steps turned NaN: 79 % of the soft gust's worst step on the Cortex-M4F.
// The rule only ends a search that has failed; a wrong give-up would cost time, not the answer.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::find_theta() noexcept {
  const int m = m_;
  const Eigen::Index lt = theta_rhs_.size();
  if (lt == 0) return true;
  xb_ = result_.xb.col(j_ - 1);
  product<Into::Assign>(theta_rhs_, F_xTheta(), xb_);
  theta_rhs_ = f_xTheta() - theta_rhs_;
  theta_y_.head(m) = theta_block(v_);
  product<Into::Assign>(theta_slack_, F_theta(), theta_y_.head(m));
  theta_slack_ = theta_rhs_ - theta_slack_;
  theta_y_(m) = theta_slack_.minCoeff() - S(1);
  S mu = std::max(S(1e-12), (theta_slack_.array() - theta_y_(m)).mean());
  const S scale = S(1) + theta_rhs_.cwiseAbs().maxCoeff();
  for (int iteration = 0; iteration < 60; ++iteration) {
    product<Into::Assign>(theta_slack_, theta_rows_, theta_y_);
    theta_slack_ = theta_rhs_ - theta_slack_;  // > 0 throughout
    const S tau = theta_y_(m);
    if (!std::isfinite(tau)) return false;
    if (tau > 0 && (S(lt) * mu <= S(0.5) * tau || tau > S(1e6) * scale)) break;
    if (tau <= 0 && S(lt) * mu <= S(0.1) * -tau) return false;
    if (S(lt) * mu <= std::numeric_limits<S>::epsilon() * scale) break;  // nothing left to gain
    ++theta_search_steps_;
    theta_scaled_ = theta_slack_.cwiseInverse().asDiagonal() * theta_rows_;
    product<Into::Assign>(theta_hessian_, theta_scaled_.transpose(), theta_scaled_);
    theta_hessian_.diagonal().array() += S(1e-12) * (S(1) + theta_hessian_.diagonal().maxCoeff());
    theta_gradient_ = theta_scaled_.colwise().sum().transpose();
    theta_gradient_(m) -= S(1) / mu;
    theta_llt_.compute(theta_hessian_);
    if (theta_llt_.info() != Eigen::Success) return false;
    theta_step_ = -theta_gradient_;
    theta_llt_.solveInPlace(theta_step_);
    // fraction to the boundary: slack - alpha (rows step) stays > 0
    S alpha = 1;
    for (Eigen::Index r = 0; r < lt; ++r) {
      const S ds = theta_rows_.row(r).dot(theta_step_);
      if (ds > 0) alpha = std::min(alpha, S(0.95) * theta_slack_(r) / ds);
    }
    if (!std::isfinite(alpha) || alpha <= 0) return false;
    theta_y_ += alpha * theta_step_;
    mu *= S(0.3);
  }
  if (!(theta_y_(m) > 0) || !theta_y_.allFinite()) return false;
  theta_block(v_) = theta_y_.head(m);
  terminal_rows();
  return true;
}

// Linear terms of the value functions, backward: p_N = -Qtf xstar_{N-1},
// p_i = At'w - [i >= 1] Qt xstar_{i-1} + Qxu k_i with w = P_{i+1} tt + p_{i+1}, and the feedforward
// k_i = -Quu^-1 (Bt'w - R ustar_i).
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::linear_pass() {
  p_.noalias() = Qtf() * xstar_.col(N_ - 1);
  p_ *= S(-1);
  for (int i = N_ - 1; i >= 0; --i) {
    Stage& st = stages_[i];
    w_ = st.p_next_tt + p_;
    Bt_product_.template multiply_vector<true>(Bt_, w_, qu_);
    qu_.noalias() -= R().lazyProduct(ustar_.col(i));
    st.feedforward = -qu_;
    st.quu.solve_in_place(st.feedforward);
    At_product_.template multiply_vector<true>(At_, w_, next_);
    if (i >= 1) next_.noalias() -= Qt().lazyProduct(xstar_.col(i - 1));
    next_.noalias() += st.qxu.lazyProduct(st.feedforward);
    p_ = next_;
  }
}

template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
RiccatiOutcome LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::solve(const VecM* theta) noexcept {
  if (!have_step_) return RiccatiOutcome::NotRun;
  if (oracle_changed_ || !factored_) {
    linear_valid_ = false;
    factored_ = factor();
    if (!factored_) return RiccatiOutcome::NotFinite;
    oracle_changed_ = false;
  }
  // The linear terms depend on the oracle and the references only: with both unchanged since the
  // last solve (a constant reference held), only the forward pass below is left to do.
  if (!linear_valid_ || references_changed_) {
    steady_inputs();
    linear_pass();
    linear_valid_ = true;
    references_changed_ = false;
  }
  unconstrained_inputs();
  // theta_ref: the candidate theta (the last solution's), the centre of the proximal term
  if (theta && theta->allFinite())
    theta_block(v_) = *theta;
  else
    theta_block(v_).setZero();
  v_unc_ = v_;
  theta_ref_ = theta_block(v_);
  theta_shifted_ = false;
  terminal_rows();
  changes_ = drops_ = hot_start_rows_ = batch_rows_ = theta_rounds_ = theta_search_steps_ = 0;
  for (int row : working_) in_working_[row] = kOut;  // the last solve's working set
  for (int row : capped_) in_working_[row] = kOut;   // and its capped rows
  working_.clear();
  capped_.clear();
  terminal_active_ = false;
  RiccatiOutcome outcome = RiccatiOutcome::Solved;
  if (limits_.hot_start && limits_.max_changes > 0 && (!previous_working_.empty() || any_capped(true))) {
    if (!hot_start()) outcome = RiccatiOutcome::NotFinite;
    if (hot_start_rows_ > 0 || any_capped()) evaluate_rows();
  }
  if (outcome == RiccatiOutcome::Solved) outcome = active_set();
  previous_working_.clear();
  previous_capped_.clear();
  if (outcome != RiccatiOutcome::Solved) return outcome;
  previous_working_ = working_;  // capacity reserved at setup: no allocation
  previous_capped_ = capped_;
  active_rows_ = static_cast<int>(working_.size());
  active_terminal_rows_ = 0;
  for (int row : working_) active_terminal_rows_ += is_terminal(row);
  if (!working_.empty() || changes_ > 0) {
    // v_ moved from the unconstrained point: its learned-model trajectory
    xt_ = x_hat_;
    for (int i = 0; i < N_; ++i) {
      u_i_ = u_block(v_, i);
      learned_step();
      result_.xt.col(i) = xt_;
    }
  }
  return finish();
}

template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::evaluate_plan(const TrajU& u, const VecM& theta) noexcept {
  for (int i = 0; i < N_; ++i) u_block(v_, i) = u.col(i);
  theta_block(v_) = theta;
  terminal_active_ = true;  // its terminal rows are evaluated (and counted) too
  evaluate_rows();
  xt_ = x_hat_;
  for (int i = 0; i < N_; ++i) {
    u_i_ = u.col(i);
    learned_step();
    result_.xt.col(i) = xt_;
  }
  (void)finish();  // non-finite numbers show in the result and in max_violation()
}

// u_unc with both trajectories and every stage row, in one pass: u_i = gain_i xt_i + feedforward_i.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::unconstrained_inputs() {
  xt_ = x_hat_;
  xb_ = x_hat_;
  for (int i = 0; i < N_; ++i) {
    const Stage& st = stages_[i];
    u_i_.noalias() = st.gain.lazyProduct(xt_);
    u_i_ += st.feedforward;
    u_block(v_, i) = u_i_;
    learned_step();
    result_.xt.col(i) = xt_;
    stage_rows(st, i);
  }
}

// With u_i_ = u_i and xb_ = xb_i: advances xb_ to xb_{i+1} and writes stage i's rows a'u - b.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::stage_rows(const Stage& st, int i) {
  st.input_rows->residual(u_i_, rhs(st.fu, st.lu), residual_rows_.segment(st.first_row, st.lu));
  A_product_->template multiply_vector<false>(A(), xb_, next_);
  B_product_->template multiply_vector<false>(B(), u_i_, residual_);
  xb_ = next_ + residual_ + s();
  result_.xb.col(i) = xb_;
  st.state_rows->residual(xb_, rhs(st.fx, st.lx), residual_rows_.segment(st.first_row + st.lu, st.lx));
}

// The terminal rows' residuals at (xb_j, theta) of the current point.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::terminal_rows() {
  if (lt_ == 0) return;
  auto out = residual_rows_.segment(total_rows_, lt_);
  product<Into::Assign>(out, F_xTheta(), result_.xb.col(j_ - 1));
  product<Into::Add>(out, F_theta(), theta_block(v_));
  out -= f_xTheta();
}

// Simulates the nominal model with v_ and evaluates every row; returns worst_row().
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
int LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::evaluate_rows() {
  xb_ = x_hat_;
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
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
int LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::worst_row() const {
  int worst = -1;
  S worst_value = 0;
  const int rows = terminal_active_ ? all_rows_ : total_rows_;
  for (int r = 0; r < rows; ++r) {
    if (!(residual_rows_(r) <= row_threshold_(r)) && !in_working_[r]) {  // NaN counts as violated
      const S value = residual_rows_(r) * row_inverse_scale_(r);
      if (worst < 0 || !(value <= worst_value)) {
        worst = r;
        worst_value = std::isnan(value) ? std::numeric_limits<S>::infinity() : value;
      }
    }
  }
  // a capped row (its multiplier at its L1 weight) that the point satisfies strictly: its
  // multiplier must come down (add_rows enters it from its cap)
  for (int r : capped_) {
    if (!(-residual_rows_(r) <= row_threshold_(r))) {
      const S value = -residual_rows_(r) * row_inverse_scale_(r);
      if (worst < 0 || !(value <= worst_value)) {
        worst = r;
        worst_value = std::isnan(value) ? std::numeric_limits<S>::infinity() : value;
      }
    }
  }
  return worst;
}

// The solution of v_ (its trajectories are in result_.xt, result_.xb, theta found):
// c_i = u_i - K xb_i and the cost of lbmpc-qp.md.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
RiccatiOutcome LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::finish() noexcept {
  Result& out = result_;
  out.theta = theta_block(v_);
  S cost = 0;
  for (int i = 0; i < N_; ++i) {
    u_i_ = u_block(v_, i);
    out.u.col(i) = u_i_;
    out.c.col(i) = u_i_;
    if (i == 0)
      out.c.col(i).noalias() -= K() * x_hat_;
    else
      out.c.col(i).noalias() -= K() * out.xb.col(i - 1);
    qu_ = u_i_ - ustar_.col(i);
    residual_ = out.xt.col(i) - xstar_.col(i);
    if (diagonal_weights_) {
      cost += qu_.cwiseAbs2().dot(r_diagonal_);
      cost += residual_.cwiseAbs2().dot(i + 1 < N_ ? qt_diagonal_ : qtf_diagonal_);
    } else {
      ru_.noalias() = R() * qu_;
      cost += qu_.dot(ru_);
      next_.noalias() = (i + 1 < N_ ? Qt() : Qtf()) * residual_;
      cost += residual_.dot(next_);
    }
  }
  if (!std::isfinite(cost) || !out.c.allFinite() || !out.theta.allFinite()) return RiccatiOutcome::NotFinite;
  if (soft_count() == 0) {
    max_violation_ =
        all_rows_ ? static_cast<double>((residual_rows_.array() * row_inverse_scale_.array()).maxCoeff()) : -1.0;
  } else {
    // the soft rows' slacks and penalty; the violation is the hard rows'
    S worst = all_rows_ > soft_count_ ? -std::numeric_limits<S>::infinity() : S(-1), largest = 0, penalty = 0;
    bool softened = false;
    for (int r = 0, next = 0; r < all_rows_; ++r) {  // the soft rows are increasing: skip them in passing
      if (next < soft_count_ && soft_rows_[next] == r) {
        ++next;
        continue;
      }
      worst = std::max(worst, residual_rows_(r) * row_inverse_scale_(r));
    }
    for (int k = 0; k < soft_count_; ++k) {
      const int r = soft_rows_[k];
      const S slack = std::max(residual_rows_(r), S(0));
      out.slack(k) = slack;
      penalty += (soft_l1_[k] + S(0.5) * soft_l2_[k] * slack) * slack;
      largest = std::max(largest, slack);
      softened = softened || slack * row_inverse_scale_(r) > softened_tolerance<S>();
    }
    if (!std::isfinite(penalty)) return RiccatiOutcome::NotFinite;
    cost += penalty;
    max_violation_ = static_cast<double>(worst);
    max_slack_ = static_cast<double>(largest);
    softened_ = softened;
  }
  out.objective = static_cast<double>(cost);
  return RiccatiOutcome::Solved;
}

}  // namespace lbmpc::detail
