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
#include <algorithm>
#include <cmath>

#include "lbmpc/detail/ipm/core.hpp"

namespace lbmpc::detail {

// Whether a Solved iterate has a weakly active row: slack (relative to 1 + |h|) and multiplier
// both above kPolishAmbiguity. Elsewhere the iterate's error is of the order of its gap.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::worth_polishing() const {
  S worst = 0;
  for (int i = 0; i < nc_; ++i) worst = std::max(worst, std::min(s_[i] / (S(1) + std::abs(h_[i])), lam_[i]));
  return worst > kPolishAmbiguity;
}

// One attempt with the held rows of d_ (weight 1/delta; 0: not held) from the remembered iterate
// (best_*); polish_lam_ holds the held rows' multiplier estimates. Returns the optimality test's
// verdict; when held rows come out with negative multipliers they are released and `retry` is set.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::polish_attempt(S delta, S eps_primal, S eps_dual, S eps_mu, bool& retry) {
  using ipm_detail::inf_norm;
  retry = false;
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
    // v = lambda_est + (G w - h) / delta as -rc (s = 1), so that the new multipliers come out as dlam
    lam_.setZero();
    compute_residuals();
    apply_G(u_, z_, theta_, tmp_c_);
    S held_residual = 0;
    for (int i = 0; i < nc_; ++i) {
      const S r = tmp_c_[i] - h_[i];
      if (d_[i] > 0) held_residual = std::max(held_residual, std::abs(r) / (S(1) + std::abs(h_[i])));
      rc_[i] = d_[i] > 0 ? -(polish_lam_[i] + r / delta) : S(0);
    }
    if (round > 0 && held_residual <= S(1e-3) * eps_primal) break;
    lam_ = d_;
    solve_newton(ru_, rz_, rtheta_, nullptr, &rc_, aff_, true);
    u_ += aff_.du;
    simulate_states();
    theta_ += aff_.dtheta;
    pi_ += aff_.dpi;
    polish_lam_ = aff_.dlam;  // zero off the held rows (weight 0, v 0)
  }
  // the test of Solved at the polished point: lambda >= 0, s = max(h - G w, 0)
  lam_ = polish_lam_;
  apply_G(u_, z_, theta_, tmp_c_);
  s_ = (h_ - tmp_c_).cwiseMax(S(0));
  compute_residuals();
  const S primal_residual = inf_norm(rin_);
  const S dual_residual = std::max({inf_norm(ru_), inf_norm(rz_), inf_norm(rtheta_)});
  const S dual_scale = std::max(dual_scale_, S(1) + std::max(hessian_term_norm_, farkas_dual_norm_));
  const S gap_scale = S(1) + std::abs(quad_value_ + objective_constant_);
  const S gap = s_.dot(lam_);
  const S multiplier_floor = -eps_dual * dual_scale;
  if (!std::isfinite(primal_residual + dual_residual + gap)) return false;
  const bool rest = primal_residual <= eps_primal * primal_scale_ && dual_residual <= eps_dual * dual_scale &&
                    std::abs(gap) <= eps_mu * gap_scale;
  if (lam_.minCoeff() < multiplier_floor) {
    // a held row pulls the wrong way: the guess was wrong there (a weakly active row)
    retry = true;
    for (int i = 0; i < nc_; ++i)
      if (lam_[i] < multiplier_floor) {
        d_[i] = 0;
        polish_lam_[i] = 0;
      }
    return false;
  }
  if (!rest) return false;
  lam_ = lam_.cwiseMax(S(0));
  info_.primal_residual = primal_residual;
  info_.dual_residual = dual_residual;
  info_.complementarity = s_.dot(lam_) / S(nc_);
  return true;
}

// Guess (rows with lambda > s at the remembered iterate best_*, which the caller has set), then
// attempts: a held row whose multiplier comes out negative is released and the rest re-solved.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::polish(S eps_primal, S eps_dual, S eps_mu) {
  const S delta = S(1) / (kPolishWeight * cost_curvature_);
  if (!(delta > 0) || !std::isfinite(delta)) return false;
  int held = 0;
  for (int i = 0; i < nc_; ++i) {
    const bool active = best_lam_[i] > best_s_[i];
    polish_lam_[i] = active ? best_lam_[i] : S(0);
    d_[i] = active ? S(1) / delta : S(0);
    held += active;
  }
  if (held == 0) return false;  // no row binds: nothing to hold (the iterate's error is its gap)
  bool retry = true;
  for (int attempt = 0; retry && attempt < kPolishAttempts; ++attempt)
    if (polish_attempt(delta, eps_primal, eps_dual, eps_mu, retry)) return true;
  return false;
}

}  // namespace lbmpc::detail
