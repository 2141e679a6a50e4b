#pragma once
// Polishing of the interior point's answer: the rows the iterate says are active (lambda > s) are
// held as equalities, the equality-constrained QP is solved with the same Riccati recursion, and
// its answer replaces the iterate when it passes the full optimality test (primal feasible, the
// multipliers of the held rows >= 0, stationary, no gap). The active set is then exact, and so is
// the answer: an interior point stops at s lambda ~ mu, which leaves weakly active rows (both s
// and lambda ~ sqrt(mu)) with an error of that size in the inputs, and near the optimum of long
// horizons it can stall with a dual residual just above its tolerance (docs/problem.md).
//
// The equality QP is solved by the method of multipliers with a fixed penalty: each round
// minimises the cost + sum over held rows of (G_i w - h_i + delta lambda_i)^2 / (2 delta), with
// lambda the last round's multipliers. That is one Newton step of the same form as the
// iteration's (barrier weights 1/delta on held rows, 0 elsewhere), so it reuses factor() and
// solve_newton(); one factorisation serves every round. The penalty is moderate (weights
// kPolishWeight x the cost curvature, not the 1e15 of the end game), so the recursion keeps its
// digits, and each round shrinks the held rows' residuals by about delta times the inverse
// curvature of their Schur complement.
//
// A soft row (docs/problem.md) is free, held (active with its slack at 0: its multiplier must
// then lie in [0, l1]) or penalised (violated, its slack sigma = the row's residual r > 0): a
// penalised row is its penalty l1 r + 1/2 l2 r^2, a quadratic of w with weight l2 and multiplier
// l1 + l2 r, exact in the same Newton step. A held row whose multiplier comes out above l1 is
// penalised in the next attempt; a penalised row whose residual comes out negative is held.
#include <algorithm>
#include <cmath>

#include "lbmpc/detail/ipm/core.hpp"

namespace lbmpc::detail {

// Whether a Solved iterate has a weakly active row (or soft row's bound): slack (relative to
// 1 + |h|) and multiplier both above kPolishAmbiguity. Elsewhere the iterate's error is of the
// order of its gap.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::worth_polishing() const {
  S worst = 0;
  for (int i = 0; i < nt_; ++i) worst = std::max(worst, std::min(s_[i] / (S(1) + std::abs(h_[i])), lam_[i]));
  return worst > kPolishAmbiguity;
}

