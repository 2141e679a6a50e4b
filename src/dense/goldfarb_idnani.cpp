// Goldfarb-Idnani dual active-set method; see detail/goldfarb_idnani.hpp. Internally rows are in
// the ">=" form of the paper: n_i' w >= b_i with n_i = -G_i' and b_i = -b(i), so the slack
// n_i' w - b_i equals b(i) - G_i w.
#include "detail/goldfarb_idnani.hpp"

#include <cmath>
#include <limits>

#include "detail/dense_linalg.hpp"

namespace lbmpc::detail {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// A row whose normal has no component outside the span of the active normals (relative to its
// length in the J metric) cannot be reached by a primal step.
constexpr double kDependent = 1e-11;
}  // namespace

void GoldfarbIdnani::resize(int num_variables, int num_constraints) {
  nw_ = num_variables;
  nc_ = num_constraints;
  L_.setZero(nw_, nw_);
  J0_.setZero(nw_, nw_);
  J_.setZero(nw_, nw_);
  R_.setZero(nw_, nw_);
  for (Eigen::VectorXd* v : {&g_, &w_, &d_, &z_, &r_, &u_, &y_, &work_}) v->setZero(nw_);
  slack_.setZero(nc_);
  active_.assign(nw_, 0);
  in_active_.assign(nc_, 0);
  in_warm_.assign(nc_, 0);
  factors_reusable_ = false;
  q_ = 0;
  iterations_ = 0;
  upper_.setConstant(nc_, kInfinity);
  has_bounds_ = false;
  capped_.assign(nc_, 0);
  capped_count_ = 0;
}

void GoldfarbIdnani::set_multiplier_bounds(const Eigen::VectorXd& upper) {
  upper_ = upper;
  has_bounds_ = (upper_.array() < kInfinity).any();
}

// The capped row's multiplier stays at its bound: H w + g = N_A u + upper n_row, so the gradient
// the active set sees gains -upper n_row = upper G_row'.
void GoldfarbIdnani::cap_row(int row) {
  in_active_[row] = kCapped;
  capped_[capped_count_++] = row;
  g_.noalias() += upper_(row) * Gt_->col(row);
}

void GoldfarbIdnani::uncap_row(int row) {
  g_.noalias() -= upper_(row) * Gt_->col(row);
  in_active_[row] = 0;
  for (std::size_t i = 0; i < capped_count_; ++i)
    if (capped_[i] == row) {
      capped_[i] = capped_[--capped_count_];
      break;
    }
}

bool GoldfarbIdnani::factor(const Eigen::MatrixXd& H) {
  L_ = H;
  if (!cholesky_in_place(L_)) return false;
  inverse_transpose_lower(L_, J0_);
  factors_reusable_ = false;
  return true;
}

void GoldfarbIdnani::start(const Eigen::VectorXd& g, const Eigen::MatrixXd& Gt, const Eigen::VectorXd& b,
                           const std::vector<int>& warm, int num_warm, const std::vector<int>* warm_capped,
                           int num_warm_capped) {
  Gt_ = &Gt;
  iterations_ = 0;
  g_ = g;
  for (std::size_t i = 0; i < capped_count_; ++i) in_active_[capped_[i]] = 0;  // the last solve's caps
  capped_count_ = 0;
  if (factors_reusable_ && reuse_streak_ < kRefreshAfter) {
    // Update the factors of the last working set into those of `warm`.
    ++reuse_streak_;
    for (int i = 0; i < num_warm; ++i)
      if (warm[i] >= 0 && warm[i] < nc_) in_warm_[warm[i]] = 1;
    for (int position = q_ - 1; position >= 0; --position)
      if (!in_warm_[active_[position]]) drop_row(position);
    for (int i = 0; i < num_warm; ++i)
      if (warm[i] >= 0 && warm[i] < nc_) in_warm_[warm[i]] = 0;
  } else {
    reuse_streak_ = 0;
    for (int i = 0; i < q_; ++i) in_active_[active_[i]] = 0;
    q_ = 0;
    J_ = J0_;
  }
  for (int i = 0; i < num_warm && q_ < nw_; ++i) {
    const int row = warm[i];
    if (row >= 0 && row < nc_ && !in_active_[row]) add_row(row);
  }
  for (int i = 0; has_bounds_ && warm_capped && i < num_warm_capped; ++i) {
    const int row = (*warm_capped)[static_cast<std::size_t>(i)];
    if (row >= 0 && row < nc_ && !in_active_[row] && upper_(row) < kInfinity) cap_row(row);
  }
  factors_reusable_ = true;
  solve_on_active_set(b);
  make_dual_feasible(b);
}

void GoldfarbIdnani::change_gradient(const Eigen::VectorXd& g, const Eigen::VectorXd& b) {
  g_ = g;
  for (std::size_t i = 0; i < capped_count_; ++i) g_.noalias() += upper_(capped_[i]) * Gt_->col(capped_[i]);
  solve_on_active_set(b);
  make_dual_feasible(b);
}

