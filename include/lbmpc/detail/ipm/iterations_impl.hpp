#pragma once
// Mehrotra predictor-corrector iterations of the sparse interior-point solver: starting points,
// residuals, termination (solved, infeasibility certificate, iteration cap) and the solution.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "lbmpc/detail/ipm/core.hpp"
#include "lbmpc/detail/ipm/polish_impl.hpp"

namespace lbmpc::detail {

// z from u by forward simulation: the dynamics hold exactly at every iterate.
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::simulate_states() {
  for (int k = 0; k < N_; ++k) {
    auto z = z_.col(k + 1);
    const auto zp = z_.col(k);
    xt(z).noalias() = At_.lazyProduct(xt(zp));
    xb(z).noalias() = A_.lazyProduct(xb(zp));
    z.noalias() += Bbar_.lazyProduct(u_.col(k));
    z += bbar_;
  }
}

// Slacks of the rows at the current primal point, at least `floor`: s = max(h - G w, floor), with
// a soft row's own slack sigma (held in its bound's slack, s_[nc_ + k]) added to its h.
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::slacks_from_primal(S floor) {
  apply_G(u_, z_, theta_, tmp_c_);
  apply_sigma(s_, tmp_c_);
  s_ = (h_ - tmp_c_).cwiseMax(floor);
}

// A soft row's slack before a cold start: its violation at the starting point plus one, so that
// the row starts strictly inside (s_r = h_r - G_r w + sigma >= 1) and sigma keeps the margin of the
// hard rows' slacks.
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::initial_sigma() {
  if (ns_ == 0) return;
  apply_G(u_, z_, theta_, tmp_c_);
  for (int k = 0; k < ns_; ++k)
    s_[nc_ + k] = std::max(tmp_c_[soft_row_[k]] - h_[soft_row_[k]], S(0)) + S(1);
}

// A soft row's bound multiplier at a cold start: nu = l1 + l2 sigma - lambda_r (at least 1), which
// makes sigma stationary from the start. With nu = 1 instead, an L1 weight far above the other
// multipliers (1e4 on the soft quadrotor) is a dual residual of that size, and the first steps
// diverged (complementarity 1e17 within 7 iterations on the disturbed loop at N = 5).
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::initial_soft_multipliers() {
  for (int k = 0; k < ns_; ++k)
    lam_[nc_ + k] = std::max(soft_l1_[k] + soft_l2_[k] * s_[nc_ + k] - lam_[soft_row_[k]], S(1));
}

// The centred cold start: u = ustar (states simulated), theta = 0, no dynamics multipliers, the
// rows' slacks max(h - G w, 1) (initial_sigma() for the soft rows) and multipliers
// kColdProduct / s, so that every row's product s lambda is kColdProduct (core.hpp: why; in
// float, multipliers of 1).
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::centred_point() {
  u_ = ustar_;
  theta_.setZero();
  simulate_states();
  pi_.setZero();
  initial_sigma();
  slacks_from_primal(S(1));
  if constexpr (std::is_same_v<S, float>)
    lam_.head(nc_).setOnes();  // core.hpp, kColdProduct: float keeps the multipliers of 1
  else
    lam_.head(nc_) = s_.head(nc_).cwiseInverse() * kColdProduct;
  initial_soft_multipliers();
}

// Max-norm of the stationarity residual of the last compute_residuals() over the first `stages`
// stages (their inputs and states).
template <class S, int NX, int NU, class Cap>
S IpmCore<S, NX, NU, Cap>::head_dual_residual_norm(int stages) const {
  using ipm_detail::inf_norm;
  return std::max(inf_norm(ru_.leftCols(stages)), inf_norm(rz_.leftCols(stages + 1)));
}

// Whether to start from the previous solution (warm_point(), left in place when true) or cold: warm
// only when the warm point's dual residual over the first kWarmGuardStages stages is at most
// kWarmGuard times the centred point's there. The previous solution is stationary for the previous
// step's gradients; after a jump of the references the new ones differ by the jump at every stage,
// and the warm point's residual is of the cold one's size. The shift's own error (the last stage
// repeated) sits at the far end, which is why only the first stages are compared (core.hpp: the
// guard's data). Costs one residual evaluation more than a cold start: the warm point's are those
// the first iteration uses.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::choose_warm_start() {
  const int stages = std::min(N_, kWarmGuardStages);
  centred_point();
  compute_residuals();
  const S cold = head_dual_residual_norm(stages);
  warm_point();
  compute_residuals();
  return head_dual_residual_norm(stages) <= kWarmGuard * cold;
}