// One attempt with the rows of polish_kind_ (weights in d_: 1/delta held, l2 penalised, 0 free)
// from the remembered iterate (best_*); polish_lam_ holds the held rows' multiplier estimates.
// Returns the optimality test's verdict; when the guess was wrong somewhere (a held row's
// multiplier negative, a soft row's outside [0, l1] or its residual negative) the rows are
// changed and `retry` is set.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::polish_attempt(S delta, S eps_primal, S eps_dual, S eps_mu, bool& retry) {
  using ipm_detail::inf_norm;
  retry = false;
  if constexpr (!kPolishes) {
    (void)delta, (void)eps_primal, (void)eps_dual, (void)eps_mu;
    return false;
  } else {
  u_ = best_u_;
  pi_ = best_pi_;
  theta_ = best_theta_;
  simulate_states();
  // solve_newton reads lambda / s as the weights: lambda = d, s = 1
  s_.setOnes();
  lam_ = d_;
  if (!factor()) return false;
  for (int round = 0; round < kPolishRounds; ++round) {
    // stationarity without the inequality rows (lambda = 0), and for the held rows the pull
    // v = lambda_est + (G w - h) / delta as -rc (s = 1), so that the new multipliers come out as
    // dlam; for the penalised rows v = l1 + l2 (G w - h), their penalty's gradient
    lam_.setZero();
    compute_residuals();
    apply_G(u_, z_, theta_, tmp_c_);
    S held_residual = 0;
    for (int i = 0; i < nc_; ++i) {
      const S r = tmp_c_[i] - h_[i];
      const bool held = polish_kind_[i] == kHeld;
      if (held) held_residual = std::max(held_residual, std::abs(r) / (S(1) + std::abs(h_[i])));
      rc_[i] = held ? -(polish_lam_[i] + r / delta) : S(0);
    }
    for (int k = 0; k < ns_; ++k) {
      const int i = soft_row_[k];
      if (polish_kind_[i] == kPenalised) rc_[i] = -(soft_l1_[k] + soft_l2_[k] * (tmp_c_[i] - h_[i]));
      rc_[nc_ + k] = 0;
    }
    if (round > 0 && held_residual <= S(1e-3) * eps_primal) break;
    lam_ = d_;
    solve_newton(ru_, rz_, rtheta_, nullptr, nullptr, &rc_, aff_, true, false);
    u_ += aff_.du;
    simulate_states();
    theta_ += aff_.dtheta;
    pi_ += aff_.dpi;
    polish_lam_ = aff_.dlam;  // zero off the held and penalised rows (weight 0, v 0)
  }
  // the test of Solved at the polished point: lambda >= 0, s = max(h - G w, 0); a soft row's
  // slack sigma = max(G w - h, 0) and its bound's multiplier nu = l1 + l2 sigma - lambda (its
  // stationarity), which must be >= 0
  lam_ = polish_lam_;
  apply_G(u_, z_, theta_, tmp_c_);
  for (int k = 0; k < ns_; ++k) {
    const int i = soft_row_[k];
    const S sigma = std::max(tmp_c_[i] - h_[i], S(0));
    s_[nc_ + k] = sigma;
    lam_[nc_ + k] = soft_l1_[k] + soft_l2_[k] * sigma - lam_[i];
  }
  apply_sigma(s_, tmp_c_);
  s_ = (h_ - tmp_c_).cwiseMax(S(0));
  compute_residuals();
  const S primal_residual = inf_norm(rin_);
  const S dual_residual = dual_residual_norm();
  const S dual_scale = std::max(dual_scale_, S(1) + std::max(hessian_term_norm_, farkas_dual_norm_));
  const S gap_scale = S(1) + std::abs(quad_value_ + objective_constant_);
  const S gap = s_.dot(lam_);
  const S multiplier_floor = -eps_dual * dual_scale;
  if (!std::isfinite(primal_residual + dual_residual + gap)) return false;
  const bool rest = primal_residual <= eps_primal * primal_scale_ && dual_residual <= eps_dual * dual_scale &&
                    std::abs(gap) <= eps_mu * gap_scale;
  // a penalised row that the polished point satisfies strictly was not violated
  bool wrong_penalty = false;
  for (int k = 0; k < ns_; ++k) {
    const int i = soft_row_[k];
    // tmp_c_ holds G w - sigma at a soft row now
    wrong_penalty = wrong_penalty || (polish_kind_[i] == kPenalised &&
                                      tmp_c_[i] + s_[nc_ + k] - h_[i] < -eps_primal * primal_scale_);
  }
  if (lam_.minCoeff() < multiplier_floor || wrong_penalty) {
    // a held row pulls the wrong way: the guess was wrong there (a weakly active row); a held soft
    // row past its L1 weight is violated; a penalised one that holds is held instead
    retry = true;
    for (int i = 0; i < nc_; ++i)
      if (lam_[i] < multiplier_floor) {
        polish_kind_[i] = kFree;
        d_[i] = 0;
        polish_lam_[i] = 0;
      }
    for (int k = 0; k < ns_; ++k) {
      const int i = soft_row_[k];
      if (polish_kind_[i] == kHeld && lam_[nc_ + k] < multiplier_floor) {
        polish_kind_[i] = kPenalised;
        d_[i] = soft_l2_[k];
        polish_lam_[i] = 0;
      } else if (polish_kind_[i] == kPenalised && tmp_c_[i] + s_[nc_ + k] - h_[i] < -eps_primal * primal_scale_) {
        polish_kind_[i] = kHeld;
        d_[i] = S(1) / delta;
        polish_lam_[i] = soft_l1_[k];
      }
    }
    return false;
  }
  if (!rest) return false;
  lam_ = lam_.cwiseMax(S(0));
  info_.primal_residual = primal_residual;
  info_.dual_residual = dual_residual;
  info_.complementarity = s_.dot(lam_) / S(nt_);
  return true;
  }
}

// Guess (rows with lambda > s at the remembered iterate best_*, which the caller has set; of the
// soft ones those whose slack exceeds its bound's multiplier are violated), then attempts: a held
// row whose multiplier comes out negative is released and the rest re-solved.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::polish(S eps_primal, S eps_dual, S eps_mu) {
  if constexpr (!kPolishes) {
    (void)eps_primal, (void)eps_dual, (void)eps_mu;
    return false;
  } else {
  const S delta = S(1) / (kPolishWeight * cost_curvature_);
  if (!(delta > 0) || !std::isfinite(delta)) return false;
  int held = 0;
  for (int i = 0; i < nc_; ++i) {
    const bool active = best_lam_[i] > best_s_[i];
    polish_kind_[i] = active ? kHeld : kFree;
    polish_lam_[i] = active ? best_lam_[i] : S(0);
    d_[i] = active ? S(1) / delta : S(0);
    held += active;
  }
  for (int k = 0; k < ns_; ++k) {
    const int i = soft_row_[k];
    if (polish_kind_[i] == kHeld && best_s_[nc_ + k] > best_lam_[nc_ + k]) {
      polish_kind_[i] = kPenalised;
      d_[i] = soft_l2_[k];
      polish_lam_[i] = 0;
    }
  }
  if (ns_ > 0) d_.tail(ns_).setZero();
  // with no row held the polish is the unconstrained QP's solution, tested as any other
  bool retry = true;
  for (int attempt = 0; retry && attempt < kPolishAttempts; ++attempt)
    if (polish_attempt(delta, eps_primal, eps_dual, eps_mu, retry)) return true;
  return false;
  }
}

}  // namespace lbmpc::detail
