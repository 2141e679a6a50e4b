// Condensing of the QP-LBMPC problem (see condensed_qp.hpp for the formulation).
//
// With u_i = K xb_i + c_i the stacked state z = [xt; xb] follows
//   z_{i+1} = Az z_i + Bz c_i + bz,   Az = [At  Bt K; 0  A + B K],   Bz = [Bt; B],   bz = [tt; s],
// so z_i = z0_i + sum_{k<i} Pz[i-1-k] c_k with Pz[d] = Az^d Bz and z0 the free response (c = 0).
// The nominal half of Pz[d] is Pb[d] = (A + B K)^d B, independent of the oracle: the constraint
// matrix is built once. Stage i's cost, with Kb = [0 K] and Ct = [I 0], is
//   (Kb z_i + c_i - u*_i)' R (..) [i < N]  +  (Ct z_i - x*_{i-1})' Q_i (..) [i >= 1],
// i.e. z' Wz_i z + 2 z' Sz c + c' R c + linear terms. The Hessian is accumulated column block by
// column block with the backward recursion V_i = Wz_i Pz[i-1-l] + Az' V_{i+1}, so that
// block (k, l), k >= l, is Bz' V_{k+1} + Sz' Pz[k-1-l] [k > l] + R [k = l]: O(N^2 n^2 m) in all.
#include "lbmpc/condensed_qp.hpp"

#include "detail/checks.hpp"
#include "lbmpc/detail/ipm/steady_input.hpp"

