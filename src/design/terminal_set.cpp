// Terminal sets for tracking (see terminal_set.hpp). All sets live in z = (x, theta); the
// disturbance acts on x only, so "⊖ (W x {0})" is the closed-form box difference with zero bounds
// on theta.
#include "lbmpc/design/terminal_set.hpp"

#include <stdexcept>
#include <string>

#include "detail/checks.hpp"

namespace lbmpc::design {
namespace {

Polytope stack(std::initializer_list<Polytope> parts) {
  Eigen::Index rows = 0;
  Eigen::Index dim = parts.begin()->H.cols();
  for (const Polytope& p : parts) rows += p.H.rows();
  Polytope out{Eigen::MatrixXd(rows, dim), Eigen::VectorXd(rows)};
  Eigen::Index r = 0;
  for (const Polytope& p : parts) {
    out.H.middleRows(r, p.H.rows()) = p.H;
    out.h.segment(r, p.H.rows()) = p.h;
    r += p.H.rows();
  }
  return out;
}

// (W x {0}) bounds in z.
std::pair<Eigen::VectorXd, Eigen::VectorXd> lifted_w(const TrackingSystem& sys) {
  const Eigen::Index n = sys.A.rows(), d = sys.steady.Lambda.cols();
  Eigen::VectorXd lo = Eigen::VectorXd::Zero(n + d), hi = Eigen::VectorXd::Zero(n + d);
  lo.head(n) = sys.w_lower;
  hi.head(n) = sys.w_upper;
  return {lo, hi};
}

Polytope shrink_by_w(const Polytope& P, const TrackingSystem& sys) {
  const auto [lo, hi] = lifted_w(sys);
  return pontryagin_difference_box(P, lo, hi);
}

Polytope tightened(Polytope P, double margin) {
  P = normalized(P);
  P.h.array() -= margin;
  return P;
}

}  // namespace

Error TrackingSystem::validate() const {
  const Eigen::Index n = A.rows(), m = B.cols(), d = steady.Lambda.cols();
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("A", A, n, n));
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("B", B, n, m));
  LBMPC_RETURN_IF_ERROR(detail::check_vector("s", s, n));
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("K_t", K_t, m, n));
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("Lambda", steady.Lambda, n, d));
  LBMPC_RETURN_IF_ERROR(detail::check_matrix("Psi", steady.Psi, m, d));
  LBMPC_RETURN_IF_ERROR(detail::check_vector("Lambda0", steady.Lambda0, n));
  LBMPC_RETURN_IF_ERROR(detail::check_vector("Psi0", steady.Psi0, m));
  LBMPC_RETURN_IF_ERROR(X.validate("X"));
  LBMPC_RETURN_IF_ERROR(U.validate("U"));
  if (X.dim() != n) return Error::dimensions("X: expected dimension " + std::to_string(n) + ", got " + std::to_string(X.dim()));
  if (U.dim() != m) return Error::dimensions("U: expected dimension " + std::to_string(m) + ", got " + std::to_string(U.dim()));
  LBMPC_RETURN_IF_ERROR(detail::check_vector("w_lower", w_lower, n));
  LBMPC_RETURN_IF_ERROR(detail::check_vector("w_upper", w_upper, n));
  for (Eigen::Index i = 0; i < n; ++i)
    if (w_lower[i] > w_upper[i]) return Error::value("w_lower[" + std::to_string(i) + "]: above w_upper");
  return Error::none();
}

AugmentedDynamics augmented_dynamics(const TrackingSystem& sys) {
  throw_if_error(sys.validate());
  const Eigen::Index n = sys.A.rows(), d = sys.steady.Lambda.cols();
  const Eigen::MatrixXd G = sys.steady.Psi - sys.K_t * sys.steady.Lambda;        // m x d
  const Eigen::VectorXd g = sys.steady.Psi0 - sys.K_t * sys.steady.Lambda0;      // m
  AugmentedDynamics dyn;
  dyn.Az = Eigen::MatrixXd::Zero(n + d, n + d);
  dyn.Az.topLeftCorner(n, n) = sys.A + sys.B * sys.K_t;
  dyn.Az.topRightCorner(n, d) = sys.B * G;
  dyn.Az.bottomRightCorner(d, d).setIdentity();
  dyn.bz = Eigen::VectorXd::Zero(n + d);
  dyn.bz.head(n) = sys.B * g;
  if (sys.include_s) dyn.bz.head(n) += sys.s;
  return dyn;
}