bool GoldfarbIdnani::add_row(int row) {
  d_.noalias() = J_.transpose() * Gt_->col(row);
  d_ *= -1.0;
  const int free = nw_ - q_;
  if (free == 0 || d_.tail(free).norm() <= kDependent * d_.norm()) return false;
  // Rotate d(q+1..) into d(q), applying the same rotations to the columns of J.
  for (int i = nw_ - 1; i > q_; --i) {
    if (d_(i) == 0.0) continue;
    Eigen::JacobiRotation<double> rot;
    double r = 0;
    rot.makeGivens(d_(i - 1), d_(i), &r);
    d_(i - 1) = r;
    d_(i) = 0.0;
    J_.applyOnTheRight(i - 1, i, rot);
  }
  if (d_(q_) < 0) {
    d_(q_) = -d_(q_);
    J_.col(q_) *= -1.0;
  }
  R_.col(q_).head(q_ + 1) = d_.head(q_ + 1);
  active_[q_] = row;
  in_active_[row] = 1;
  ++q_;
  return true;
}

void GoldfarbIdnani::drop_row(int position) {
  in_active_[active_[position]] = 0;
  for (int c = position; c < q_ - 1; ++c) {
    R_.col(c).head(c + 2) = R_.col(c + 1).head(c + 2);
    active_[c] = active_[c + 1];
    u_(c) = u_(c + 1);
  }
  R_.col(q_ - 1).setZero();
  --q_;
  // R is now upper Hessenberg from column `position`: restore the triangle with rotations of
  // rows (c, c+1), applied to the columns of J as well so that J' N_A = [R; 0] still holds.
  for (int c = position; c < q_; ++c) {
    Eigen::JacobiRotation<double> rot;
    double r = 0;
    rot.makeGivens(R_(c, c), R_(c + 1, c), &r);
    R_(c, c) = r;
    R_(c + 1, c) = 0.0;
    const int right = q_ - 1 - c;
    if (right > 0) R_.block(c, c + 1, 2, right).applyOnTheLeft(0, 1, rot.adjoint());
    J_.applyOnTheRight(c, c + 1, rot);
    if (R_(c, c) < 0) {
      R_.row(c).tail(nw_ - c) *= -1.0;
      J_.col(c) *= -1.0;
    }
  }
}

// The optimum with the active rows as equalities: with J = [J1 J2] (q and nw - q columns),
// w = J1 R^{-T} b_A - J2 J2' g and multipliers u = R^{-1} (R^{-T} b_A + J1' g).
void GoldfarbIdnani::solve_on_active_set(const Eigen::VectorXd& b) {
  for (int i = 0; i < q_; ++i) y_(i) = -b(active_[i]);
  if (q_ > 0) R_.topLeftCorner(q_, q_).transpose().triangularView<Eigen::Lower>().solveInPlace(y_.head(q_));
  const int free = nw_ - q_;
  if (free > 0) {
    y_.tail(free).noalias() = J_.rightCols(free).transpose() * g_;
    y_.tail(free) *= -1.0;
  }
  w_.noalias() = J_ * y_;
  if (q_ > 0) {
    u_.head(q_) = y_.head(q_);
    u_.head(q_).noalias() += J_.leftCols(q_).transpose() * g_;
    R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(u_.head(q_));
  }
}

void GoldfarbIdnani::make_dual_feasible(const Eigen::VectorXd& b) {
  for (;;) {
    int worst = -1;
    double scale = 1.0;
    for (int i = 0; i < q_; ++i) scale = std::max(scale, std::abs(u_(i)));
    double most_negative = -1e-14 * scale;
    for (int i = 0; i < q_; ++i) {
      if (u_(i) < most_negative) {
        most_negative = u_(i);
        worst = i;
      }
    }
    if (worst < 0 && has_bounds_) {
      // a multiplier above its bound: capped (the largest excess first), the rest re-solved
      double excess = 1e-14 * scale;
      for (int i = 0; i < q_; ++i)
        if (u_(i) - upper_(active_[i]) > excess) {
          excess = u_(i) - upper_(active_[i]);
          worst = i;
        }
      if (worst < 0) break;
      const int row = active_[worst];
      drop_row(worst);
      cap_row(row);
      ++iterations_;
      solve_on_active_set(b);
      continue;
    }
    if (worst < 0) break;
    drop_row(worst);
    ++iterations_;
    solve_on_active_set(b);
  }
  for (int i = 0; i < q_; ++i) u_(i) = std::max(u_(i), 0.0);
  if (has_bounds_)
    for (int i = 0; i < q_; ++i) u_(i) = std::min(u_(i), upper_(active_[i]));
}