// Whether the last solve's certificate of infeasibility, as it was (multipliers, and the iterate
// whose size the test compares with), still proves this step infeasible at eps_infeasible. Along
// an infeasible stretch of a loop only the start state and the learned model move, and the rows
// that conflict stay the same: on the disturbed quadrotor at N = 5 it holds at 765 of the 765
// infeasible steps after an infeasible one (seed 1) and at 199 of 200 (seed 2). The test is the
// one the iteration applies (Farkas, with this step's h, b and At), so it proves what it proves
// there; it costs one residual evaluation, where a cold start iterates to a new certificate
// (there, 1.6 us against 110 us at the median). The iterate is left in place.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::previous_certificate_holds() {
  u_ = prev_u_;
  pi_ = prev_pi_;
  theta_ = prev_theta_;
  lam_ = prev_lam_;
  simulate_states();
  slacks_from_primal(S(0));
  if (ns_ > 0) s_.tail(ns_) = prev_sigma_;
  compute_residuals();
  return certificate_of_infeasibility(static_cast<S>(settings.eps_infeasible));
}

// Cold start. Centred: centred_point(). Mehrotra: from there with unit slacks, one full
// affine-scaling Newton step, then slacks and multipliers shifted back into the interior by an
// amount that balances complementarity; it costs one factorisation.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::initial_point() {
  centred_point();
  if (settings.cold_start == ColdStart::Centred) return true;
  s_.setOnes();
  for (int k = 0; k < ns_; ++k)  // sigma stationary, as in initial_soft_multipliers()
    lam_[nc_ + k] = std::max(soft_l1_[k] + soft_l2_[k] - lam_[soft_row_[k]], S(1));
  compute_residuals();
  d_ = lam_.cwiseQuotient(s_);
  soften_weights();
  if (!factor()) return false;
  rc_ = s_.cwiseProduct(lam_);
  solve_newton(ru_, rz_, rtheta_, &rsig_, &rin_, &rc_, aff_, true);
  u_ += aff_.du;
  simulate_states();
  theta_ += aff_.dtheta;
  pi_ += aff_.dpi;
  s_ += aff_.ds;
  lam_ += aff_.dlam;
  const S shift_s = std::max(S(-1.5) * s_.minCoeff(), S(0));
  const S shift_l = std::max(S(-1.5) * lam_.minCoeff(), S(0));
  s_.array() += shift_s;
  lam_.array() += shift_l;
  const S sl = s_.dot(lam_);
  const S floor = S(1e-8) * std::max(S(1), primal_scale_);
  const S tiny = std::numeric_limits<S>::min();
  s_.array() += std::max(S(0.5) * sl / std::max(lam_.sum(), tiny), floor);
  lam_.array() += std::max(S(0.5) * sl / std::max(s_.sum(), tiny), floor);
  return std::isfinite(s_.sum() + lam_.sum());
}

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::warm_point() {
  const S margin = static_cast<S>(settings.warm_start_margin);
  u_ = prev_u_;
  pi_ = prev_pi_;
  lam_ = prev_lam_;
  if (settings.warm_start == WarmStart::Shifted && N_ > 1) {
    // MPC shift: stage k takes stage k+1's input and multipliers; the last stage repeats. Rows
    // shift only between stages with the same counts; others restart at 1. The terminal rows act
    // at the fixed stage j, so they keep their multipliers.
    u_.leftCols(N_ - 1) = prev_u_.rightCols(N_ - 1);
    pi_.middleCols(1, N_ - 1) = prev_pi_.rightCols(N_ - 1);
    for (int k = 0; k + 1 < N_; ++k) {
      if (lu_[k] == lu_[k + 1])
        lam_.segment(off_u_[k], lu_[k]) = prev_lam_.segment(off_u_[k + 1], lu_[k]);
      else
        lam_.segment(off_u_[k], lu_[k]).setOnes();
      if (lx_[k] == lx_[k + 1])
        lam_.segment(off_x_[k], lx_[k]) = prev_lam_.segment(off_x_[k + 1], lx_[k]);
      else
        lam_.segment(off_x_[k], lx_[k]).setOnes();
    }
  }
  theta_ = prev_theta_;
  simulate_states();
  if (ns_ > 0) {
    // the soft rows' slacks and their bounds' multipliers: shifted with their rows when every
    // stage softens the same rows (restarted at 1 otherwise, as rows are); the terminal rows' kept
    s_.tail(ns_) = prev_sigma_;
    lam_.tail(ns_) = prev_lam_.tail(ns_);
    if (settings.warm_start == WarmStart::Shifted && N_ > 1 && stage_soft_ > 0) {
      const int moved = stage_soft_ - soft_per_stage_;
      if (uniform_soft_) {
        s_.segment(nc_, moved) = prev_sigma_.segment(soft_per_stage_, moved);
        lam_.segment(nc_, moved) = prev_lam_.segment(nc_ + soft_per_stage_, moved);
      } else {
        s_.segment(nc_, stage_soft_).setOnes();
        lam_.segment(nc_, stage_soft_).setOnes();
      }
    }
    s_.tail(ns_) = s_.tail(ns_).cwiseMax(margin);
  }
  slacks_from_primal(margin);
  lam_ = lam_.cwiseMax(margin);
}