namespace lbmpc {

Error Condenser::setup(const Problem& problem) {
  LBMPC_RETURN_IF_ERROR(problem.validate());
  problem_ = problem;
  const Dimensions& d = problem.dims;
  n_ = d.n;
  m_ = d.m;
  N_ = d.N;
  nw_ = N_ * m_ + m_;
  nc_ = d.total_inequalities();
  row_u_.assign(N_, 0);
  row_x_.assign(N_, 0);
  int row = 0;
  for (int i = 0; i < N_; ++i) {
    row_u_[i] = row;
    row += d.lu[i];
    row_x_[i] = row;
    row += d.lx[i];
  }
  row_terminal_ = row;

  const int nz = 2 * n_;
  Acl_ = problem.A + problem.B * problem.K;
  Pb_.assign(N_, Eigen::MatrixXd::Zero(n_, m_));
  Pb_[0] = problem.B;
  for (int k = 1; k < N_; ++k) Pb_[k] = Acl_ * Pb_[k - 1];
  Az_.setZero(nz, nz);
  Bz_.setZero(nz, m_);
  bz_.setZero(nz);
  Pz_.assign(N_, Eigen::MatrixXd::Zero(nz, m_));
  Wz_.assign(N_ + 1, Eigen::MatrixXd::Zero(nz, nz));
  Sz_.setZero(nz, m_);
  Sz_.bottomRows(n_) = problem.K.transpose() * problem.R;
  const Eigen::MatrixXd KRK = problem.K.transpose() * problem.R * problem.K;
  for (int i = 0; i <= N_; ++i) {
    if (i < N_) Wz_[i].bottomRightCorner(n_, n_) = KRK;
    if (i >= 1) Wz_[i].topLeftCorner(n_, n_) = (i == N_) ? problem.Qtf : problem.Qt;
  }
  V_.setZero(nz, m_);
  Vnext_.setZero(nz, m_);
  tmp_zm_.setZero(nz, m_);
  z0_.setZero(nz, N_ + 1);
  v_.setZero(nz);
  vnext_.setZero(nz);
  qz_.setZero(nz);
  tmp_z_.setZero(nz);
  tmp_u_.setZero(m_);
  tmp_u2_.setZero(m_);
  L_prev_.setZero(n_, n_);
  M_prev_.setZero(n_, m_);
  have_hessian_ = false;
  hessian_changed_ = false;

  H_.setZero(nw_, nw_);
  g_.setZero(nw_);
  b_.setZero(nc_);
  constant_ = 0;
  At_.setZero(n_, n_);
  Bt_.setZero(n_, m_);
  tt_.setZero(n_);
  x_hat_.setZero(n_);
  xstar_.setZero(n_, N_);
  ustar_.setZero(m_, N_);
  BtBt_.setZero(m_, m_);
  BtBt_llt_.compute(Eigen::MatrixXd::Identity(m_, m_));
  z_sim_.setZero(nz, N_ + 1);
  build_constraint_matrix();
  return Error::none();
}

void Condenser::build_constraint_matrix() {
  G_.setZero(nc_, nw_);
  for (int i = 0; i < N_; ++i) {
    const StageConstraints& st = problem_.stages[i];
    const Eigen::MatrixXd FuK = st.Fu * problem_.K;
    for (int k = 0; k < i; ++k) G_.block(row_u_[i], k * m_, st.Fu.rows(), m_) = FuK * Pb_[i - 1 - k];
    G_.block(row_u_[i], i * m_, st.Fu.rows(), m_) = st.Fu;
    for (int k = 0; k <= i; ++k) G_.block(row_x_[i], k * m_, st.Fx.rows(), m_) = st.Fx * Pb_[i - k];
  }
  const TerminalSet& ts = problem_.terminal;
  const int j = problem_.dims.j;
  for (int k = 0; k < j; ++k) G_.block(row_terminal_, k * m_, ts.F_xTheta.rows(), m_) = ts.F_xTheta * Pb_[j - 1 - k];
  G_.block(row_terminal_, N_ * m_, ts.F_theta.rows(), m_) = ts.F_theta;
}

Error Condenser::update(const StepData& step) {
  if (nw_ == 0) return {ErrorCode::NotSetUp, "condenser: update() called before a successful setup()"};
  LBMPC_RETURN_IF_ERROR(step.validate(problem_.dims));
  At_ = problem_.A + step.L;
  Bt_ = problem_.B + step.M;
  tt_ = problem_.s + step.t;
  x_hat_ = step.x_hat;
  xstar_ = step.xstar;
  if (step.has_ustar) {
    ustar_ = step.ustar;
  } else {
    detail::steady_inputs(At_, Bt_, tt_, xstar_, BtBt_, BtBt_llt_, tmp_z_.head(n_), ustar_);
  }
  hessian_changed_ = !have_hessian_ || step.L != L_prev_ || step.M != M_prev_;
  // Stacked system in c (the nominal blocks never change).
  Az_.topLeftCorner(n_, n_) = At_;
  Az_.topRightCorner(n_, n_).noalias() = Bt_ * problem_.K;
  Az_.bottomRightCorner(n_, n_) = Acl_;
  Bz_.topRows(n_) = Bt_;
  Bz_.bottomRows(n_) = problem_.B;
  bz_.head(n_) = tt_;
  bz_.tail(n_) = problem_.s;
  if (hessian_changed_) {
    L_prev_ = step.L;
    M_prev_ = step.M;
    build_hessian();
    have_hessian_ = true;
  }
  build_vectors();
  return Error::none();
}

void Condenser::build_hessian() {
  Pz_[0] = Bz_;
  for (int d = 1; d < N_; ++d) Pz_[d].noalias() = Az_ * Pz_[d - 1];
  for (int l = 0; l < N_; ++l) {
    // V_{N+1} = 0; V_i = Wz_i Pz[i-1-l] + Az' V_{i+1} for i = N .. l+1; block (i-1, l) = Bz' V_i + ...
    Vnext_.setZero();
    for (int i = N_; i >= l + 1; --i) {
      V_.noalias() = Wz_[i] * Pz_[i - 1 - l];
      V_.noalias() += Az_.transpose() * Vnext_;
      const int k = i - 1;  // the block row this V_i closes
      auto block = H_.block(k * m_, l * m_, m_, m_);
      block.noalias() = Bz_.transpose() * V_;
      if (k > l) block.noalias() += Sz_.transpose() * Pz_[k - 1 - l];
      if (k == l) block += problem_.R;
      Vnext_.swap(V_);
    }
  }
  // Symmetrise from the lower blocks and scale: f = w' Hh w + ...  =>  H = 2 Hh.
  for (int l = 0; l < N_; ++l)
    for (int k = l + 1; k < N_; ++k)
      H_.block(l * m_, k * m_, m_, m_) = H_.block(k * m_, l * m_, m_, m_).transpose();
  H_.topLeftCorner(N_ * m_, N_ * m_) *= 2.0;
  for (int l = 0; l < N_; ++l) {  // exact symmetry of the diagonal blocks
    auto block = H_.block(l * m_, l * m_, m_, m_);
    for (int a = 0; a < m_; ++a)
      for (int c = a + 1; c < m_; ++c) block(a, c) = block(c, a) = 0.5 * (block(a, c) + block(c, a));
  }
}

void Condenser::build_vectors() {
  // Free response and its cost.
  z0_.col(0).head(n_) = x_hat_;
  z0_.col(0).tail(n_) = x_hat_;
  for (int i = 0; i < N_; ++i) {
    z0_.col(i + 1).noalias() = Az_ * z0_.col(i);
    z0_.col(i + 1) += bz_;
  }
  constant_ = 0;
  // Backward: v_i = qz_i + Az' v_{i+1}; g_k = 2 (qc_k + Bz' v_{k+1}).
  vnext_.setZero();
  for (int i = N_; i >= 0; --i) {
    qz_.setZero();
    if (i >= 1) {
      const Eigen::MatrixXd& Q = (i == N_) ? problem_.Qtf : problem_.Qt;
      auto ex = tmp_z_.head(n_);
      ex = z0_.col(i).head(n_) - xstar_.col(i - 1);
      qz_.head(n_).noalias() = Q * ex;
      constant_ += ex.dot(qz_.head(n_));
    }
    if (i < N_) {
      tmp_u_.noalias() = problem_.K * z0_.col(i).tail(n_);
      tmp_u_ -= ustar_.col(i);  // e_u at c = 0
      tmp_u2_.noalias() = problem_.R * tmp_u_;
      constant_ += tmp_u_.dot(tmp_u2_);
      qz_.tail(n_).noalias() += problem_.K.transpose() * tmp_u2_;
      // g_i = 2 (R e_u + Bz' v_{i+1})
      auto gi = g_.segment(i * m_, m_);
      gi = tmp_u2_;
      gi.noalias() += Bz_.transpose() * vnext_;
      gi *= 2.0;
    }
    v_ = qz_;
    v_.noalias() += Az_.transpose() * vnext_;
    vnext_.swap(v_);
  }
  g_.tail(m_).setZero();

  // Right-hand sides: b = f - F (free response).
  for (int i = 0; i < N_; ++i) {
    const StageConstraints& st = problem_.stages[i];
    const auto xb_i = z0_.col(i).tail(n_);
    const auto xb_next = z0_.col(i + 1).tail(n_);
    tmp_u_.noalias() = problem_.K * xb_i;
    auto bu = b_.segment(row_u_[i], st.Fu.rows());
    bu = st.fu;
    bu.noalias() -= st.Fu * tmp_u_;
    auto bx = b_.segment(row_x_[i], st.Fx.rows());
    bx = st.fx;
    bx.noalias() -= st.Fx * xb_next;
  }
  const TerminalSet& ts = problem_.terminal;
  auto bt = b_.segment(row_terminal_, ts.F_xTheta.rows());
  bt = ts.f_xTheta;
  bt.noalias() -= ts.F_xTheta * z0_.col(problem_.dims.j).tail(n_);
}

void Condenser::expand(const Eigen::VectorXd& w, Solution& solution) const {
  // Simulate both models with u = K xb + c; the objective from its definition.
  z_sim_.col(0).head(n_) = x_hat_;
  z_sim_.col(0).tail(n_) = x_hat_;
  double f = 0;
  for (int i = 0; i < N_; ++i) {
    auto u = solution.u.col(i);
    u = w.segment(i * m_, m_);
    u.noalias() += problem_.K * z_sim_.col(i).tail(n_);
    solution.c.col(i) = w.segment(i * m_, m_);
    z_sim_.col(i + 1).head(n_) = tt_;
    z_sim_.col(i + 1).head(n_).noalias() += At_ * z_sim_.col(i).head(n_);
    z_sim_.col(i + 1).head(n_).noalias() += Bt_ * u;
    z_sim_.col(i + 1).tail(n_) = problem_.s;
    z_sim_.col(i + 1).tail(n_).noalias() += problem_.A * z_sim_.col(i).tail(n_);
    z_sim_.col(i + 1).tail(n_).noalias() += problem_.B * u;
    solution.xt.col(i) = z_sim_.col(i + 1).head(n_);
    solution.xb.col(i) = z_sim_.col(i + 1).tail(n_);
    for (int a = 0; a < m_; ++a) {
      for (int c = 0; c < m_; ++c)
        f += (u(a) - ustar_(a, i)) * problem_.R(a, c) * (u(c) - ustar_(c, i));
    }
    const Eigen::MatrixXd& Q = (i == N_ - 1) ? problem_.Qtf : problem_.Qt;
    for (int a = 0; a < n_; ++a) {
      const double ea = solution.xt(a, i) - xstar_(a, i);
      for (int c = 0; c < n_; ++c) f += ea * Q(a, c) * (solution.xt(c, i) - xstar_(c, i));
    }
  }
  solution.theta = w.tail(m_);
  solution.objective = f;
}

}  // namespace lbmpc
