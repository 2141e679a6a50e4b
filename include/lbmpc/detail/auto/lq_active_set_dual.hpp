#pragma once
// The dual active-set method of LqActiveSet (Goldfarb-Idnani in the Schur-complement form), its
// hot start and the proximal rounds for theta: see lq_active_set.hpp for what it solves and why
// its answer is the QP's.
#include <cmath>
#include <limits>

#include "lbmpc/detail/auto/lq_active_set.hpp"

namespace lbmpc::detail {

// The half normal of a row: w = D^-1/2 (U')^-1 a_row for the factorisation H = U'D U that the
// Riccati recursion is, so that a'H^-1 b = w(a)'w(b) for any two rows, and H^-1 a = U^-1 D^-1/2 w(a)
// is one forward pass (inverse_hessian). a_row is the row's gradient in v = (u, theta): an input
// row of stage i is Fu_r on block i; a state row of stage i acts on xb_{i+1} = ... +
// sum_{k <= i} A^{i-k} B u_k, so block k is B'(A')^{i-k} Fx_r' (an adjoint recursion, run here
// stage by stage inside the backward pass); a terminal row acts on xb_j the same way, and on theta
// through F_theta. The backward pass of the LQ problem min u'H u - 2 a'u (zero state, references
// and offsets) gives at each stage the vector q_k whose feedforward is Quu_k^-1 q_k, and its
// optimal value is -a'H^-1 a = -sum_k q_k'Quu_k^-1 q_k: so w_k = L_k^-1 q_k, Quu_k = L_k L_k'.
// Block k is zero beyond the row's stage (half_blocks_ = stage + 1); theta's part is the
// proximal term's, F_theta_r / sqrt(rho). One backward pass over the row's stages, no forward
// pass: the hot start's cost per row.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::half_normal(int row) noexcept {
  int last = 0;
  Eigen::Index input_row = -1;  // local input row (its normal is a single block), else -1
  if (is_terminal(row)) {
    const int t = row - total_rows_;
    theta_block(half_normal_) = F_theta().row(t).transpose() * theta_scale_;
    w_ = F_xTheta().row(t).transpose();
    last = j_ - 1;
  } else {
    theta_block(half_normal_).setZero();
    last = row_stage_[row];
    const Stage& st = stages_[last];
    const Eigen::Index local = row - st.first_row, lu = st.lu;
    if (local < lu)
      input_row = local;
    else
      w_ = st.Fx().row(local - lu).transpose();
  }
  p_.setZero();
  for (int k = last; k >= 0; --k) {
    const Stage& st = stages_[k];
    if (input_row >= 0) {
      if (k == last) u_i_ = st.Fu().row(input_row).transpose(); else u_i_.setZero();
    } else {
      B_product_->template multiply_vector<true>(B(), w_, u_i_);  // block k of the normal
      A_product_->template multiply_vector<true>(A(), w_, next_);
      w_ = next_;
    }
    Bt_product_.template multiply_vector<true>(Bt_, p_, qu_);
    u_i_ -= qu_;
    qu_.noalias() = st.factor_inverse.lazyProduct(u_i_);  // w_k
    u_block(half_normal_, k) = qu_;
    u_i_.noalias() = st.factor_inverse.transpose().lazyProduct(qu_);  // the feedforward Quu^-1 q_k
    At_product_.template multiply_vector<true>(At_, p_, next_);
    next_.noalias() += st.qxu.lazyProduct(u_i_);
    p_ = next_;
  }
  half_blocks_ = last + 1;
  half_normal_.segment(half_blocks_ * m_, (N_ - half_blocks_) * m_).setZero();
}

// out = U^-1 D^-1/2 half: H^-1 of the vector whose half normal is `half` (any combination of half
// normals), by the forward pass u_k = gain_k xt_k + L_k^-T half_k from xt_0 = 0.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::inverse_hessian(const VecV& half, VecV& out) noexcept {
  xt_.setZero();
  for (int k = 0; k < N_; ++k) {
    const Stage& st = stages_[k];
    u_i_.noalias() = st.factor_inverse.transpose().lazyProduct(u_block(half, k));
    u_i_.noalias() += st.gain.lazyProduct(xt_);
    u_block(out, k) = u_i_;
    At_product_.template multiply_vector<false>(At_, xt_, next_);
    Bt_product_.template multiply_vector<false>(Bt_, u_i_, residual_);
    xt_ = next_ + residual_;
  }
  theta_block(out) = theta_block(half) * theta_scale_;
}

