#pragma once
// Setup (all allocation happens here) and per-step update of the interior-point engine.
#include <algorithm>

#include "lbmpc/detail/ipm/core.hpp"
#include "lbmpc/detail/ipm/steady_input.hpp"

namespace lbmpc::detail {

namespace ipm_detail {
// A column-major array of the caller as an Eigen matrix (no copy).
template <class T>
auto view(const T* data, int rows, int cols) {
  return Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>(data, rows, cols);
}
}  // namespace ipm_detail

template <class S, int NX, int NU, class Cap>
template <class T>
void IpmCore<S, NX, NU, Cap>::setup(const embedded::ProblemView<T>& p, const IpmSettings& new_settings) {
  using ipm_detail::view;
  settings = new_settings;
  have_previous = false;
  have_certificate = false;
  have_step_ = false;
  n_ = p.n;
  m_ = p.m;
  N_ = p.N;
  n2_ = 2 * n_;
  j_ = p.j;
  lt_ = p.lt;
  A_ = view(p.A, n_, n_).template cast<S>();
  nominal_A_.set(A_);
  A_transpose_ = A_.transpose();
  T21_.setZero(n_, n_);
  B_ = view(p.B, n_, m_).template cast<S>();
  nominal_B_.set(B_);
  learned_A_.set(A_);  // sized here (update() lists At's nonzeros into the same storage)
  learned_B_.set(B_);
  s_nominal_ = view(p.s, n_, 1).template cast<S>();
  K_ = view(p.K, m_, n_).template cast<S>();
  Qt_ = view(p.Qt, n_, n_).template cast<S>();
  Qtf_ = view(p.Qtf, n_, n_).template cast<S>();
  R_ = view(p.R, m_, m_).template cast<S>();
  H2Q_ = S(2) * Qt_;
  H2Qf_ = S(2) * Qtf_;
  H2R_ = S(2) * R_;
  cost_curvature_ = std::max(H2R_.diagonal().maxCoeff(), H2Q_.diagonal().maxCoeff());
  lu_.resize(N_);
  lx_.resize(N_);
  nc_ = lt_;
  for (int k = 0; k < N_; ++k) {
    lu_[k] = p.stages[k].lu;
    lx_[k] = p.stages[k].lx;
    nc_ += lu_[k] + lx_[k];
  }
  Fu_.resize(N_);
  Fx_.resize(N_);
  off_u_.resize(N_);
  off_x_.resize(N_);
  ns_ = p.terminal_soft.count;
  for (int k = 0; k < N_; ++k) ns_ += p.stages[k].soft_x.count;
  nt_ = nc_ + ns_;
  h_.resize(nt_);
  int off = 0;
  for (int k = 0; k < N_; ++k) {
    const embedded::StageView<T>& st = p.stages[k];
    Fu_[k].assign(view(st.Fu, lu_[k], m_));
    Fx_[k].assign(view(st.Fx, lx_[k], n_));
    off_u_[k] = off;
    h_.segment(off, lu_[k]) = view(st.fu, lu_[k], 1).template cast<S>();
    off += lu_[k];
    off_x_[k] = off;
    h_.segment(off, lx_[k]) = view(st.fx, lx_[k], 1).template cast<S>();
    off += lx_[k];
  }
  off_t_ = off;
  F_xTheta_ = view(p.F_xTheta, lt_, n_).template cast<S>();
  F_theta_ = view(p.F_theta, lt_, m_).template cast<S>();
  h_.segment(off_t_, lt_) = view(p.f_xTheta, lt_, 1).template cast<S>();
  // soft rows in row order: each stage's state rows, then the terminal rows (validated: in range,
  // increasing, weights >= 0 and not both 0)
  soft_row_.resize(ns_);
  soft_l1_.resize(ns_);
  soft_l2_.resize(ns_);
  uniform_soft_ = true;
  int slot = 0;
  const auto add_soft = [&](const embedded::SoftView<T>& soft, int first_row) {
    for (int r = 0; r < soft.count; ++r, ++slot) {
      soft_row_[slot] = first_row + soft.rows[r];
      soft_l1_[slot] = static_cast<S>(soft.l1[r]);
      soft_l2_[slot] = static_cast<S>(soft.l2[r]);
    }
  };
  for (int k = 0; k < N_; ++k) {
    const embedded::SoftView<T>& soft = p.stages[k].soft_x;
    add_soft(soft, off_x_[k]);
    const embedded::SoftView<T>& first = p.stages[0].soft_x;
    bool same = soft.count == first.count && lx_[k] == lx_[0];
    for (int r = 0; same && r < soft.count; ++r)
      same = soft.rows[r] == first.rows[r] && soft.l1[r] == first.l1[r] && soft.l2[r] == first.l2[r];
    uniform_soft_ = uniform_soft_ && same;
  }
  stage_soft_ = slot;
  soft_per_stage_ = N_ > 0 ? p.stages[0].soft_x.count : 0;
  add_soft(p.terminal_soft, off_t_);
  h_.tail(ns_).setZero();

  At_.setZero(n_, n_);
  At_transpose_.setZero(n_, n_);
  Bt_.setZero(n_, m_);
  Bbar_.setZero(n2_, m_);
  bbar_.setZero(n2_);
  BtBt_.setZero(m_, m_);
  BtBt_llt_.compute(MatUU::Identity(m_, m_));  // sizes its storage (and sets its status)
  ustar_.setZero(m_, N_);
  gu_.setZero(m_, N_);
  gz_.setZero(n2_, N_ + 1);
  xstar_.setZero(n_, N_);

  u_.setZero(m_, N_);
  z_.setZero(n2_, N_ + 1);
  pi_.setZero(n2_, N_ + 1);
  theta_.setZero(m_);
  s_.setZero(nt_);
  lam_.setZero(nt_);
  prev_u_.setZero(m_, N_);
  prev_pi_.setZero(n2_, N_ + 1);
  prev_theta_.setZero(m_);
  prev_lam_.setZero(nt_);
  prev_sigma_.setZero(ns_);
  best_u_.setZero(m_, N_);
  best_pi_.setZero(n2_, N_ + 1);
  best_theta_.setZero(m_);
  best_s_.setZero(nt_);
  best_lam_.setZero(nt_);
  if constexpr (kPolishes) {
    polish_lam_.setZero(nt_);
    polish_kind_.assign(nc_, 0);
  }

  ru_.setZero(m_, N_);
  rz_.setZero(n2_, N_ + 1);
  rtheta_.setZero(m_);
  rin_.setZero(nt_);
  rc_.setZero(nt_);
  v_.setZero(nt_);
  d_.setZero(nt_);
  rsig_.setZero(ns_);

  // (resize + setZero rather than assign(count, Zero(..)): the latter builds a temporary of the
  // element type on the stack, too large at fixed sizes for small stacks.)
  for (auto& x : P_) x.setZero(n2_, n2_);
  terminal_gram_.setZero(n_, n_);
  Kfb_transpose_.resize(N_);
  for (auto& x : Kfb_transpose_) x.setZero(n2_, m_);
  Ktheta_.resize(N_);
  for (auto& x : Ktheta_) x.setZero(m_, m_);
  Rbar_chol_.resize(N_);
  for (auto& c : Rbar_chol_) c.resize(m_);
  Htt_.setZero(m_, m_);
  Rbar_.setZero(m_, m_);
  Y_.setZero(m_, m_);
  W_.setZero(m_, m_);
  Hxt_.setZero(n_, m_);
  W_chol_.resize(m_);
  T_.setZero(n2_, n2_);
  PB_.setZero(n2_, m_);
  Ptheta_.setZero(n2_, m_);
  Ptheta_prev_.setZero(n2_, m_);
  Sbar_.setZero(m_, n2_);
  terminal_column_.setZero(lt_);
  Kff_.setZero(m_, N_);
  rut_.setZero(m_, N_);
  rzt_.setZero(n2_, N_ + 1);
  rthetat_.setZero(m_);
  ptheta_.setZero(m_);
  eu_.setZero(m_, N_);
  ez_.setZero(n2_, N_ + 1);
  etheta_.setZero(m_);
  rbar_.setZero(m_);
  tmp_u_.setZero(m_);
  p_.setZero(n2_);
  p_prev_.setZero(n2_);
  tmp_z_.setZero(n2_);
  tmp_c_.setZero(nt_);
  resize_direction(aff_);
  resize_direction(cor_);

  result_.c.setZero(m_, N_);
  result_.u.setZero(m_, N_);
  result_.theta.setZero(m_);
  result_.xt.setZero(n_, N_);
  result_.xb.setZero(n_, N_);
  result_.slack.setZero(ns_);
  result_.objective = 0;
  info_ = SolveInfo{};
}

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::resize_direction(Direction& dir) const {
  dir.du.setZero(m_, N_);
  dir.dz.setZero(n2_, N_ + 1);
  dir.dpi.setZero(n2_, N_ + 1);
  dir.dtheta.setZero(m_);
  dir.ds.setZero(nt_);
  dir.dlam.setZero(nt_);
}

template <class S, int NX, int NU, class Cap>
template <class T>
void IpmCore<S, NX, NU, Cap>::update(const embedded::StepView<T>& step) {
  using ipm_detail::view;
  At_ = A_ + view(step.L, n_, n_).template cast<S>();
  At_transpose_ = At_.transpose();
  Bt_ = B_ + view(step.M, n_, m_).template cast<S>();
  learned_A_.set(At_);
  learned_B_.set(Bt_);
  Bbar_.template topRows<NX>(n_) = Bt_;
  Bbar_.template bottomRows<NX>(n_) = B_;
  xt(bbar_) = s_nominal_ + view(step.t, n_, 1).template cast<S>();
  xb(bbar_) = s_nominal_;
  xt(z_.col(0)) = view(step.x_hat, n_, 1).template cast<S>();
  xb(z_.col(0)) = view(step.x_hat, n_, 1).template cast<S>();
  xstar_ = view(step.xstar, n_, N_).template cast<S>();
  if (step.ustar != nullptr) {
    ustar_ = view(step.ustar, m_, N_).template cast<S>();
  } else {
    steady_inputs(At_, Bt_, xt(bbar_), xstar_, BtBt_, BtBt_llt_, xt(tmp_z_), ustar_);
  }
  // Cost sum (u - u*)' R (u - u*) + (xt - x*)' Q (xt - x*): Hessians 2R, 2Q, gradients below.
  gu_.noalias() = -H2R_ * ustar_;
  objective_constant_ = 0;
  for (int k = 0; k < N_; ++k) {
    const MatNN& H = (k == N_ - 1) ? H2Qf_ : H2Q_;
    xt(gz_.col(k + 1)).noalias() = -H * xstar_.col(k);
    objective_constant_ -= S(0.5) * gu_.col(k).dot(ustar_.col(k));
    objective_constant_ -= S(0.5) * xt(gz_.col(k + 1)).dot(xstar_.col(k));
  }
  primal_scale_ = S(1) + std::max({h_.size() ? h_.cwiseAbs().maxCoeff() : S(0), bbar_.cwiseAbs().maxCoeff(),
                                   z_.col(0).cwiseAbs().maxCoeff()});
  dual_scale_ = S(1) + std::max(gu_.cwiseAbs().maxCoeff(), gz_.cwiseAbs().maxCoeff());
  if (ns_ > 0) dual_scale_ = std::max(dual_scale_, S(1) + soft_l1_.cwiseAbs().maxCoeff());  // sigma's gradient
  have_step_ = true;
  info_ = SolveInfo{};
}

}  // namespace lbmpc::detail