// Residuals of the unregularised QP at the current iterate, plus the pieces of a Farkas test.
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::compute_residuals() {
  using ipm_detail::inf_norm;
  // dual residual: first G' lambda + E' pi (a certificate candidate), then + H w + g
  for (int k = 0; k < N_; ++k) ru_.col(k).noalias() = -(Bbar_.transpose().lazyProduct(pi_.col(k + 1)));
  rz_ = pi_;
  for (int k = 1; k < N_; ++k) {
    xt(rz_.col(k)).noalias() -= At_transpose_.lazyProduct(xt(pi_.col(k + 1)));
    xb(rz_.col(k)).noalias() -= A_transpose_.lazyProduct(xb(pi_.col(k + 1)));
  }
  rtheta_.setZero();
  apply_Gt(lam_, ru_, rz_, rtheta_);
  rz_.col(0).setZero();
  farkas_dual_norm_ = std::max({inf_norm(ru_), inf_norm(rz_), inf_norm(rtheta_)});
  // a soft row's slack sigma: its column of G' lambda is -(lambda_r + nu), its gradient
  // l1 + l2 sigma; its cost joins the quadratic value
  S soft_value = 0, soft_hessian_term = 0;
  for (int k = 0; k < ns_; ++k) {
    const S sigma = s_[nc_ + k], column = lam_[soft_row_[k]] + lam_[nc_ + k];
    farkas_dual_norm_ = std::max(farkas_dual_norm_, column);
    rsig_[k] = soft_l1_[k] + soft_l2_[k] * sigma - column;
    soft_value += (soft_l1_[k] + S(0.5) * soft_l2_[k] * sigma) * sigma;
    soft_hessian_term = std::max(soft_hessian_term, soft_l2_[k] * sigma);
  }

  quad_value_ = 0;
  hessian_term_norm_ = 0;
  for (int k = 0; k < N_; ++k) {
    tmp_u_.noalias() = H2R_.lazyProduct(u_.col(k));
    quad_value_ += S(0.5) * u_.col(k).dot(tmp_u_) + gu_.col(k).dot(u_.col(k));
    ru_.col(k) += tmp_u_ + gu_.col(k);
    const MatNN& H = (k == N_ - 1) ? H2Qf_ : H2Q_;
    auto hx = xt(tmp_z_);
    hx.noalias() = H.lazyProduct(xt(z_.col(k + 1)));
    hessian_term_norm_ = std::max({hessian_term_norm_, ipm_detail::inf_norm(hx), ipm_detail::inf_norm(tmp_u_)});
    quad_value_ += xt(z_.col(k + 1)).dot(S(0.5) * hx + xt(gz_.col(k + 1)));
    xt(rz_.col(k + 1)) += hx + xt(gz_.col(k + 1));
  }
  if (ns_ > 0) {
    quad_value_ += soft_value;
    hessian_term_norm_ = std::max(hessian_term_norm_, soft_hessian_term);
  }

  // The dynamics residual is zero by construction: states are always simulated from the inputs.
  apply_G(u_, z_, theta_, rin_);
  apply_sigma(s_, rin_);
  rin_ += s_ - h_;

  // h' lambda + b' pi, b the right-hand side of the dynamics (bbar, plus Abar z_0 at stage 0)
  farkas_value_ = h_.dot(lam_);
  for (int k = 1; k <= N_; ++k) farkas_value_ += pi_.col(k).dot(bbar_);
  xt(tmp_z_).noalias() = At_.lazyProduct(xt(z_.col(0)));
  xb(tmp_z_).noalias() = A_.lazyProduct(xb(z_.col(0)));
  farkas_value_ += pi_.col(1).dot(tmp_z_);
}

// Max-norm of the stationarity residual of the last compute_residuals(): inputs, states, theta,
// and the soft rows' slacks.
template <class S, int NX, int NU, class Cap>
S IpmCore<S, NX, NU, Cap>::dual_residual_norm() const {
  using ipm_detail::inf_norm;
  const S norm = std::max({inf_norm(ru_), inf_norm(rz_), inf_norm(rtheta_)});
  return ns_ > 0 ? std::max(norm, inf_norm(rsig_)) : norm;
}