SolveStatus GoldfarbIdnani::run(const Eigen::MatrixXd& Gt, const Eigen::VectorXd& b,
                                const Eigen::VectorXd& row_norm, const Eigen::VectorXd& tolerance,
                                int iteration_budget, std::chrono::steady_clock::time_point deadline) {
  const bool timed = deadline != std::chrono::steady_clock::time_point::max();
  Gt_ = &Gt;
  for (;;) {
    slack_ = b;
    slack_.noalias() -= Gt.transpose() * w_;
    if (!slack_.allFinite()) return SolveStatus::NumericalFailure;
    // Most violated row, scaled by its norm.
    int p = -1;
    double worst = 0;
    for (int i = 0; i < nc_; ++i) {
      if (in_active_[i] || slack_(i) >= -tolerance(i)) continue;
      const double scaled = slack_(i) / row_norm(i);
      if (scaled < worst) {
        worst = scaled;
        p = i;
      }
    }
    // a capped row that the iterate satisfies strictly: its multiplier must come down from its bound
    for (std::size_t c = 0; c < capped_count_; ++c) {
      const int i = capped_[c];
      if (slack_(i) <= tolerance(i)) continue;
      const double scaled = -slack_(i) / row_norm(i);
      if (scaled < worst) {
        worst = scaled;
        p = i;
      }
    }
    if (p < 0) return SolveStatus::Solved;

    // from a cap the row enters reversed (normal -n_p), its multiplier falling from its bound
    const bool from_cap = in_active_[p] == kCapped;
    if (from_cap) uncap_row(p);
    const double upper_p = upper_(p);
    double slack_p = from_cap ? -slack_(p) : slack_(p);
    double multiplier_p = 0;  // how far the entering multiplier moved (from a cap: upper_p minus it)
    for (;;) {
      if (iterations_ >= iteration_budget) return SolveStatus::MaxIterations;
      if (timed && iterations_ > 0 && std::chrono::steady_clock::now() >= deadline) return SolveStatus::TimeLimit;
      d_.noalias() = J_.transpose() * Gt.col(p);
      if (!from_cap) d_ *= -1.0;
      const int free = nw_ - q_;
      // Primal direction z = J2 d2 and dual direction r = R^{-1} d1.
      const double d2_norm2 = free > 0 ? d_.tail(free).squaredNorm() : 0.0;
      const bool reachable = free > 0 && std::sqrt(d2_norm2) > kDependent * d_.norm();
      if (reachable) z_.noalias() = J_.rightCols(free) * d_.tail(free);
      if (q_ > 0) {
        r_.head(q_) = d_.head(q_);
        R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(r_.head(q_));
      }
      double t_dual = kInfinity;  // largest step keeping the active multipliers >= 0
      int blocking = -1;
      for (int i = 0; i < q_; ++i) {
        if (r_(i) > 0) {
          const double t = u_(i) / r_(i);
          if (t < t_dual) {
            t_dual = t;
            blocking = i;
          }
        }
      }
      // bounded multipliers: an active one rising to its bound (capped), the entering one reaching
      // its bound (capped) or, from a cap, zero (out)
      bool caps_blocking = false, own_bound = false;
      if (has_bounds_) {
        for (int i = 0; i < q_; ++i) {
          const double upper = upper_(active_[i]);
          if (r_(i) < 0 && upper < kInfinity) {
            const double t = (upper - u_(i)) / -r_(i);
            if (t < t_dual) {
              t_dual = t;
              blocking = i;
              caps_blocking = true;
            }
          }
        }
        if (upper_p < kInfinity && upper_p - multiplier_p < t_dual) {
          t_dual = std::max(upper_p - multiplier_p, 0.0);
          own_bound = true;
          caps_blocking = false;
        }
      }
      const double t_primal = reachable ? -slack_p / d2_norm2 : kInfinity;  // makes row p hold
      if (t_primal == kInfinity && t_dual == kInfinity) return SolveStatus::PrimalInfeasible;
      const double t = std::min(t_primal, t_dual);
      if (q_ > 0) u_.head(q_) -= t * r_.head(q_);
      multiplier_p += t;
      if (t_primal != kInfinity) {
        w_ += t * z_;
        slack_p += t * d2_norm2;
      }
      ++iterations_;
      if (t_primal <= t_dual) {
        if (!add_row(p)) return SolveStatus::NumericalFailure;
        u_(q_ - 1) = from_cap ? upper_p - multiplier_p : multiplier_p;
        break;
      }
      if (own_bound) {
        if (!from_cap) cap_row(p);  // its multiplier stays at its bound (from a cap: out at zero)
        break;
      }
      const int row = active_[blocking];
      u_(blocking) = 0.0;
      drop_row(blocking);
      if (caps_blocking) cap_row(row);
    }
  }
}

}  // namespace lbmpc::detail
