#pragma once
// The dual active-set method of LqActiveSet (Goldfarb-Idnani in the Schur-complement form): see
// lq_active_set.hpp for what it solves and why its answer is the QP's.
#include <cmath>
#include <limits>

#include "detail/lq_active_set.hpp"

namespace lbmpc::detail {

// normal = a_row, the row's gradient in u. An input row of stage i is Fu_r on block i; a state
// row of stage i acts on xb_{i+1} = ... + sum_{k <= i} A^{i-k} B u_k, so block k is
// B'(A')^{i-k} Fx_r' (an adjoint recursion).
template <int NX, int NU>
void LqActiveSet<NX, NU>::row_normal(int row, Eigen::VectorXd& normal) noexcept {
  const int i = row_stage_[row];
  const Stage& st = stages_[i];
  const Eigen::Index local = row - st.first_row, lu = st.fu.size();
  normal.setZero();
  if (local < lu) {
    u_block(normal, i) = st.Fu.row(local).transpose();
    return;
  }
  w_ = st.Fx.row(local - lu).transpose();
  for (int k = i; k >= 0; --k) {
    u_block(normal, k).noalias() = B_.transpose() * w_;
    next_.noalias() = A_.transpose() * w_;
    w_ = next_;
  }
}

// vector <- H^-1 vector, for a vector whose blocks after `last_stage` are zero: the minimiser of
// u'H u - 2 a'u, the LQ problem with zero state, references and offsets and the linear cost
// -2 a_k'u_k, by the cached factorisation (backward linear pass, forward simulation).
template <int NX, int NU>
void LqActiveSet<NX, NU>::apply_inverse_hessian(Eigen::VectorXd& vector, int last_stage) noexcept {
  p_.setZero();
  for (int k = last_stage; k >= 0; --k) {
    const Stage& st = stages_[k];
    qu_.noalias() = Bt_.transpose() * p_;
    qu_ -= u_block(vector, k);
    u_i_ = -qu_;
    st.quu.solveInPlace(u_i_);
    u_block(vector, k) = u_i_;  // the feedforward, until the forward pass below
    next_.noalias() = At_.transpose() * p_;
    next_.noalias() += st.qxu * u_i_;
    p_ = next_;
  }
  xt_.setZero();
  for (int k = 0; k < N_; ++k) {
    u_i_ = u_block(vector, k);
    u_i_.noalias() += stages_[k].gain * xt_;
    u_block(vector, k) = u_i_;
    next_.noalias() = At_ * xt_;
    next_.noalias() += Bt_ * u_i_;
    xt_ = next_;
  }
}

// response_xb_ = the nominal states' response to a change `direction` of u (zero initial state).
template <int NX, int NU>
void LqActiveSet<NX, NU>::respond(const Eigen::VectorXd& direction) noexcept {
  xb_.setZero();
  for (int k = 0; k < N_; ++k) {
    next_.noalias() = A_ * xb_;
    next_.noalias() += B_ * u_block(direction, k);
    xb_ = next_;
    response_xb_.col(k) = xb_;
  }
}

// a_row' direction, from the response of the last respond(direction).
template <int NX, int NU>
double LqActiveSet<NX, NU>::row_response(int row) const noexcept {
  const int i = row_stage_[row];
  const Stage& st = stages_[i];
  const Eigen::Index local = row - st.first_row, lu = st.fu.size();
  if (local < lu) return st.Fu.row(local).dot(u_block(hinv_normal_, i));
  return st.Fx.row(local - lu).dot(response_xb_.col(i));
}

// Cholesky of S = A_W H^-1 A_W' into schur_factor_ (lower); false when S is not safely positive
// definite (rows of the working set nearly dependent). Not SmallCholesky: S is the leading q x q
// block of a fixed workspace, q changes with every change, and the pivot test is relative.
template <int NX, int NU>
bool LqActiveSet<NX, NU>::factor_working_set() noexcept {
  const int q = static_cast<int>(working_.size());
  for (int c = 0; c < q; ++c) {
    double d = schur_(c, c);
    for (int k = 0; k < c; ++k) d -= schur_factor_(c, k) * schur_factor_(c, k);
    if (!(d > 1e-13 * schur_(c, c))) return false;
    const double root = std::sqrt(d);
    schur_factor_(c, c) = root;
    for (int r = c + 1; r < q; ++r) {
      double v = schur_(r, c);
      for (int k = 0; k < c; ++k) v -= schur_factor_(r, k) * schur_factor_(c, k);
      schur_factor_(r, c) = v / root;
    }
  }
  return true;
}

template <int NX, int NU>
RiccatiOutcome LqActiveSet<NX, NU>::dual_active_set(const StepData& step, int violated) noexcept {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  int p = violated;
  while (p >= 0) {
    row_normal(p, normal_);
    hinv_normal_ = normal_;
    apply_inverse_hessian(hinv_normal_, row_stage_[p]);
    respond(hinv_normal_);
    const double curvature = row_response(p);  // a_p' H^-1 a_p > 0
    if (!(curvature > 0)) return RiccatiOutcome::NotFinite;
    for (std::size_t k = 0; k < working_.size(); ++k) schur_rhs_(k) = row_response(working_[k]);
    double violation = residual_rows_(p), added = 0;
    while (true) {
      if (changes_ >= limits_.max_changes) return RiccatiOutcome::TooManyChanges;
      const int q = static_cast<int>(working_.size());
      // r = S^-1 A_W H^-1 a_p: how the working rows' multipliers must move to keep them active
      auto r = schur_step_.head(q);
      r = schur_rhs_.head(q);
      schur_factor_.topLeftCorner(q, q).template triangularView<Eigen::Lower>().solveInPlace(r);
      schur_factor_.topLeftCorner(q, q).transpose().template triangularView<Eigen::Upper>().solveInPlace(r);
      const double slope = curvature - schur_rhs_.head(q).dot(r);  // a_p' z, z = H^-1 a_p - D r
      const double full = slope > 1e-12 * curvature ? violation / slope : kInfinity;
      double partial = kInfinity;
      int blocking = -1;
      for (int k = 0; k < q; ++k)
        if (r(k) > 0 && multipliers_(k) / r(k) < partial) {
          partial = multipliers_(k) / r(k);
          blocking = k;
        }
      if (full == kInfinity && partial == kInfinity) return RiccatiOutcome::Infeasible;
      const double t = std::min(full, partial);
      direction_.noalias() = hinv_normals_.leftCols(q) * r;
      direction_ = hinv_normal_ - direction_;
      u_ -= t * direction_;
      multipliers_.head(q) -= t * r;
      added += t;
      violation -= t * slope;
      ++changes_;
      if (full <= partial) {  // p becomes active: append it to the working set
        if (q >= limits_.max_working_set) return RiccatiOutcome::WorkingSetFull;
        hinv_normals_.col(q) = hinv_normal_;
        schur_.row(q).head(q) = schur_rhs_.head(q).transpose();
        schur_.col(q).head(q) = schur_rhs_.head(q);
        schur_(q, q) = curvature;
        multipliers_(q) = added;
        working_.push_back(p);
        in_working_[p] = 1;
        if (!factor_working_set()) return RiccatiOutcome::NotFinite;
        break;
      }
      // the blocking row's multiplier reached zero: drop it, and take the next step for p
      in_working_[working_[blocking]] = 0;
      ++drops_;
      for (int k = blocking; k + 1 < q; ++k) {
        working_[k] = working_[k + 1];
        hinv_normals_.col(k) = hinv_normals_.col(k + 1);
        multipliers_(k) = multipliers_(k + 1);
        schur_rhs_(k) = schur_rhs_(k + 1);
        schur_.col(k).head(q) = schur_.col(k + 1).head(q);
      }
      for (int k = blocking; k + 1 < q; ++k) schur_.row(k).head(q - 1) = schur_.row(k + 1).head(q - 1);
      working_.pop_back();
      if (!factor_working_set()) return RiccatiOutcome::NotFinite;
    }
    p = evaluate_rows(step);
  }
  return RiccatiOutcome::Solved;
}

}  // namespace lbmpc::detail