// Farkas: lambda >= 0 and pi with G'lambda + E'pi = 0 and h'lambda + b'pi < 0 prove that no w
// satisfies G w <= h, E w = b. For the approximate certificate of an iterate, any feasible w must
// have ||w||_1 >= |h'lambda + b'pi| / ||G'lambda + E'pi||_inf; infeasibility is declared when that
// bound exceeds 1/eps_infeasible times (1 + the size of the current iterate). At a feasible
// problem's optimum the bound is at most ||w||_1, so this cannot fire there.
template <class S, int NX, int NU, class Cap>
bool IpmCore<S, NX, NU, Cap>::certificate_of_infeasibility(S eps) const {
  if (!(farkas_value_ < 0)) return false;
  S w_norm = u_.cwiseAbs().sum() + z_.rightCols(N_).cwiseAbs().sum() + theta_.cwiseAbs().sum();
  if (ns_ > 0) w_norm += s_.tail(ns_).cwiseAbs().sum();  // the soft rows' slacks are variables too
  return farkas_dual_norm_ * (S(1) + w_norm) <= eps * (-farkas_value_);
}

// Step along `dir`: at most tau, and a fraction tau of the way to the boundary of every slack and
// multiplier. With product_floor > 0 (the end game, tau -> 1) a slack moving to its boundary keeps
// at least product_floor / lambda, or the fraction 1 - step_fraction of itself if that is less.
template <class S, int NX, int NU, class Cap>
S IpmCore<S, NX, NU, Cap>::step_length(const Direction& dir, S tau, S product_floor) const {
  const S step_fraction = static_cast<S>(settings.step_fraction);
  S alpha = tau;
  for (int i = 0; i < nt_; ++i) {
    if (dir.ds[i] < 0) {
      if (product_floor > 0) {
        const S room = std::min(tau * s_[i], std::max(step_fraction * s_[i], s_[i] - product_floor / lam_[i]));
        alpha = std::min(alpha, room / -dir.ds[i]);
      } else {
        alpha = std::min(alpha, tau * (s_[i] / -dir.ds[i]));
      }
    }
    if (dir.dlam[i] < 0) alpha = std::min(alpha, tau * (lam_[i] / -dir.dlam[i]));
  }
  return alpha;
}

// Gondzio's multiple centrality correctors (Comput. Optim. Appl. 6, 1996) for a corrector cor_ whose
// step `alpha` is short: complementarity products far below or above the target sigma mu at a
// longer trial step are what blocks it, so a correction with the same factorisation moves the
// products of that trial point into [0.1, 10] x target (the stationarity and inequality residuals
// of the correction are zero). It is kept when the step grows by at least 0.02. Without them a
// warm start after a reference jump on the disturbed quadrotor can cycle: the two bounds of one
// input take turns at a multiplier ~20 with the slack of the other, and mu stalls at 2e-3.
template <class S, int NX, int NU, class Cap>
S IpmCore<S, NX, NU, Cap>::correct_centrality(S alpha, S target, S tau, S product_floor) {
  for (int k = 0; k < kMaxCorrectors && alpha < kCorrectAlpha; ++k) {
    const S trial = std::min(S(1), alpha + S(0.2));
    for (int i = 0; i < nt_; ++i) {
      const S product = (s_[i] + trial * cor_.ds[i]) * (lam_[i] + trial * cor_.dlam[i]);
      const S wanted = std::clamp(product, S(0.1) * target, S(10) * target);
      rc_[i] = -std::max(wanted - product, S(-10) * target);  // S dlam + Lambda ds = -rc
    }
    eu_.setZero();
    ez_.setZero();
    etheta_.setZero();
    solve_newton(eu_, ez_, etheta_, nullptr, nullptr, &rc_, aff_, true);
    add_direction(cor_, aff_, S(1));
    const S longer = step_length(cor_, tau, product_floor);
    if (!(longer >= alpha + S(0.02))) {
      add_direction(cor_, aff_, S(-1));
      break;
    }
    alpha = longer;
  }
  return alpha;
}

template <class S, int NX, int NU, class Cap>
S IpmCore<S, NX, NU, Cap>::max_step(const Direction& dir) const {
  S alpha = 1;
  for (int i = 0; i < nt_; ++i) {
    if (dir.ds[i] < 0) alpha = std::min(alpha, -s_[i] / dir.ds[i]);
    if (dir.dlam[i] < 0) alpha = std::min(alpha, -lam_[i] / dir.dlam[i]);
  }
  return alpha;
}