// a_k' H^-1 a_p for working row k and the prepared row p: their half normals' product over the u
// blocks both can have nonzero, and theta.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
S LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::half_dot(int k) const noexcept {
  const Eigen::Index length = std::min(normal_blocks_(k), half_blocks_) * m_;
  const auto column = half_normals_.col(k);
  return column.head(length).dot(half_normal_.head(length)) +
         theta_block(column).dot(theta_block(half_normal_));
}

// For row p: half_normal_, curvature_ = a_p' H^-1 a_p and schur_rhs_ = A_W H^-1 a_p. False when the
// curvature is not positive (non-finite numbers).
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::prepare_row(int row) noexcept {
  half_normal(row);
  curvature_ = half_normal_.head(half_blocks_ * m_).squaredNorm() + theta_block(half_normal_).squaredNorm();
  for (int k = 0; k < static_cast<int>(working_.size()); ++k) schur_rhs_(k) = half_dot(k);
  return curvature_ > 0 && std::isfinite(curvature_);
}

// Appends the prepared row to the working set: one new row of the Cholesky factor of S, O(q^2).
// False (nothing changed) when the row is nearly dependent on the working rows: its pivot is
// below kDependentPivot of its curvature. The caller has checked the capacity.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::append_row(int row, S multiplier, S unconstrained_residual,
                                                   S diagonal) noexcept {
  const int q = static_cast<int>(working_.size());
  auto l = schur_factor_.row(q).head(q);
  for (int c = 0; c < q; ++c) {
    S v = schur_rhs_(c);
    for (int k = 0; k < c; ++k) v -= schur_factor_(c, k) * l(k);
    l(c) = v / schur_factor_(c, c);
  }
  const S pivot = diagonal > 0 ? curvature_ + diagonal - l.squaredNorm() : curvature_ - l.squaredNorm();
  if (!(pivot > kDependentPivot * curvature_)) return false;
  schur_factor_(q, q) = std::sqrt(pivot);
  half_normals_.col(q) = half_normal_;
  normal_blocks_(q) = half_blocks_;
  multipliers_(q) = multiplier;
  unconstrained_residuals_(q) = unconstrained_residual;
  working_.push_back(row);
  in_working_[row] = kWorking;
  beyond_[q] = 0;
  return true;
}

// Removes working row k: the factor of S without row and column k is the factor's rows below k
// moved up, with the trailing block updated by the rank-one term of the removed column (Givens-
// style update, O((q - k)^2)). schur_rhs_ moves with the rows.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::remove_row(int k) noexcept {
  const int q = static_cast<int>(working_.size());
  in_working_[working_[k]] = kOut;
  const int trailing = q - 1 - k;
  for (int b = 0; b < trailing; ++b) update_(b) = schur_factor_(k + 1 + b, k);
  for (int i = k + 1; i < q; ++i) {
    for (int c = 0; c < k; ++c) schur_factor_(i - 1, c) = schur_factor_(i, c);
    for (int c = k + 1; c <= i; ++c) schur_factor_(i - 1, c - 1) = schur_factor_(i, c);
  }
  for (int a = 0; a < trailing; ++a) {
    S& diagonal = schur_factor_(k + a, k + a);
    const S r = std::hypot(diagonal, update_(a));
    const S cos = r / diagonal, sin = update_(a) / diagonal;
    diagonal = r;
    for (int b = a + 1; b < trailing; ++b) {
      S& entry = schur_factor_(k + b, k + a);
      entry = (entry + sin * update_(b)) / cos;
      update_(b) = cos * update_(b) - sin * entry;
    }
  }
  for (int i = k; i + 1 < q; ++i) {
    working_[i] = working_[i + 1];
    half_normals_.col(i) = half_normals_.col(i + 1);
    normal_blocks_(i) = normal_blocks_(i + 1);
    multipliers_(i) = multipliers_(i + 1);
    unconstrained_residuals_(i) = unconstrained_residuals_(i + 1);
    schur_rhs_(i) = schur_rhs_(i + 1);
    beyond_[i] = beyond_[i + 1];
  }
  beyond_[q - 1] = 0;
  working_.pop_back();
}