Polytope tracking_constraints(const TrackingSystem& sys, double steady_state_margin) {
  throw_if_error(sys.validate());
  if (!(steady_state_margin >= 0)) throw InputError("steady_state_margin: must be >= 0");
  const Eigen::Index n = sys.A.rows(), m = sys.B.cols(), d = sys.steady.Lambda.cols();
  const SteadyState& ss = sys.steady;
  // x ∈ X
  Eigen::MatrixXd Mx = Eigen::MatrixXd::Zero(n, n + d);
  Mx.leftCols(n).setIdentity();
  const Polytope in_x = preimage(sys.X, Mx, Eigen::VectorXd::Zero(n));
  // K_t x + (Psi - K_t Lambda) theta + (Psi0 - K_t Lambda0) ∈ U
  Eigen::MatrixXd Mu(m, n + d);
  Mu << sys.K_t, ss.Psi - sys.K_t * ss.Lambda;
  const Polytope in_u = preimage(sys.U, Mu, ss.Psi0 - sys.K_t * ss.Lambda0);
  // Lambda theta + Lambda0 ∈ X, Psi theta + Psi0 ∈ U (tightened)
  Eigen::MatrixXd Lx = Eigen::MatrixXd::Zero(n, n + d), Lu = Eigen::MatrixXd::Zero(m, n + d);
  Lx.rightCols(d) = ss.Lambda;
  Lu.rightCols(d) = ss.Psi;
  Polytope ss_x = preimage(sys.X, Lx, ss.Lambda0);
  Polytope ss_u = preimage(sys.U, Lu, ss.Psi0);
  if (steady_state_margin > 0) {
    // Tighten in the units of x and u: shrink X and U themselves, then map.
    ss_x = preimage(tightened(sys.X, steady_state_margin), Lx, ss.Lambda0);
    ss_u = preimage(tightened(sys.U, steady_state_margin), Lu, ss.Psi0);
  }
  return stack({in_x, in_u, ss_x, ss_u});
}

Polytope one_step_tracking_set(const TrackingSystem& sys, const PolytopeSettings& settings) {
  const Polytope Z = tracking_constraints(sys, 0);
  const Eigen::Index n = sys.A.rows(), d = sys.steady.Lambda.cols();
  const AugmentedDynamics dyn = augmented_dynamics(sys);
  // next x = (A + B K_t) x + B (Psi - K_t Lambda) theta + offset ∈ X ⊖ W
  const Polytope XW = pontryagin_difference_box(sys.X, sys.w_lower, sys.w_upper);
  const Polytope next = preimage(XW, dyn.Az.topRows(n), dyn.bz.head(n));
  (void)d;
  return remove_redundant(shrink_by_w(stack({Z, next}), sys), settings);
}

Error MaximalSetSettings::validate() const {
  if (max_iterations < 1) return Error::settings("max_iterations: must be >= 1");
  if (!(steady_state_margin >= 0) || !std::isfinite(steady_state_margin))
    return Error::settings("steady_state_margin: must be a finite number >= 0");
  return polytope.validate();
}

std::string_view to_string(MaximalSetStatus status) {
  switch (status) {
    case MaximalSetStatus::Converged: return "converged";
    case MaximalSetStatus::NotConverged: return "not_converged";
    case MaximalSetStatus::Empty: return "empty";
    case MaximalSetStatus::LpFailed: return "lp_failed";
  }
  return "lp_failed";
}

MaximalSetResult maximal_tracking_set(const TrackingSystem& sys, const MaximalSetSettings& settings) {
  throw_if_error(settings.validate());
  const AugmentedDynamics dyn = augmented_dynamics(sys);
  MaximalSetResult result;
  try {
    Polytope O = tracking_constraints(sys, settings.steady_state_margin);
    if (is_empty(O, settings.polytope)) {
      result.status = MaximalSetStatus::Empty;
      result.set = normalized(O);
      return result;
    }
    O = remove_redundant(O, settings.polytope);
    result.set = O;
    result.rows.push_back(O.rows());
    for (int k = 0; k < settings.max_iterations; ++k) {
      // pre(O ⊖ W) = {z : Az z + bz ∈ O ⊖ (W x {0})}
      const Polytope pre = preimage(shrink_by_w(O, sys), dyn.Az, dyn.bz);
      result.iterations = k + 1;
      const Containment c = contains(pre, O, settings.polytope);
      if (c.inner_empty) {
        result.status = MaximalSetStatus::Empty;
        return result;
      }
      if (c.contained) {  // O ⊆ pre(O ⊖ W): O is the fixed point
        result.status = MaximalSetStatus::Converged;
        return result;
      }
      const Polytope next = intersect(O, pre);
      if (is_empty(next, settings.polytope)) {
        result.status = MaximalSetStatus::Empty;
        result.set = normalized(next);
        return result;
      }
      O = remove_redundant(next, settings.polytope);
      result.set = O;
      result.rows.push_back(O.rows());
    }
    result.status = MaximalSetStatus::NotConverged;
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e) != nullptr) throw;
    result.status = MaximalSetStatus::LpFailed;
  }
  return result;
}

}  // namespace lbmpc::design