// The cost of lbmpc-qp.md evaluated from its definition (not from the iterate's quadratic form,
// which cancels the constant terms in floating point).
template <class S, int NX, int NU, class Cap>
S IpmCore<S, NX, NU, Cap>::objective() {
  S f = 0;
  auto dx = xt(tmp_z_);
  auto wdx = xb(tmp_z_);
  for (int k = 0; k < N_; ++k) {
    rbar_ = result_.u.col(k) - ustar_.col(k);
    tmp_u_.noalias() = R_.lazyProduct(rbar_);
    f += rbar_.dot(tmp_u_);
    const MatNN& Q = (k == N_ - 1) ? Qtf_ : Qt_;
    dx = result_.xt.col(k) - xstar_.col(k);
    wdx.noalias() = Q.lazyProduct(dx);
    f += dx.dot(wdx);
  }
  return f;
}

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::fill_solution() {
  result_.u = u_;
  result_.theta = theta_;
  for (int k = 0; k < N_; ++k) {
    result_.xt.col(k) = xt(z_.col(k + 1));
    result_.xb.col(k) = xb(z_.col(k + 1));
    result_.c.col(k) = u_.col(k);
    result_.c.col(k).noalias() -= K_ * xb(z_.col(k));
  }
  result_.objective = objective();
  if (ns_ > 0) {
    // the soft rows' slacks at the returned point and their penalty (the cost's part for them)
    apply_G(u_, z_, theta_, tmp_c_);
    S penalty = 0, worst = 0;
    bool softened = false;
    for (int k = 0; k < ns_; ++k) {
      const int r = soft_row_[k];
      const S slack = std::max(tmp_c_[r] - h_[r], S(0));
      result_.slack[k] = slack;
      penalty += (soft_l1_[k] + S(0.5) * soft_l2_[k] * slack) * slack;
      worst = std::max(worst, slack);
      softened = softened || slack > softened_tolerance<S>() * (S(1) + std::abs(h_[r]));
    }
    result_.objective += static_cast<double>(penalty);
    info_.max_slack = static_cast<double>(worst);
    info_.softened = softened;
  }
  info_.objective = result_.objective;
}

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::remember_if_best(S kkt_error, bool acceptable, int iteration) {
  // an acceptable iterate is kept over any smaller error that is not acceptable
  if (best_iteration_ >= 0 && (best_acceptable_ && !acceptable)) return;
  if (best_iteration_ >= 0 && best_acceptable_ == acceptable && kkt_error >= best_error_) return;
  best_error_ = kkt_error;
  best_acceptable_ = acceptable;
  best_iteration_ = iteration;
  remember_current();
}

template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::remember_current() {
  best_u_ = u_;
  best_pi_ = pi_;
  best_theta_ = theta_;
  best_s_ = s_;
  best_lam_ = lam_;
}

// Back to the remembered iterate, with its residuals in info_.
template <class S, int NX, int NU, class Cap>
void IpmCore<S, NX, NU, Cap>::restore_best() {
  u_ = best_u_;
  pi_ = best_pi_;
  theta_ = best_theta_;
  s_ = best_s_;
  lam_ = best_lam_;
  simulate_states();
  compute_residuals();
  info_.primal_residual = ipm_detail::inf_norm(rin_);
  info_.dual_residual = dual_residual_norm();
  info_.complementarity = s_.dot(lam_) / S(nt_);
}