// S + E <- S + E + delta e_k e_k' (a working row entering or leaving the state beyond its L1
// weight): a rank-one change of the factor's trailing rows from k, an update (delta > 0, the
// rotations of remove_row) or a downdate (delta < 0; false when it would lose definiteness, which
// exact arithmetic rules out: S stays positive definite without the row's diagonal).
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::shift_diagonal(int k, S delta) noexcept {
  if constexpr (!kMayBeSoft) return false;  // a hard problem's fixed instance: no row is ever beyond
  const int q = static_cast<int>(working_.size());
  const S sign = delta > 0 ? S(1) : S(-1);
  for (int i = 0; i < q - k; ++i) update_(i) = 0;
  update_(0) = std::sqrt(std::abs(delta));
  for (int a = 0; a < q - k; ++a) {
    S& diagonal = schur_factor_(k + a, k + a);
    const S square = diagonal * diagonal + sign * update_(a) * update_(a);
    if (!(square > kDependentPivot * diagonal * diagonal)) return false;
    const S r = std::sqrt(square);
    const S cos = r / diagonal, sin = update_(a) / diagonal;
    diagonal = r;
    for (int b = a + 1; b < q - k; ++b) {
      S& entry = schur_factor_(k + b, k + a);
      entry = (entry + sign * sin * update_(b)) / cos;
      update_(b) = cos * update_(b) - sin * entry;
    }
  }
  return std::isfinite(schur_factor_(q - 1, q - 1));
}

// Working row k enters (beyond) or leaves the state past its L1 weight l1 (soft, l2 > 0): its
// equation a'v - b = (lambda - l1) / l2 puts 1/l2 on S's diagonal and l1/l2 on its right-hand side.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::set_beyond(int k, bool beyond) noexcept {
  if constexpr (!kMayBeSoft) return;
  const int slot = soft_slot(working_[k]);
  const S l1 = half_l1(slot), l2 = half_l2(slot);
  beyond_[k] = beyond ? 1 : 0;
  unconstrained_residuals_(k) += (beyond ? S(1) : S(-1)) * (l1 / l2);
  if (!shift_diagonal(k, beyond ? S(1) / l2 : S(-1) / l2)) unconstrained_residuals_(k) = std::numeric_limits<S>::quiet_NaN();
}

// v_unc -= weight H^-1 a for the row whose half normal is `half` (a capped row's share of the
// unconstrained point; weight < 0 gives it back). half_step_ and direction_ are scratch here.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::shift_unconstrained(const VecV& half, S weight) noexcept {
  if constexpr (!kMayBeSoft) return;
  half_step_ = weight * half;
  inverse_hessian(half_step_, direction_);
  v_unc_ -= direction_;
  theta_shifted_ = theta_shifted_ || theta_block(half).cwiseAbs().maxCoeff() > 0;
}

// Working row k, whose multiplier reached its L1 weight l1 (soft, l2 = 0), leaves the working set
// capped: the other working rows' residuals at the unconstrained point lose l1 a_i'H^-1 a_k (a_k's
// share moves into v_unc), the point and the other multipliers stay as they are.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::cap_working_row(int k) noexcept {
  if constexpr (!kMayBeSoft) return false;
  const int row = working_[k], q = static_cast<int>(working_.size());
  const S l1 = half_l1(soft_slot(row));
  const auto column = half_normals_.col(k);
  for (int i = 0; i < q; ++i) {
    const Eigen::Index length = std::min(normal_blocks_(i), normal_blocks_(k)) * m_;
    const auto other = half_normals_.col(i);
    unconstrained_residuals_(i) -= l1 * (other.head(length).dot(column.head(length)) +
                                         theta_block(other).dot(theta_block(column)));
  }
  half_step_ = column;  // scratch (not half_normal_: it holds the row entering in add_rows)
  shift_unconstrained(half_step_, l1);
  remove_row(k);
  in_working_[row] = kCapped;
  capped_.push_back(row);
  return unconstrained_residuals_.head(q - 1).allFinite();
}

// The prepared row (not in the working set, schur_rhs_ its products with the working rows) is
// capped at its L1 weight, or (uncap) its cap is given back before it rejoins from it.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::cap_prepared_row(int row) noexcept {
  if constexpr (!kMayBeSoft) return;
  const S l1 = half_l1(soft_slot(row));
  const int q = static_cast<int>(working_.size());
  unconstrained_residuals_.head(q) -= l1 * schur_rhs_.head(q);
  shift_unconstrained(half_normal_, l1);
  in_working_[row] = kCapped;
  capped_.push_back(row);
}

template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::uncap_prepared_row(int row) noexcept {
  if constexpr (!kMayBeSoft) return;
  const S l1 = half_l1(soft_slot(row));
  const int q = static_cast<int>(working_.size());
  unconstrained_residuals_.head(q) += l1 * schur_rhs_.head(q);
  shift_unconstrained(half_normal_, -l1);
  in_working_[row] = kOut;
  for (int i = 0; i < static_cast<int>(capped_.size()); ++i)
    if (capped_[i] == row) {
      capped_[i] = capped_[capped_.size() - 1];
      capped_.pop_back();
      break;
    }
}

