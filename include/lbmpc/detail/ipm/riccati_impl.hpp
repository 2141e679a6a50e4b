#pragma once
// The Newton system of one interior-point iteration, solved by a Riccati recursion over the stages
// with theta eliminated by a Schur complement at the terminal stage j. Nothing here allocates:
// every temporary is a member sized at setup.
#include <algorithm>
#include <limits>

#include "lbmpc/detail/ipm/core.hpp"

namespace lbmpc::detail {

namespace ipm_detail {
// The factorisation's block products, dst = l r, dst += l r or dst -= l r. Eigen multiplies fixed
// sizes whose dimensions add up to 20 or more (10 x 10 by 10 x 10, 20 x 3 by 3 x 20) with its
// general gemm, packing both operands into buffers first, which at these sizes costs about as
// much as the arithmetic: the coefficient-based product, unrolled and vectorised, took a 10 x 10
// product from 190 to 85 ns (x86-64, SSE2, g++ 12 -O3). For run-time sizes it is slower (n = 10:
// 295 against 207 ns), so dynamic sizes keep gemm.
template <class L, class R>
constexpr bool kFixedProduct = L::RowsAtCompileTime != Eigen::Dynamic && L::ColsAtCompileTime != Eigen::Dynamic &&
                               R::ColsAtCompileTime != Eigen::Dynamic;
template <class Dst, class L, class R>
void assign_product(Dst&& dst, const L& l, const R& r) {
  if constexpr (kFixedProduct<L, R>)
    dst.noalias() = l.lazyProduct(r);
  else
    dst.noalias() = l * r;
}
template <class Dst, class L, class R>
void add_product(Dst&& dst, const L& l, const R& r) {
  if constexpr (kFixedProduct<L, R>)
    dst.noalias() += l.lazyProduct(r);
  else
    dst.noalias() += l * r;
}
template <class Dst, class L, class R>
void subtract_product(Dst&& dst, const L& l, const R& r) {
  if constexpr (kFixedProduct<L, R>)
    dst.noalias() -= l.lazyProduct(r);
  else
    dst.noalias() -= l * r;
}
// dst += l r for a symmetric n x n product added to a symmetric dst (Size: n at compile time, or
// Dynamic): only the columns left of the middle and the lower-right quarter are computed, and the
// upper-right block is mirrored from the lower-left, 750 multiplications instead of 1000 at n = 10.
template <int Size, class Dst, class L, class R>
void add_symmetric_product(Dst&& dst, const L& l, const R& r, int n) {
  constexpr int kLeft = Size == Eigen::Dynamic ? Eigen::Dynamic : Size / 2;
  constexpr int kRight = Size == Eigen::Dynamic ? Eigen::Dynamic : Size - Size / 2;
  const int left = n / 2, right = n - left;
  add_product(dst.template leftCols<kLeft>(left), l, r.template leftCols<kLeft>(left));
  add_product(dst.template bottomRightCorner<kRight, kRight>(right, right), l.template bottomRows<kRight>(right),
              r.template rightCols<kRight>(right));
  dst.template topRightCorner<kLeft, kRight>(left, right) =
      dst.template bottomLeftCorner<kRight, kLeft>(right, left).transpose();
}
}  // namespace ipm_detail

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::apply_G(const TrajU& u, const TrajZ& z, const VecU& theta, Vec& out) const {
  for (int k = 0; k < N_; ++k) {
    Fu_[k].multiply(u.col(k), out.segment(off_u_[k], lu_[k]));
    Fx_[k].multiply(xb(z.col(k + 1)), out.segment(off_x_[k], lx_[k]));
  }
  auto term = out.segment(off_t_, lt_);
  term.noalias() = F_xTheta_ * xb(z.col(j_));
  term.noalias() += F_theta_ * theta;
}

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::apply_sigma(const Vec& sigma_source, Vec& out) const {
  for (int k = 0; k < ns_; ++k) {
    const S sigma = sigma_source[nc_ + k];
    out[soft_row_[k]] -= sigma;
    out[nc_ + k] = -sigma;
  }
}

// Barrier weights of the soft rows with their slack sigma eliminated (solve_newton): sigma's
// curvature is T = l2 + d_r + d_b (d_r = lambda / s of the row, d_b = nu / sigma of its bound), and
// the row's weight in the Riccati recursion becomes d_r (l2 + d_b) / T, between 0 (a violated row
// of L1 weight only: its multiplier is fixed at l1) and d_r (sigma pinned at 0 by its bound). The
// row's own d_r = lambda / s is recomputed where the multipliers need it (nothing is stored per
// soft row). The form avoids the cancellation of d_r - d_r^2 / T.
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::soften_weights() {
  for (int k = 0; k < ns_; ++k) {
    const int r = soft_row_[k];
    const S bound = soft_l2_[k] + d_[nc_ + k];
    d_[r] = d_[r] * (bound / (bound + d_[r]));
  }
}

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::apply_Gt(const Vec& y, TrajU& out_u, TrajZ& out_z, VecU& out_theta) const {
  for (int k = 0; k < N_; ++k) {
    Fu_[k].add_transpose(y.segment(off_u_[k], lu_[k]), out_u.col(k));
    Fx_[k].add_transpose(y.segment(off_x_[k], lx_[k]), xb(out_z.col(k + 1)));
  }
  const auto yt = y.segment(off_t_, lt_);
  xb(out_z.col(j_)).noalias() += F_xTheta_.transpose() * yt;
  out_theta.noalias() += F_theta_.transpose() * yt;
}

// First regularisation tried (relative): the setting, but at least a few units of rounding of the
// scalar, below which adding it to the diagonal changes nothing.
template <class S, int NX, int NU, class Cap>
S IpmCore<S, NX, NU, Cap>::first_regularization() const {
  return std::max(static_cast<S>(settings.regularization), std::max(S(1e-14), S(16) * std::numeric_limits<S>::epsilon()));
}

// q += Qb_k, the barrier block of xb_k: Fx' D Fx of the stage's rows (k = 1..N), and the terminal
// rows' F_xTheta' D F_xTheta at k = j (terminal_gram_, built by factor()).
template <class S, int NX, int NU, class Cap>
template <class Q>
void IpmCore<S, NX, NU, Cap>::add_barrier_block(int k, Q&& q) const {
  Fx_[k - 1].add_weighted_gram(d_.segment(off_x_[k - 1], lx_[k - 1]), q);
  if (k == j_) q += terminal_gram_;
}

// out -= Qb_k x without the block: the stage's rows F x, weighted, back through F' (O(rows) for
// box rows, against n^2 for the dense block), in tmp_c_'s slots of the rows (free until
// solve_newton's apply_G overwrites them).
template <class S, int NX, int NU, class Cap>
template <class X, class Out>
void IpmCore<S, NX, NU, Cap>::subtract_barrier_block(int k, const X& x, Out&& out) {
  auto rows = tmp_c_.segment(off_x_[k - 1], lx_[k - 1]);
  Fx_[k - 1].multiply(x, rows);
  rows = -d_.segment(off_x_[k - 1], lx_[k - 1]).cwiseProduct(rows);
  Fx_[k - 1].add_transpose(rows, out);
  if (k == j_) out.noalias() -= terminal_gram_.lazyProduct(x);
}

// Backward Riccati recursion with barrier weights d_ = lambda / s. Returns false when a stage
// input matrix is not positive definite (impossible in exact arithmetic: R is SPD).
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::factor() {
  // Stage Hessians of z_k are blkdiag(2Q, Qb_k) with the barrier block Qb_k = Fx' D Fx (+ the
  // terminal rows' at z_j), added where P_k is built: no stage stores it (800 bytes a stage in
  // double at n = 10, and a pass over the horizon).
  // The terminal rows' Htt = F_theta' D F_theta, Hxt = F_xTheta' D F_theta and their share of
  // Qb_j, F_xTheta' D F_xTheta, one column of D F at a time (in terminal_column_): no scratch copy
  // of D F (1.9 KB of a fixed-size solver in float at the quadrotor's 36 rows), and products that
  // keep their sums in registers (a rank-one update a row cost a Cortex-M4F 8 % more per solve).
  const auto dt = d_.segment(off_t_, lt_);
  for (int c = 0; c < m_; ++c) {
    terminal_column_ = dt.cwiseProduct(F_theta_.col(c));
    Htt_.col(c).noalias() = F_theta_.transpose() * terminal_column_;
    Hxt_.col(c).noalias() = F_xTheta_.transpose() * terminal_column_;
  }
  for (int c = 0; c < n_; ++c) {
    terminal_column_ = dt.cwiseProduct(F_xTheta_.col(c));
    terminal_gram_.col(c).noalias() = F_xTheta_.transpose() * terminal_column_;
  }

  using ipm_detail::add_product;
  using ipm_detail::assign_product;
  using ipm_detail::subtract_product;
  // The oracle corrects a few entries of A and B in general (the quadrotor's: 4 of A, 3 of B), so
  // the learned At, Bt are about as sparse as A and B: their products then go over the nonzeros
  // that update() listed (the paper's quadrotor: 25 of At's 100 entries), each dense if it is
  // more than half full.
  const bool sparse_At = learned_A_.sparse(), sparse_Bt = learned_B_.sparse();
  MatZZ& PN = P_[N_ % 2];
  PN.setZero();
  PN.template topLeftCorner<NX, NX>(n_, n_) = H2Qf_;
  add_barrier_block(N_, PN.template bottomRightCorner<NX, NX>(n_, n_));
  for (int k = N_ - 1; k >= 0; --k) {
    const MatZZ& P = P_[(k + 1) % 2];
    // input block 2R + Fu' D Fu + Bbar' P Bbar; coupling Sbar = Bbar' P Abar, Abar = blkdiag(At, A)
    Rbar_ = H2R_;
    Fu_[k].add_weighted_gram(d_.segment(off_u_[k], lu_[k]), Rbar_);
    // P Bbar, Bbar = [Bt; B]
    if (sparse_Bt)
      learned_B_.right_multiply(P.template leftCols<NX>(n_), Bt_, PB_);
    else
      assign_product(PB_, P.template leftCols<NX>(n_), Bt_);
    nominal_B_.add_right_multiply(P.template rightCols<NX>(n_), B_, PB_);
    add_product(Rbar_, Bbar_.transpose(), PB_);
    // Sbar's learned half PB_t' At: over At's nonzeros, or as (At' PB_t)' in column form
    if (sparse_At)
      learned_A_.right_multiply(PB_.template topRows<NX>(n_).transpose(), At_, Sbar_.template leftCols<NX>(n_));
    else
      assign_product(Sbar_.template leftCols<NX>(n_).transpose(), At_transpose_, PB_.template topRows<NX>(n_));
    nominal_A_.right_multiply(PB_.template bottomRows<NX>(n_).transpose(), A_, Sbar_.template rightCols<NX>(n_));
    // Rbar is SPD in exact arithmetic (R is); barrier terms of strongly active rows grow without
    // bound as mu -> 0 and rounding can then break the factorisation: only then is the step
    // regularised (the residuals stay those of the QP).
    SmallCholesky<S, NU>& chol = Rbar_chol_[k];
    if (!chol.factor(Rbar_)) {
      const S scale = Rbar_.diagonal().cwiseAbs().maxCoeff();
      bool ok = false;
      for (S delta = first_regularization() * scale; !ok && delta < S(1e-2) * scale;
           delta *= 100) {
        Y_ = Rbar_;
        Y_.diagonal().array() += delta;
        ok = chol.factor(Y_);
      }
      if (!ok) return false;
    }
    // Symmetric form of the update: with Rbar = L L' and G = L^-1 Sbar, Kfb = -L'^-1 G and the
    // term Sbar' Kfb of P_k is -G' G (symmetric by construction). G is built in Sbar_'s storage,
    // and -G' is copied into PB_ (free from here on): a product whose left factor is a transpose
    // runs as dot products, 2.7 times slower here than the column form (x86-64, 20 x 3 by 3 x 20).
    // Only P_k's blocks 11, 21 and 22 are computed (900 multiplications of 1200 at n = 10); its
    // block 12 mirrors 21 at the end.
    MatUZ& G = Sbar_;
    chol.lower_solve_in_place(G);
    PB_ = -G.transpose();
    MatZZ& Pk = P_[k % 2];
    if (k >= 1) {
      assign_product(Pk.template leftCols<NX>(n_), PB_, G.template leftCols<NX>(n_));
      assign_product(Pk.template bottomRightCorner<NX, NX>(n_, n_), PB_.template bottomRows<NX>(n_),
                     G.template rightCols<NX>(n_));
    }
    // Kfb = -L'^-1 G, stored transposed (2n x m): the sweeps then multiply with it in column form
    chol.upper_solve_in_place(G);
    Kfb_transpose_[k] = -G.transpose();
    if (k == j_ - 1) {
      // theta enters at z_j: the value function of stage j is V(z, theta) with the cross term
      // z' Ptheta theta and theta's own curvature W = Htt (the terminal rows' barrier)
      Ptheta_.template topRows<NX>(n_).setZero();
      Ptheta_.template bottomRows<NX>(n_) = Hxt_;
      W_ = Htt_;
    }
    if (k <= j_ - 1) {
      // Carried backwards with z: the feedforward's sensitivity Ktheta = -Rbar^-1 Bbar' Ptheta =
      // -L'^-1 Z with Z = L^-1 Bbar' Ptheta, Ptheta's recursion adds Kfb' Bbar' Ptheta = -G' Z,
      // and theta's curvature loses Z' Z (the Schur complement, built here instead of by a forward
      // pass of the states' sensitivities to theta; dz_0 = 0 leaves W_0 as theta's reduced Hessian).
      MatUU& Kt = Ktheta_[k];
      assign_product(Y_, Bbar_.transpose(), Ptheta_);
      chol.lower_solve_in_place(Y_);
      subtract_product(W_, Y_.transpose(), Y_);
      Kt = -Y_;
      chol.upper_solve_in_place(Kt);
      if (k >= 1) {
        if (sparse_At)  // At' Ptheta_t = (Ptheta_t' At)'
          learned_A_.right_multiply(Ptheta_.template topRows<NX>(n_).transpose(), At_,
                                    Ptheta_prev_.template topRows<NX>(n_).transpose());
        else
          assign_product(Ptheta_prev_.template topRows<NX>(n_), At_transpose_, Ptheta_.template topRows<NX>(n_));
        assign_product(Ptheta_prev_.template bottomRows<NX>(n_), A_transpose_, Ptheta_.template bottomRows<NX>(n_));
        add_product(Ptheta_prev_, PB_, Y_);
        Ptheta_.swap(Ptheta_prev_);
      }
    }
    if (k >= 1) {
      // P_k = blkdiag(2Q, Qb_k) + Abar' P Abar - G' G. With T = P Abar by blocks and P symmetric,
      // Abar' P Abar's block 11 is At' P11 At = T11' At, 21 is A' P21 At = T12' At and 22 is
      // A' P22 A = T22' A: every product is X At or X A with X's columns contiguous, over the
      // nonzeros of a sparse At or A. Block 12 mirrors 21.
      auto T11 = T_.template topLeftCorner<NX, NX>(n_, n_);
      auto T12 = T_.template topRightCorner<NX, NX>(n_, n_);
      auto T22 = T_.template bottomRightCorner<NX, NX>(n_, n_);
      auto Pk11 = Pk.template topLeftCorner<NX, NX>(n_, n_);
      auto Pk21 = Pk.template bottomLeftCorner<NX, NX>(n_, n_);
      auto Pk22 = Pk.template bottomRightCorner<NX, NX>(n_, n_);
      if (sparse_At)
        learned_A_.right_multiply(P.template topLeftCorner<NX, NX>(n_, n_), At_, T11);
      else
        assign_product(T11, P.template topLeftCorner<NX, NX>(n_, n_), At_);
      // [P12; P22] A in one pass over A's nonzeros (20-row columns)
      nominal_A_.right_multiply(P.template rightCols<NX>(n_), A_, T_.template rightCols<NX>(n_));
      Pk11 += H2Q_;
      add_barrier_block(k, Pk22);
      T21_ = T11.transpose();
      if (sparse_At)
        learned_A_.add_right_multiply(T21_, At_, Pk11);
      else
        ipm_detail::add_symmetric_product<NX>(Pk11, T21_, At_, n_);
      T21_ = T12.transpose();
      if (sparse_At)
        learned_A_.add_right_multiply(T21_, At_, Pk21);
      else
        add_product(Pk21, T21_, At_);
      T21_ = T22.transpose();
      nominal_A_.add_right_multiply(T21_, A_, Pk22);
      Pk.template topRightCorner<NX, NX>(n_, n_) = Pk21.transpose();
    }
  }

  Y_ = W_.transpose();
  W_ = S(0.5) * (W_ + Y_);
  // theta has no cost: only barrier terms of the terminal rows give it curvature, which vanishes
  // as those rows become inactive. If W is then numerically singular the step (not the problem)
  // is regularised, by the smallest multiple of its scale that makes it definite.
  if (W_chol_.factor(W_)) return true;
  const S scale = std::max(std::numeric_limits<S>::min(), W_.diagonal().cwiseAbs().maxCoeff());
  for (S delta = first_regularization() * scale; delta < S(1e-2) * scale; delta *= 100) {
    Y_ = W_;
    Y_.diagonal().array() += delta;
    if (W_chol_.factor(Y_)) return true;
  }
  return false;
}

// Solves the Newton system with the last factorisation for the stationarity residual
// (ru, rz, rtheta, and rsig of the soft rows' slacks), the inequality residual rin and the
// complementarity right-hand side rc (a null pointer stands for zero: refinement and centrality
// corrections have no inequality residual). The soft rows' slacks are eliminated row by row
// (soften_weights): the Riccati recursion sees each soft row as a row with the weight d_ holds
// and, below, the right-hand side v_eff; the slack's step comes back from its own row. Without
// `eliminate_sigma` (polishing, which has no slacks) the rows are taken as they are.
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::solve_newton(const TrajU& ru, const TrajZ& rz, const VecU& rtheta, const VecS* rsig,
                                           const Vec* rin, const Vec* rc, Direction& dir, bool with_multipliers,
                                           bool eliminate_sigma) {
  // v = (lambda o r_in - rc) / s; modified gradients r~ = r + G' v
  if (rin != nullptr && rc != nullptr)
    v_ = (lam_.cwiseProduct(*rin) - *rc).cwiseQuotient(s_);
  else if (rin != nullptr)
    v_ = lam_.cwiseProduct(*rin).cwiseQuotient(s_);
  else if (rc != nullptr)
    v_ = -rc->cwiseQuotient(s_);
  else
    v_.setZero();
  const bool soft = eliminate_sigma && ns_ > 0;
  // with T sigma's curvature and d_b its bound's weight, the soft row's right-hand side becomes
  // v_eff = (v_r (l2 + d_b) + d_r (r_sig - v_b)) / T; v_r waits in tmp_c_'s slot of the bound
  // (free until the end)
  for (int k = 0; soft && k < ns_; ++k) {
    const int r = soft_row_[k], b = nc_ + k;
    const S residual = rsig != nullptr ? (*rsig)[k] : S(0);
    const S d_r = lam_[r] / s_[r], bound = soft_l2_[k] + d_[b];
    tmp_c_[b] = v_[r];
    v_[r] = (v_[r] * bound + d_r * (residual - v_[b])) / (bound + d_r);
  }
  rut_ = ru;
  rzt_ = rz;
  rthetat_ = rtheta;
  apply_Gt(v_, rut_, rzt_, rthetat_);

  // backward sweep of the linear terms; p is the value gradient of z_{k+1}, ptheta theta's
  // (from stage j on, where theta enters)
  p_ = rzt_.col(N_);
  for (int k = N_ - 1; k >= 0; --k) {
    // The dynamics hold exactly at every iterate (states are simulated from the inputs), so the
    // Newton system has no equality residual and the value gradient p carries over unchanged.
    const VecZ& g = p_;
    rbar_ = rut_.col(k);
    rbar_.noalias() += Bbar_.transpose().lazyProduct(g);
    auto kff = Kff_.col(k);
    kff = rbar_;
    Rbar_chol_[k].solve_in_place(kff);
    kff = -kff;
    if (k == j_ - 1) ptheta_ = rthetat_;
    if (k <= j_ - 1) ptheta_.noalias() += Ktheta_[k].transpose().lazyProduct(rbar_);
    if (k >= 1) {
      p_prev_ = rzt_.col(k);
      xt(p_prev_).noalias() += At_transpose_.lazyProduct(xt(g));
      xb(p_prev_).noalias() += A_transpose_.lazyProduct(xb(g));
      p_prev_.noalias() += Kfb_transpose_[k].lazyProduct(rbar_);
      p_.swap(p_prev_);
    }
  }

  // theta from stage 0's value function (dz_0 = 0), then one forward sweep
  dir.dtheta = -ptheta_;
  W_chol_.solve_in_place(dir.dtheta);
  dir.dz.col(0).setZero();
  for (int k = 0; k < N_; ++k) {
    auto du = dir.du.col(k);
    auto dz = dir.dz.col(k + 1);
    const auto dzp = dir.dz.col(k);
    du = Kff_.col(k);
    du.noalias() += Kfb_transpose_[k].transpose().lazyProduct(dzp);
    if (k <= j_ - 1) du.noalias() += Ktheta_[k].lazyProduct(dir.dtheta);
    xt(dz).noalias() = At_.lazyProduct(xt(dzp));
    xb(dz).noalias() = A_.lazyProduct(xb(dzp));
    dz.noalias() += Bbar_.lazyProduct(du);
  }

  // multipliers of the dynamics from the state stationarity, backwards (the predictor needs none)
  for (int k = N_; with_multipliers && k >= 1; --k) {
    auto dpi = dir.dpi.col(k);
    dpi = -rzt_.col(k);
    // the stage Hessian is block diagonal: blkdiag(2Q, Qb)
    const MatNN& Hxt = (k == N_) ? H2Qf_ : H2Q_;
    xt(dpi).noalias() -= Hxt.lazyProduct(xt(dir.dz.col(k)));
    subtract_barrier_block(k, xb(dir.dz.col(k)), xb(dpi));
    if (k == j_) xb(dpi).noalias() -= Hxt_.lazyProduct(dir.dtheta);
    if (k < N_) {
      xt(dpi).noalias() += At_transpose_.lazyProduct(xt(dir.dpi.col(k + 1)));
      xb(dpi).noalias() += A_transpose_.lazyProduct(xb(dir.dpi.col(k + 1)));
    }
  }

  // slacks and inequality multipliers: ds = -r_in - G dw, dlam = D G dw + v (for the extended
  // rows, G dw includes -dsigma, dsigma = (d_r G_r dw - r_sig + v_r + v_b) / T from sigma's row)
  apply_G(dir.du, dir.dz, dir.dtheta, tmp_c_);
  for (int k = 0; soft && k < ns_; ++k) {
    const int r = soft_row_[k], b = nc_ + k;
    const S residual = rsig != nullptr ? (*rsig)[k] : S(0);
    const S d_r = lam_[r] / s_[r], v_r = tmp_c_[b];
    const S dsigma = (d_r * tmp_c_[r] - residual + v_r + v_[b]) / (soft_l2_[k] + d_[b] + d_r);
    v_[r] = v_r;
    tmp_c_[r] -= dsigma;
    tmp_c_[b] = -dsigma;
  }
  if (!soft && ns_ > 0) tmp_c_.tail(ns_).setZero();
  if (rin != nullptr)
    dir.ds = -*rin - tmp_c_;
  else
    dir.ds = -tmp_c_;
  dir.dlam = d_.cwiseProduct(tmp_c_) + v_;
  // d_ holds the eliminated weight at a soft row: its multiplier takes the row's own
  for (int k = 0; soft && k < ns_; ++k) {
    const int r = soft_row_[k];
    dir.dlam[r] = lam_[r] / s_[r] * tmp_c_[r] + v_[r];
  }
}

// Residual of a direction in the stationarity rows of the linearised, unregularised KKT system,
//   e = r_d + H dw + G' dlam + E' dpi   (into eu_, ez_, etheta_),
// and its max-norm. The other rows hold to rounding by construction: the states are simulated
// (E dw = 0), and ds, dlam are computed from dw by their own equations. What is left is the error
// of the Riccati solve: barrier weights d = lambda / s of strongly active rows grow to 1e15 and
// more as mu -> 0, the products d F' F inside the value Hessians then lose the digits of the other
// terms, and that error accumulates backwards over the horizon (into the input rows of the first
// stages); so does the effect of a regularised stage block or theta Schur complement.
template <class S, int NX, int NU, class Cap>
S IpmCore<S, NX, NU, Cap>::newton_residual(const Direction& dir) {
  using ipm_detail::inf_norm;
  for (int k = 0; k < N_; ++k) {
    auto e = eu_.col(k);
    e = ru_.col(k);
    e.noalias() += H2R_.lazyProduct(dir.du.col(k));
    e.noalias() -= Bbar_.transpose().lazyProduct(dir.dpi.col(k + 1));
  }
  ez_.col(0).setZero();
  for (int k = 1; k <= N_; ++k) {
    auto e = ez_.col(k);
    e = rz_.col(k) + dir.dpi.col(k);
    const MatNN& H = (k == N_) ? H2Qf_ : H2Q_;
    xt(e).noalias() += H.lazyProduct(xt(dir.dz.col(k)));
    if (k < N_) {
      xt(e).noalias() -= At_transpose_.lazyProduct(xt(dir.dpi.col(k + 1)));
      xb(e).noalias() -= A_transpose_.lazyProduct(xb(dir.dpi.col(k + 1)));
    }
  }
  etheta_ = rtheta_;
  apply_Gt(dir.dlam, eu_, ez_, etheta_);
  return std::max({inf_norm(eu_), inf_norm(ez_), inf_norm(etheta_)});
}

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::add_direction(Direction& dir, const Direction& delta, S sign) {
  dir.du += sign * delta.du;
  dir.dz += sign * delta.dz;
  dir.dpi += sign * delta.dpi;
  dir.dtheta += sign * delta.dtheta;
  dir.ds += sign * delta.ds;
  dir.dlam += sign * delta.dlam;
}

}  // namespace lbmpc::detail