template <class S, int NX, int NU, class Cap>
SolveStatus IpmCore<S, NX, NU, Cap>::solve() noexcept {
  using ipm_detail::inf_norm;
  const auto t0 = std::chrono::steady_clock::now();
  info_ = SolveInfo{};
  if (!have_step_) return info_.status;
  SolveStatus status = SolveStatus::MaxIterations;
  int it = 0;
  S mu_start = 0;
  best_iteration_ = -1;
  best_acceptable_ = false;
  // Tolerances in the core's scalar: the iteration's arithmetic is all in S.
  const S eps_primal = static_cast<S>(settings.eps_primal);
  const S eps_dual = static_cast<S>(settings.eps_dual);
  const S eps_mu = static_cast<S>(settings.eps_mu);
  const S eps_mu_acceptable = std::max(eps_mu, static_cast<S>(settings.eps_mu_acceptable));
  const S step_fraction = static_cast<S>(settings.step_fraction);
  const auto past_time_limit = [&] {
    return settings.time_limit_us > 0 &&
           std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() >=
               settings.time_limit_us;
  };
  // A warm start after an infeasible step tests the step's certificate first: when it still
  // holds, the step is proved infeasible without an iteration.
  const bool proved = settings.warm_start != WarmStart::Cold && have_certificate && previous_certificate_holds();
  if (proved) {
    status = SolveStatus::PrimalInfeasible;
    info_.primal_residual = inf_norm(rin_);
    info_.dual_residual = dual_residual_norm();
    info_.complementarity = s_.dot(lam_) / S(nt_);
  }
  const bool warm = !proved && settings.warm_start != WarmStart::Cold && have_previous &&
                    previous_iterations <= kWarmAfter && choose_warm_start();
  if (!proved && !warm && !initial_point()) status = SolveStatus::NumericalFailure;
  const bool early_polish = kPolishes && settings.polish && settings.early_polish;
  S last_polish_gap = std::numeric_limits<S>::max();
  int near_optimum_tries = 0;
  std::uint64_t last_guess = 0;  // signature of the rows with lambda > kGuessMargin s at the last iterate
  for (; !proved && status != SolveStatus::NumericalFailure; ++it) {
    if (it > 0 || !warm) compute_residuals();  // a warm start's were computed by its guard
    const S mu = s_.dot(lam_) / S(nt_);
    const S primal_residual = inf_norm(rin_);
    const S dual_residual = dual_residual_norm();
    info_.primal_residual = primal_residual;
    info_.dual_residual = dual_residual;
    info_.complementarity = mu;
    if (!std::isfinite(primal_residual + dual_residual + mu)) {
      status = SolveStatus::NumericalFailure;
      break;
    }
    // Dual tolerance relative to the size of the terms that make up the residual, so that
    // multipliers of strongly active rows do not demand accuracy beyond rounding.
    const S dual_scale = std::max(dual_scale_, S(1) + std::max(hessian_term_norm_, farkas_dual_norm_));
    const S gap_scale = S(1) + std::abs(quad_value_ + objective_constant_);
    const bool gap_small = mu * S(nt_) <= eps_mu * gap_scale;
    if (primal_residual <= eps_primal * primal_scale_ && dual_residual <= eps_dual * dual_scale && gap_small) {
      status = SolveStatus::Solved;
      break;
    }
    if (it == 0) mu_start = mu;
    // Scaled KKT error: each criterion relative to its own tolerance.
    const bool residuals_met =
        primal_residual <= eps_primal * primal_scale_ && dual_residual <= eps_dual * dual_scale;
    remember_if_best(std::max({primal_residual / (eps_primal * primal_scale_), dual_residual / (eps_dual * dual_scale),
                               mu * S(nt_) / (eps_mu * gap_scale)}),
                     residuals_met && mu * S(nt_) <= eps_mu_acceptable * gap_scale, it);
    // Iterations that do not improve on an acceptable iterate are rounding at work: the end
    // game's barrier weights outgrow what the factorisation resolves, and the dual residual stalls
    // above its tolerance while the gap collapses (tests/data/ref_random_00: acceptable at
    // iteration 12, 10 % short of the gap, then 38 iterations at 15-500 times the dual tolerance
    // until the cap returned that same iterate). After kStalledIterations of them, stop: the
    // acceptable iterate is the answer, as it would be at the cap.
    if (best_acceptable_ && it - best_iteration_ >= kStalledIterations) {
      status = SolveStatus::MaxIterations;  // answered below as Solved, with the acceptable iterate
      break;
    }
    if (it > 0 && certificate_of_infeasibility(static_cast<S>(settings.eps_infeasible))) {
      status = SolveStatus::PrimalInfeasible;
      break;
    }
    // A weakly infeasible problem can also converge instead: to a point of least infeasibility,
    // where the certificate sharpens to a few digits and then stops (the disturbed loop at N = 5,
    // tests/data/disturbed_infeasible_N5_k1827.json: the same iterate from iteration 5 on, the
    // certificate at 1e-4 by iteration 9, never at eps_infeasible 1e-6 in 200). No better iterate
    // for kStalledInfeasible iterations and none acceptable: report what the certificate supports at
    // the looser accuracy below, rather than run on to the cap.
    if (!best_acceptable_ && best_iteration_ >= 0 && it - best_iteration_ >= kStalledInfeasible &&
        certificate_of_infeasibility(S(1e-3))) {
      status = SolveStatus::PrimalInfeasible;
      break;
    }
    // Iterates of a (weakly) infeasible problem can diverge faster than the certificate sharpens;
    // once complementarity has grown by 1e12 the iteration is lost either way: report what the
    // certificate supports at a looser accuracy.
    if (mu > S(1e12) * (S(1) + mu_start)) {
      status = certificate_of_infeasibility(S(1e-3)) ? SolveStatus::PrimalInfeasible : SolveStatus::NumericalFailure;
      break;
    }
    if (it >= settings.max_iterations) {
      status = SolveStatus::MaxIterations;
      break;
    }
    if (it > 0 && past_time_limit()) {  // checked once per iteration: overrun at most one iteration
      status = SolveStatus::TimeLimit;
      break;
    }

    // Early polish (IpmSettings::early_polish) from the best iterate so far: a warm start's first
    // (the previous solution's active set), then near the optimum after each fall of the gap by
    // kEarlyPolishFall. It ends the solve when its point passes the test of Solved; otherwise
    // the iterate is back and the iteration goes on (the time limit checked again: a try costs
    // about an iteration).
    const S gap = mu * S(nt_);
    // the polish's guess of the active rows, as a signature: a try waits until it holds still
    std::uint64_t guess = 0;
    for (int i = 0; early_polish && i < nt_; ++i)
      if (lam_[i] > kGuessMargin * s_[i]) guess = guess * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(i + 1);
    const bool guess_still = it > 0 && guess == last_guess;
    last_guess = guess;
    const bool near_optimum = guess_still && near_optimum_tries < kEarlyPolishTries && gap <= kEarlyPolishGap * gap_scale &&
                              gap <= kEarlyPolishFall * last_polish_gap &&
                              primal_residual <= kEarlyPolishResidual * eps_primal * primal_scale_ &&
                              dual_residual <= kEarlyPolishResidual * eps_dual * dual_scale;
    const bool warm_first = warm && it == 0;  // warm: the previous solve took at most kWarmAfter
    if (early_polish && best_iteration_ == it && (warm_first || near_optimum)) {
      near_optimum_tries += !warm_first;
      last_polish_gap = gap;
      ++info_.polish_attempts;
      if (polish(eps_primal, eps_dual, eps_mu)) {
        status = SolveStatus::Solved;
        info_.polished = true;
        break;
      }
      restore_best();
      if (past_time_limit()) {
        status = SolveStatus::TimeLimit;
        break;
      }
    }

    d_ = lam_.cwiseQuotient(s_);
    soften_weights();
    if (!factor()) {
      status = SolveStatus::NumericalFailure;
      break;
    }
    // predictor (affine scaling)
    rc_ = s_.cwiseProduct(lam_);
    solve_newton(ru_, rz_, rtheta_, &rsig_, &rin_, &rc_, aff_, false);
    const S alpha_aff = max_step(aff_);
    const S mu_aff = (s_ + alpha_aff * aff_.ds).dot(lam_ + alpha_aff * aff_.dlam) / S(nt_);
    const S sigma = std::clamp(std::pow(mu_aff / mu, S(3)), S(0), S(1));
    // corrector with centring
    rc_ = s_.cwiseProduct(lam_) + aff_.ds.cwiseProduct(aff_.dlam);
    rc_.array() -= sigma * mu;
    solve_newton(ru_, rz_, rtheta_, &rsig_, &rin_, &rc_, cor_, true);
    // Fraction to the boundary: step_fraction, tending to 1 as mu -> 0 once the primal and dual
    // residuals meet their tolerances and only the gap does not, so the last iterations are not
    // held back from the boundary they converge to (1-2 fewer iterations on the quadrotor).
    // Pushing complementarity down faster than the residuals, or further than needed, leaves a
    // Newton system too ill-conditioned to finish (seen on tests/data/ref_random_00). In that end
    // game a slack of a strongly active row could be cut to 1 - tau = mu of itself, multiplying
    // its barrier weight lambda / s by up to 1/mu in one iteration (to 1e19 and beyond on the
    // disturbed quadrotor at N = 240, where no factorisation resolves the next Newton system); it
    // keeps instead a product s lambda of at least a tenth of the mean the gap test needs.
    const bool nearly_feasible = primal_residual <= eps_primal * primal_scale_ && dual_residual <= eps_dual * dual_scale;
    const bool end_game = nearly_feasible && !gap_small;
    const S tau = end_game ? std::max(step_fraction, S(1) - mu) : step_fraction;
    const S product_floor = end_game ? S(0.1) * eps_mu * gap_scale / S(nt_) : S(0);
    S alpha = step_length(cor_, tau, product_floor);
    if (alpha < kCorrectAlpha) alpha = correct_centrality(alpha, sigma * mu, tau, product_floor);
    // Iterative refinement against the unregularised linearised KKT system, with the same
    // factorisation (aff_ is free now and takes the corrections). Near the optimum the Riccati
    // solve loses accuracy to the barrier weights of strongly active rows (newton_residual); a
    // step whose stationarity residual is a fraction of the dual tolerance is left as it is, which
    // is every step until the last few. A round is kept only when it reduces that residual. The
    // check itself is skipped where the solve is accurate enough for the step (kRefineWithin,
    // kRefineWeight); infeasible steps need it too, for the certificate to sharpen.
    const S refine_above = S(0.1) * eps_dual * dual_scale;
    const bool check_newton = dual_residual <= kRefineWithin * eps_dual * dual_scale ||
                              !(d_.head(nc_).maxCoeff() < kRefineWeight * cost_curvature_);
    S newton_error = check_newton ? newton_residual(cor_) : S(0);
    bool refined_any = false;
    for (int round = 0; round < kMaxRefinements && newton_error > refine_above; ++round) {
      solve_newton(eu_, ez_, etheta_, nullptr, nullptr, nullptr, aff_, true);
      add_direction(cor_, aff_, S(1));
      const S refined = newton_residual(cor_);
      if (!(refined < newton_error)) {
        add_direction(cor_, aff_, S(-1));
        break;
      }
      newton_error = refined;
      refined_any = true;
    }
    if (refined_any) alpha = step_length(cor_, tau, product_floor);
    u_ += alpha * cor_.du;
    // z + alpha dz up to rounding; simulating keeps the dynamics exact, so rounding never
    // accumulates into an equality residual that the Newton system would have to carry.
    simulate_states();
    pi_ += alpha * cor_.dpi;
    theta_ += alpha * cor_.dtheta;
    s_ += alpha * cor_.ds;
    lam_ += alpha * cor_.dlam;
  }
  info_.iterations = it;
  // The gap target out of reach, an iterate that met the acceptable tolerances answers (Solved);
  // otherwise a cap or a time limit returns the best iterate under its own status.
  const bool stopped_short = status == SolveStatus::MaxIterations || status == SolveStatus::TimeLimit ||
                             status == SolveStatus::NumericalFailure;
  if (stopped_short && best_iteration_ >= 0 && best_acceptable_) {
    status = SolveStatus::Solved;
    restore_best();
  } else if ((status == SolveStatus::MaxIterations || status == SolveStatus::TimeLimit) && best_iteration_ >= 0 &&
             best_iteration_ != it) {
    restore_best();
  }
  // Polishing (polish_impl.hpp), not under a time limit that has run out: a Solved iterate with
  // weakly active rows, or the best iterate of a solve that stopped short near the optimum. The
  // polished point replaces the iterate only if it passes the optimality test of Solved.
  // Double arithmetic only: the penalty needs the digits.
  if (std::is_same_v<S, double> && settings.polish && status != SolveStatus::TimeLimit &&
      status != SolveStatus::PrimalInfeasible) {
    // polish() starts from the remembered iterate: a stopped solve's best one is remembered
    // already; a Solved iterate is remembered here
    const bool short_of_gap = status != SolveStatus::Solved && best_iteration_ >= 0 && best_error_ <= kPolishNear;
    if (short_of_gap && best_iteration_ != it) restore_best();
    const bool polishing = !info_.polished && (short_of_gap || worth_polishing());
    if (polishing && !short_of_gap) remember_current();
    if (polishing) {
      ++info_.polish_attempts;
      if (polish(eps_primal, eps_dual, eps_mu)) {
        status = SolveStatus::Solved;
        info_.polished = true;
      } else {
        restore_best();
      }
    }
  }
  info_.status = status;
  fill_solution();
  // Warm starts come from the last solve only: after a step that was not solved (an infeasible
  // stretch of the loop, say) the one before it is stale. Started 17 steps late on the disturbed
  // loop at N = 5, an infeasible step stalled at mu 3e-2 for 200 iterations; cold, it is proved
  // infeasible in 9.
  // An infeasible step keeps its certificate instead, when it holds at eps_infeasible (not one
  // of the looser declarations above): the next warm start tests it first.
  have_previous = status == SolveStatus::Solved;
  have_certificate = status == SolveStatus::PrimalInfeasible &&
                     certificate_of_infeasibility(static_cast<S>(settings.eps_infeasible));
  previous_iterations = info_.iterations;
  if (have_previous || have_certificate) {
    prev_u_ = u_;
    prev_pi_ = pi_;
    prev_theta_ = theta_;
    prev_lam_ = lam_;
    if (ns_ > 0) prev_sigma_ = s_.tail(ns_);
  }
  info_.solve_time_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  return status;
}

}  // namespace lbmpc::detail