// The multipliers of the working rows held as equalities: S lambda = A_W v_unc - b_W.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::equality_multipliers() noexcept {
  const int q = static_cast<int>(working_.size());
  auto lambda = multipliers_.head(q);
  lambda = unconstrained_residuals_.head(q);
  schur_factor_.topLeftCorner(q, q).template triangularView<Eigen::Lower>().solveInPlace(lambda);
  schur_factor_.topLeftCorner(q, q).transpose().template triangularView<Eigen::Upper>().solveInPlace(lambda);
  return lambda.allFinite();
}

// One round of iterative refinement of the equality solution of the final working set: the
// working rows' residuals at v, computed afresh from the simulation, through S^-1 into the
// multipliers (lambda += d, S d = the residuals) and the point (v -= H^-1 A_W' d). In float, rows
// joining many at once in the batch start leave the point a few digits short of what one row at
// a time reaches (the far reference at N = 30: u0 1.9e-4 from CVXOPT's, against 6.3e-5); the
// round brings it back. False on non-finite numbers.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::refine() noexcept {
  const int q = static_cast<int>(working_.size());
  if (q == 0) return true;
  auto d = schur_step_.head(q);
  for (int k = 0; k < q; ++k) {
    d(k) = residual_rows_(working_[k]);
    if (is_beyond(k)) {  // its equation: a'v - b = (lambda - l1) / l2
      const int slot = soft_slot(working_[k]);
      d(k) -= (multipliers_(k) - half_l1(slot)) / half_l2(slot);
    }
  }
  schur_factor_.topLeftCorner(q, q).template triangularView<Eigen::Lower>().solveInPlace(d);
  schur_factor_.topLeftCorner(q, q).transpose().template triangularView<Eigen::Upper>().solveInPlace(d);
  if (!d.allFinite()) return false;
  multipliers_.head(q) += d;
  product<Into::Assign>(half_step_, half_normals_.leftCols(q), d);
  inverse_hessian(half_step_, direction_);
  v_ -= direction_;
  evaluate_rows();
  return true;
}

// v = v_unc - H^-1 A_W' lambda: the minimiser with the working rows held as equalities.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
void LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::move_to_multipliers() noexcept {
  const int q = static_cast<int>(working_.size());
  v_ = v_unc_;
  if (q == 0) return;
  product<Into::Assign>(half_step_, half_normals_.leftCols(q), multipliers_.head(q));
  inverse_hessian(half_step_, direction_);
  v_ -= direction_;
}

// Drops working rows with negative multipliers (the most negative first, re-solving each time)
// until the equality solution is dual feasible; false on non-finite multipliers.
// With soft rows, then: a held soft row whose multiplier exceeds its L1 weight is capped (l2 = 0)
// or goes beyond it (l2 > 0), the largest excess first; a row beyond it whose multiplier fell below
// it is dropped (it rejoins when violated). Every change removes a row or moves one beyond, which
// it does not leave here: the loop ends.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::make_dual_feasible() noexcept {
  while (true) {
    if (!equality_multipliers()) return false;
    const int q = static_cast<int>(working_.size());
    if (q == 0) return true;
    Eigen::Index worst = 0;
    if (multipliers_.head(q).minCoeff(&worst) < 0) {
      remove_row(static_cast<int>(worst));
      ++drops_;
      continue;
    }
    if (soft_count() == 0) return true;
    int fix = -1;
    S excess = 0;
    for (int k = 0; k < q; ++k) {
      const int slot = soft_slot(working_[k]);
      if (slot < 0) continue;
      const S over = is_beyond(k) ? half_l1(slot) - multipliers_(k) : multipliers_(k) - half_l1(slot);
      if (over > excess) {
        excess = over;
        fix = k;
      }
    }
    if (fix < 0) return true;
    if (is_beyond(fix)) {
      remove_row(fix);
      ++drops_;
    } else if (half_l2(soft_slot(working_[fix])) > 0) {
      set_beyond(fix, true);
    } else if (!cap_working_row(fix)) {
      return false;
    }
  }
}

