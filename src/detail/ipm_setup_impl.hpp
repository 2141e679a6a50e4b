#pragma once
// Setup (all allocation happens here) and per-step update of the interior-point engine.
#include <algorithm>

#include "detail/ipm_engine.hpp"
#include "detail/steady_input.hpp"

namespace lbmpc::detail {

template <int NX, int NU>
IpmEngine<NX, NU>::IpmEngine(const Problem& p, const IpmSettings& new_settings) {
  settings = new_settings;
  const Dimensions& d = p.dims;
  n_ = d.n;
  m_ = d.m;
  N_ = d.N;
  n2_ = 2 * n_;
  j_ = d.j;
  nc_ = d.total_inequalities();
  A_ = p.A;
  B_ = p.B;
  s_nominal_ = p.s;
  K_ = p.K;
  Qt_ = p.Qt;
  Qtf_ = p.Qtf;
  R_ = p.R;
  H2Q_ = 2.0 * Qt_;
  H2Qf_ = 2.0 * Qtf_;
  H2R_ = 2.0 * R_;
  lu_ = d.lu;
  lx_ = d.lx;
  lt_ = d.lt;
  Fu_.resize(N_);
  Fx_.resize(N_);
  off_u_.resize(N_);
  off_x_.resize(N_);
  h_.resize(nc_);
  int off = 0;
  for (int k = 0; k < N_; ++k) {
    Fu_[k].assign(p.stages[k].Fu);
    Fx_[k].assign(p.stages[k].Fx);
    off_u_[k] = off;
    h_.segment(off, lu_[k]) = p.stages[k].fu;
    off += lu_[k];
    off_x_[k] = off;
    h_.segment(off, lx_[k]) = p.stages[k].fx;
    off += lx_[k];
  }
  off_t_ = off;
  F_xTheta_ = p.terminal.F_xTheta;
  F_theta_ = p.terminal.F_theta;
  h_.segment(off_t_, lt_) = p.terminal.f_xTheta;

  At_.setZero(n_, n_);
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
  s_.setZero(nc_);
  lam_.setZero(nc_);
  prev_u_.setZero(m_, N_);
  prev_pi_.setZero(n2_, N_ + 1);
  prev_theta_.setZero(m_);
  prev_lam_.setZero(nc_);
  best_u_.setZero(m_, N_);
  best_pi_.setZero(n2_, N_ + 1);
  best_theta_.setZero(m_);
  best_s_.setZero(nc_);
  best_lam_.setZero(nc_);

  ru_.setZero(m_, N_);
  rz_.setZero(n2_, N_ + 1);
  rtheta_.setZero(m_);
  rin_.setZero(nc_);
  rc_.setZero(nc_);
  v_.setZero(nc_);
  d_.setZero(nc_);

  P_.assign(N_ + 1, MatZZ::Zero(n2_, n2_));
  Qb_.assign(N_ + 1, MatNN::Zero(n_, n_));
  Kfb_.assign(N_, MatUZ::Zero(m_, n2_));
  Ktheta_.assign(N_, MatUU::Zero(m_, m_));
  Ztheta_.assign(N_ + 1, MatZU::Zero(n2_, m_));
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
  scratch_tu_.setZero(lt_, m_);
  scratch_tx_.setZero(lt_, n_);
  Kff_.setZero(m_, N_);
  rut_.setZero(m_, N_);
  rzt_.setZero(n2_, N_ + 1);
  rthetat_.setZero(m_);
  rbar_.setZero(m_);
  tmp_u_.setZero(m_);
  p_.setZero(n2_);
  p_prev_.setZero(n2_);
  tmp_z_.setZero(n2_);
  tmp_c_.setZero(nc_);
  resize_direction(aff_);
  resize_direction(cor_);

  solution_.c.setZero(m_, N_);
  solution_.u.setZero(m_, N_);
  solution_.theta.setZero(m_);
  solution_.xt.setZero(n_, N_);
  solution_.xb.setZero(n_, N_);
  solution_.objective = 0;
  info_ = SolveInfo{};
}

template <int NX, int NU>
void IpmEngine<NX, NU>::resize_direction(Direction& dir) const {
  dir.du.setZero(m_, N_);
  dir.dz.setZero(n2_, N_ + 1);
  dir.dpi.setZero(n2_, N_ + 1);
  dir.dtheta.setZero(m_);
  dir.ds.setZero(nc_);
  dir.dlam.setZero(nc_);
}

template <int NX, int NU>
Error IpmEngine<NX, NU>::update(const StepData& step) {
  At_ = A_ + step.L;
  Bt_ = B_ + step.M;
  Bbar_.template topRows<NX>(n_) = Bt_;
  Bbar_.template bottomRows<NX>(n_) = B_;
  xt(bbar_) = s_nominal_ + step.t;
  xb(bbar_) = s_nominal_;
  xt(z_.col(0)) = step.x_hat;
  xb(z_.col(0)) = step.x_hat;
  xstar_ = step.xstar;
  if (step.has_ustar) {
    ustar_ = step.ustar;
  } else {
    steady_inputs(At_, Bt_, xt(bbar_), xstar_, BtBt_, BtBt_llt_, xt(tmp_z_), ustar_);
  }
  // Cost sum (u - u*)' R (u - u*) + (xt - x*)' Q (xt - x*): Hessians 2R, 2Q, gradients below.
  gu_.noalias() = -H2R_ * ustar_;
  objective_constant_ = 0;
  for (int k = 0; k < N_; ++k) {
    const MatNN& H = (k == N_ - 1) ? H2Qf_ : H2Q_;
    xt(gz_.col(k + 1)).noalias() = -H * xstar_.col(k);
    objective_constant_ -= 0.5 * gu_.col(k).dot(ustar_.col(k));
    objective_constant_ -= 0.5 * xt(gz_.col(k + 1)).dot(xstar_.col(k));
  }
  primal_scale_ = 1.0 + std::max({h_.cwiseAbs().maxCoeff(), bbar_.cwiseAbs().maxCoeff(),
                                  z_.col(0).cwiseAbs().maxCoeff()});
  dual_scale_ = 1.0 + std::max(gu_.cwiseAbs().maxCoeff(), gz_.cwiseAbs().maxCoeff());
  have_step_ = true;
  info_ = SolveInfo{};
  return Error::none();
}

}  // namespace lbmpc::detail