// Hot start: the last solve's working set moved one stage ahead (stage i's rows become stage
// i - 1's, stage 0's leave; terminal rows stay), factored at the unconstrained point, then made
// dual feasible. Rows nearly dependent on those before them are skipped.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::hot_start() noexcept {
  const int capacity = static_cast<int>(half_normals_.cols());
  const int per_stage = N_ > 0 ? stages_[0].lu + stages_[0].lx : 0;
  if (any_capped(true)) {
    // the last solve's capped rows, shifted, capped again: their shares l1 H^-1 a leave the
    // unconstrained point, one backward pass each and one forward pass for all; the rows are
    // then evaluated there, where the working rows below are factored
    half_step_.setZero();
    for (int previous : previous_capped_) {
      int row = previous;
      if (!is_terminal(previous)) {
        if (!uniform_stages_ || row_stage_[previous] == 0) continue;
        row = previous - per_stage;
      }
      const int slot = soft_slot(row);
      if (slot < 0 || half_l2(slot) > 0) continue;
      half_normal(row);
      half_step_ += half_l1(slot) * half_normal_;
      in_working_[row] = kCapped;
      capped_.push_back(row);
      if (is_terminal(row)) terminal_active_ = true;
    }
    if (any_capped()) {
      inverse_hessian(half_step_, direction_);
      v_unc_ -= direction_;
      theta_shifted_ = theta_shifted_ || theta_block(half_step_).cwiseAbs().maxCoeff() > 0;
      v_ = v_unc_;
      evaluate_rows();
    }
  }
  for (int previous : previous_working_) {
    if (static_cast<int>(working_.size()) >= capacity) break;
    int row = previous;
    if (!is_terminal(previous)) {
      if (!uniform_stages_ || row_stage_[previous] == 0) continue;
      row = previous - per_stage;
    }
    if (!prepare_row(row)) return false;
    if (append_row(row, S(0), residual_rows_(row)) && is_terminal(row)) terminal_active_ = true;
  }
  if (!make_dual_feasible()) return false;
  hot_start_rows_ = static_cast<int>(working_.size());
  move_to_multipliers();
  return true;
}

// Batch start: when at least batch_start_rows rows are violated at the current (dual feasible)
// point, and more than twice as many as the working set holds (the hot start does not explain
// them: a jump of the reference), every violated row outside the working set joins it at once
// (capacity and dependence permitting), and rows are dropped until the equality solution is dual
// feasible again: a valid start for the dual method, reached with one backward pass per row
// instead of one change each. Rounds repeat on the rows still violated while they pay: a round
// whose rows were mostly dropped again ends the batch (where rows are violated but not active,
// each further round would only add and drop them). A joining row's residual at the
// unconstrained point is its residual here plus a_p'H^-1 A_W' lambda_W (v = v_unc - H^-1 A_W'
// lambda_W; rows that joined before it have lambda 0). The time limit is checked before each row
// joins (a backward pass each: a round of 90 rows at N = 240 took about 2 ms on the host) and
// before each round's drops. Returns NotFinite on non-finite numbers, TimeLimit, else Solved (go on).
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
RiccatiOutcome LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::batch_start() noexcept {
  if (limits_.batch_start_rows <= 0) return RiccatiOutcome::Solved;
  const auto expired = [this] { return expired_ && expired_(deadline_context_); };
  const int rows = terminal_active_ ? all_rows_ : total_rows_;
  const int capacity = static_cast<int>(half_normals_.cols());
  const int start = static_cast<int>(working_.size());
  for (int round = 0; round < kBatchRounds; ++round) {
    int violated = 0;
    for (int r = 0; r < rows; ++r) violated += !(residual_rows_(r) <= row_threshold_(r)) && !in_working_[r];
    const int before = static_cast<int>(working_.size());
    if (violated < limits_.batch_start_rows || (round == 0 && violated <= 2 * before)) break;
    ++batch_rounds_;  // rows may join, or be capped, from here on
    int added = 0;
    for (int r = 0; r < rows && static_cast<int>(working_.size()) < capacity; ++r) {
      if (residual_rows_(r) <= row_threshold_(r) || in_working_[r]) continue;
      if (expired()) return RiccatiOutcome::TimeLimit;
      if (!prepare_row(r)) {
        if (soft_slot(r) < 0 || curvature_ != 0) return RiccatiOutcome::NotFinite;
        in_working_[r] = kCapped;  // a soft row no input moves pays its penalty (as in add_rows)
        capped_.push_back(r);
        continue;
      }
      const int q = static_cast<int>(working_.size());
      const S unconstrained = residual_rows_(r) + schur_rhs_.head(q).dot(multipliers_.head(q));
      added += append_row(r, S(0), unconstrained);
    }
    if (added == 0) break;
    if (expired()) return RiccatiOutcome::TimeLimit;
    if (!make_dual_feasible()) return RiccatiOutcome::NotFinite;
    move_to_multipliers();
    evaluate_rows();
    if (2 * (static_cast<int>(working_.size()) - before) < added) break;
  }
  batch_rows_ = std::max(0, static_cast<int>(working_.size()) - start);
  return RiccatiOutcome::Solved;
}

// rho |theta - theta_ref| within tolerance of the terms F_theta' lambda it balances: the
// stationarity of the QP itself in theta.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::theta_stationary() const noexcept {
  S term = 0;
  for (int k = 0; k < static_cast<int>(working_.size()); ++k)
    if (is_terminal(working_[k]))
      term = std::max(term, std::abs(multipliers_(k)) * F_theta().row(working_[k] - total_rows_).cwiseAbs().maxCoeff());
  const S error = rho_ * (theta_block(v_) - theta_ref_).cwiseAbs().maxCoeff();
  return error <= S(limits_.theta_tolerance) * (S(1) + term);
}

// theta_ref <- theta, and the equality solution of the same working set for it (theta_ref enters
// only the terminal rows' residuals at the unconstrained point), made dual feasible again.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
bool LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::proximal_round() noexcept {
  theta_step_.head(m_) = theta_block(v_) - theta_ref_;
  theta_ref_ = theta_block(v_);
  if (theta_shifted())  // capped terminal rows hold a share of v_unc's theta: move it along
    theta_block(v_unc_) += theta_step_.head(m_);
  else
    theta_block(v_unc_) = theta_block(v_);
  for (int k = 0; k < static_cast<int>(working_.size()); ++k)
    if (is_terminal(working_[k]))
      unconstrained_residuals_(k) += F_theta().row(working_[k] - total_rows_).dot(theta_step_.head(m_));
  if (!make_dual_feasible()) return false;
  move_to_multipliers();
  return true;
}

// Goldfarb-Idnani from the current dual feasible point: adds violated rows (the most violated
// first), dropping rows whose multiplier reaches zero, until no row is violated.
// Soft rows add the bounds of their multipliers (lq_active_set.hpp): a step also ends where a
// working row's multiplier reaches its L1 weight (capped, or beyond it) or falls back to it from
// beyond, and where the entering row's own multiplier reaches its weight (capped, or on beyond it
// with the target a'v - b = (lambda - l1) / l2). A capped row the point satisfies strictly enters
// from its cap: the same steps with its normal reversed, its multiplier falling from l1 (out at 0).
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
RiccatiOutcome LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::add_rows(int violated) noexcept {
  constexpr S kInfinity = std::numeric_limits<S>::infinity();
  const int capacity = static_cast<int>(half_normals_.cols());
  // what ends a step of the soft method at a working row
  enum class Event { Drop, BackToWeight, ReachesWeight };
  int p = violated;
  while (p >= 0) {
    const int slot = soft_slot(p);
    if (!prepare_row(p)) {
      // a soft row that no input moves (its normal is zero: a state one step ahead, say) keeps
      // its violation whatever the method does; it pays its penalty, its multiplier moves nothing.
      // Capped and satisfied (a row the hot start shifted onto such a state), it leaves its cap.
      if (slot >= 0 && curvature_ == 0 && in_working_[p] == kCapped) {
        uncap_prepared_row(p);
        p = worst_row();
        continue;
      }
      if (slot < 0 || curvature_ != 0 || in_working_[p] != kOut) return RiccatiOutcome::NotFinite;
      in_working_[p] = kCapped;
      capped_.push_back(p);
      p = worst_row();
      continue;
    }
    const bool from_cap = slot >= 0 && in_working_[p] == kCapped;
    if (from_cap) uncap_prepared_row(p);
    const S l1 = slot >= 0 ? half_l1(slot) : kInfinity, l2 = slot >= 0 ? half_l2(slot) : S(0);
    bool beyond = slot >= 0 && l2 > 0 && !(l1 > 0);  // an L2-only row is past its (zero) L1 weight at once
    // what the step must bring to zero: the row's residual (from a cap: minus it; beyond its
    // weight: minus (lambda - l1) / l2 as well)
    S violation = from_cap ? -residual_rows_(p) : residual_rows_(p), added = 0;
    while (true) {
      if (changes_ >= limits_.max_changes) return RiccatiOutcome::TooManyChanges;
      if (changes_ > 0 && expired_ && expired_(deadline_context_)) return RiccatiOutcome::TimeLimit;
      const int q = static_cast<int>(working_.size());
      // r = S^-1 A_W H^-1 a_p: how the working rows' multipliers must move to keep them active
      auto r = schur_step_.head(q);
      r = schur_rhs_.head(q);
      schur_factor_.topLeftCorner(q, q).template triangularView<Eigen::Lower>().solveInPlace(r);
      schur_factor_.topLeftCorner(q, q).transpose().template triangularView<Eigen::Upper>().solveInPlace(r);
      const S slope = curvature_ - schur_rhs_.head(q).dot(r);  // a_p' z, z = H^-1 a_p - D r
      const S reach = beyond ? slope + S(1) / l2 : slope;       // how fast the target residual falls
      const S full = reach > kFlatSlope * curvature_ ? violation / reach : kInfinity;
      S partial = kInfinity;
      int blocking = -1;
      Event event = Event::Drop;
      bool own_bound = false;  // the step ends at the entering row's own multiplier bound
      if (soft_count() == 0) {
        for (int k = 0; k < q; ++k)
          if (r(k) > 0 && multipliers_(k) / r(k) < partial) {
            partial = multipliers_(k) / r(k);
            blocking = k;
          }
      } else {
        for (int k = 0; k < q; ++k) {
          const S rate = from_cap ? -r(k) : r(k);  // working multiplier k falls at this rate
          const int ks = soft_slot(working_[k]);
          if (rate > 0) {
            const bool back = ks >= 0 && is_beyond(k) && half_l1(ks) > 0;
            const S t = (multipliers_(k) - (back ? half_l1(ks) : S(0))) / rate;
            if (t < partial) {
              partial = t;
              blocking = k;
              event = back ? Event::BackToWeight : Event::Drop;
            }
          } else if (rate < 0 && ks >= 0 && !is_beyond(k)) {
            const S t = (half_l1(ks) - multipliers_(k)) / -rate;
            if (t < partial) {
              partial = t;
              blocking = k;
              event = Event::ReachesWeight;
            }
          }
        }
        if (slot >= 0 && !beyond && l1 - added < partial) {
          partial = std::max(l1 - added, S(0));
          own_bound = true;
        }
      }
      if (full == kInfinity && partial == kInfinity) return RiccatiOutcome::Infeasible;
      const S t = std::min(full, partial);
      // z = H^-1 (a_p - A_W' r), by its half normal
      half_step_ = half_normal_;
      if (q > 0) product<Into::Subtract>(half_step_, half_normals_.leftCols(q), r);
      inverse_hessian(half_step_, direction_);
      if (from_cap) {
        v_ += t * direction_;
        multipliers_.head(q) += t * r;
      } else {
        v_ -= t * direction_;
        multipliers_.head(q) -= t * r;
      }
      added += t;
      violation -= t * reach;
      ++changes_;
      if (full <= partial) {  // p becomes active: append it to the working set
        if (q >= capacity) return RiccatiOutcome::WorkingSetFull;
        // its residual at the unconstrained point, from v = v_unc - H^-1 A_W' lambda_W - H^-1 a_p lambda_p:
        // a_p'v - b_p + a_p' H^-1 A_W' lambda_W + a_p' H^-1 a_p lambda_p (beyond: + l1 / l2, its equation's)
        const S lambda = from_cap ? l1 - added : added;
        const S residual = from_cap ? -violation : beyond ? violation + (lambda - l1) / l2 : violation;
        S unconstrained = residual + schur_rhs_.head(q).dot(multipliers_.head(q)) + curvature_ * lambda;
        if (beyond) unconstrained += l1 / l2;
        if (!append_row(p, lambda, unconstrained, beyond ? S(1) / l2 : S(0))) return RiccatiOutcome::NotFinite;
        beyond_[q] = beyond ? 1 : 0;
        break;
      }
      if (own_bound) {
        if (from_cap) break;  // its multiplier fell to zero: out, and satisfied
        if (l2 > 0) {         // on past its weight, with the target of its L2 penalty
          beyond = true;
          continue;
        }
        cap_prepared_row(p);  // its multiplier stays at its L1 weight
        break;
      }
      if (event == Event::Drop) {  // the blocking row's multiplier reached zero: drop it
        remove_row(blocking);
        ++drops_;
      } else if (event == Event::BackToWeight) {
        set_beyond(blocking, false);
      } else if (half_l2(soft_slot(working_[blocking])) > 0) {
        set_beyond(blocking, true);
      } else if (!cap_working_row(blocking)) {
        return RiccatiOutcome::NotFinite;
      }
      if (!unconstrained_residuals_.head(static_cast<int>(working_.size())).allFinite()) return RiccatiOutcome::NotFinite;
    }
    p = evaluate_rows();
  }
  return RiccatiOutcome::Solved;
}

// The last check before an answer is returned: the working rows hold, as equalities (up to 1e3
// times the tolerance) as their positive multipliers require. The other rows were just checked
// (worst_row, and the theta search for terminal rows outside the working set). The method keeps
// the working rows active by construction, so this fails only when S lost its accuracy, as it can
// on the way to an infeasible QP; the step is then handed over (NotFinite) and the constrained
// solver decides.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
RiccatiOutcome LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::verified() const noexcept {
  for (int k = 0; k < static_cast<int>(working_.size()); ++k) {
    const int row = working_[k];
    S residual = residual_rows_(row);
    const S threshold = row_threshold_(row);
    if (is_beyond(k)) {  // a'v - b = (lambda - l1) / l2
      const int slot = soft_slot(row);
      residual -= (multipliers_(k) - half_l1(slot)) / half_l2(slot);
    }
    if (!(residual <= threshold && residual >= S(-1e3) * threshold - S(1e-12))) return RiccatiOutcome::NotFinite;
  }
  return RiccatiOutcome::Solved;
}

// verified(), and when it fails with soft rows capped, once more after the equality solution of
// the final working set is computed afresh: the capped rows' terms l1 H^-1 a, large beside the
// rest when l1 is (1e4 on the soft quadrotor), leave the point's incremental updates and the
// working rows' right-hand sides a few digits short (working rows off by 1e-7 against a tolerance
// of 4e-9 on the disturbed loop at N = 5). From v_unc (which holds the caps) the rows are
// evaluated, the multipliers solved for and the point moved to them; the answer must then hold
// its bounds and pass verified() again, else the step is handed over.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
RiccatiOutcome LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::verified_or_resolved() noexcept {
  if constexpr (!kMayBeSoft) return verified();  // no row can be capped
  const RiccatiOutcome first = verified();
  if (first == RiccatiOutcome::Solved || !any_capped()) return first;
  theta_step_.head(m_) = theta_block(v_);  // the theta search's, when the terminal rows are not in it
  v_ = v_unc_;
  evaluate_rows();
  const int q = static_cast<int>(working_.size());
  for (int k = 0; k < q; ++k) {
    const int row = working_[k], slot = soft_slot(row);
    unconstrained_residuals_(k) = residual_rows_(row) + (is_beyond(k) ? half_l1(slot) / half_l2(slot) : S(0));
  }
  if (!equality_multipliers()) return RiccatiOutcome::NotFinite;
  for (int k = 0; k < q; ++k) {
    const int slot = soft_slot(working_[k]);
    const bool within = multipliers_(k) >= S(0) &&
                        (slot < 0 || (is_beyond(k) ? multipliers_(k) >= half_l1(slot) : multipliers_(k) <= half_l1(slot)));
    if (!within) return RiccatiOutcome::NotFinite;
  }
  move_to_multipliers();
  if (!terminal_active_) theta_block(v_) = theta_step_.head(m_);
  if (evaluate_rows() >= 0) return RiccatiOutcome::NotFinite;
  return verified();
}

// verified_or_resolved(), after a refinement round in float when rows joined in a batch (refine()).
// The round may leave a row outside the working set violated by its last digits: the answer is
// then checked as before (verified() looks at the working rows; the others were within their
// tolerance before a change of float's rounding size).
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
RiccatiOutcome LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::refined_and_verified() noexcept {
  if constexpr (std::is_same_v<S, float>) {
    // (theta moves only with terminal working rows: stage rows' half normals have no theta part)
    if (batch_rows_ > 0 && !refine()) return RiccatiOutcome::NotFinite;
  }
  return verified_or_resolved();
}

// The whole method from the current point (unconstrained, or hot started): stage rows first; then
// a theta for the terminal rows if one exists with their multipliers zero (the previous one, or a
// barrier search), else the terminal rows join and the proximal rounds run until theta is
// stationary.
template <class S, int NX, int NU, class Cap, int MaxQ, bool OwnsRows>
RiccatiOutcome LqActiveSet<S, NX, NU, Cap, MaxQ, OwnsRows>::active_set() noexcept {
  // the batch start only where some row is violated: its count of the violated rows is a pass
  // over all of them, 6 % of a step without active rows at N = 5 and 30 on the Cortex-M4F
  int p = worst_row();
  if (p >= 0 && limits_.max_changes > 0) {
    const int rounds = batch_rounds_;
    if (const RiccatiOutcome batch = batch_start(); batch != RiccatiOutcome::Solved) return batch;
    if (batch_rounds_ != rounds) p = worst_row();
  }
  for (int round = 0;;) {
    if (p >= 0) {
      if (limits_.max_changes <= 0) return RiccatiOutcome::ActiveSetOff;
      const RiccatiOutcome outcome = add_rows(p);
      if (outcome != RiccatiOutcome::Solved) return outcome;
    }
    if (!terminal_active_) {
      if (terminal_rows_hold() || find_theta()) return refined_and_verified();
      terminal_active_ = true;  // no theta without them: they bind
      terminal_rows();
    } else {
      if (theta_stationary()) return refined_and_verified();
      if (++round > limits_.max_theta_rounds) return RiccatiOutcome::NoTheta;
      ++theta_rounds_;
      if (!proximal_round()) return RiccatiOutcome::NotFinite;
      evaluate_rows();
    }
    p = worst_row();
  }
}

}  // namespace lbmpc::detail
