// Terminal sets for tracking (see terminal_set.hpp). All sets live in z = (x, theta); the
// disturbance acts on x only, so "⊖ (W x {0})" is the closed-form box difference with zero bounds
// on theta.
#include "lbmpc/design/terminal_set.hpp"

#include <algorithm>
#include <memory>
#include <cmath>
#include <stdexcept>
#include <string>

#include "detail/checks.hpp"
#include "detail/row_lp.hpp"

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

// P ⊖ (D W x {0}) for a polytope in z = (x, theta) (or in x alone: its first n columns are x).
Polytope shrink_by_w(const Polytope& P, const TrackingSystem& sys) {
  const Eigen::Index n = sys.A.rows();
  Polytope out = P;
  for (int i = 0; i < P.rows(); ++i) out.h[i] -= disturbance_support(sys, P.H.row(i).head(n).transpose());
  return out;
}

// Support of the limit tube ⊕_{k>=0} (A + B K_t)^k D W in direction a: the series of supports,
// summed until its terms fall below 1e-14 of the first (A + B K_t is Schur stable, so they decay
// geometrically; the margin on top dwarfs what is cut off).
double limit_tube_support(const TrackingSystem& sys, const Eigen::MatrixXd& Acl_t, Eigen::VectorXd a) {
  double total = 0, first = -1;
  for (int k = 0; k < 100000; ++k) {
    const double term = disturbance_support(sys, a);
    if (first < 0) first = std::abs(term) + a.norm();
    total += term;
    if (a.norm() <= 1e-14 * std::max(first, 1e-300)) break;
    a = Acl_t.transpose() * a;
  }
  return total;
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
  if (disturbance_map.size() != 0) LBMPC_RETURN_IF_ERROR(detail::check_matrix("disturbance_map", disturbance_map, n, n));
  return Error::none();
}

double disturbance_support(const TrackingSystem& sys, const Eigen::VectorXd& a) {
  const Eigen::VectorXd d = sys.disturbance_map.size() != 0 ? Eigen::VectorXd(sys.disturbance_map.transpose() * a) : a;
  return box_support(d, sys.w_lower, sys.w_upper);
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
  const Polytope XW = shrink_by_w(sys.X, sys);
  const Polytope next = preimage(XW, dyn.Az.topRows(n), dyn.bz.head(n));
  (void)d;
  return remove_redundant(shrink_by_w(stack({Z, next}), sys), settings);
}

Polytope robust_tracking_constraints(const TrackingSystem& sys, double steady_state_margin) {
  const Polytope Z = tracking_constraints(sys, 0);
  const Eigen::Index n = sys.A.rows();
  const Eigen::MatrixXd Acl_t = augmented_dynamics(sys).Az.topLeftCorner(n, n);
  const Eigen::Index moving = sys.X.rows() + sys.U.rows();
  Polytope C{Z.H.topRows(moving), Z.h.head(moving)};
  Polytope steady{Z.H.bottomRows(Z.rows() - moving), Z.h.tail(Z.rows() - moving)};
  // Row i of X (or U) as a steady-state row: F (Lambda theta + Lambda0) <= f - the limit tube's
  // support along F (along K_t' F for an input row) - margin ||F||.
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < sys.X.rows(); ++i, ++r) {
    const Eigen::VectorXd F = sys.X.H.row(i).transpose();
    steady.h[r] -= limit_tube_support(sys, Acl_t, F) + steady_state_margin * F.norm();
  }
  for (Eigen::Index i = 0; i < sys.U.rows(); ++i, ++r) {
    const Eigen::VectorXd F = sys.U.H.row(i).transpose();
    steady.h[r] -= limit_tube_support(sys, Acl_t, sys.K_t.transpose() * F) + steady_state_margin * F.norm();
  }
  // Unit rows; the moving rows keep their count (a zero moving row cannot occur: X and U rows
  // are non-zero, the law's rows may be zero only for a zero U row).
  C = Polytope{C.H, C.h};
  for (Eigen::Index i = 0; i < C.rows(); ++i) {
    const double norm = C.H.row(i).norm();
    if (norm > 0) {
      C.H.row(i) /= norm;
      C.h[i] /= norm;
    }
  }
  return intersect(C, normalized(steady));
}

Polytope minus_disturbance(const Polytope& P, const TrackingSystem& sys) {
  throw_if_error(sys.validate());
  if (P.dim() != sys.A.rows() + sys.steady.Lambda.cols()) throw InputError("minus_disturbance: P must live in (x, theta)");
  return shrink_by_w(P, sys);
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
  const Eigen::Index n = sys.A.rows(), d = sys.steady.Lambda.cols();
  const double tol = settings.polytope.tolerance;
  MaximalSetResult result;
  try {
    // Step 0: x ∈ X and the terminal law's input ∈ U (rows of unit norm, the first X.rows() +
    // U.rows() of the admissible set), then the steady states, tightened by the limit tube and the
    // margin. The steady-state rows only involve theta, which the dynamics keep constant, so they
    // are stated once.
    const Polytope admissible = robust_tracking_constraints(sys, settings.steady_state_margin);
    const Eigen::Index moving = sys.X.rows() + sys.U.rows();
    const Polytope C{admissible.H.topRows(moving), admissible.h.head(moving)};
    const Polytope steady{admissible.H.bottomRows(admissible.rows() - moving), admissible.h.tail(admissible.rows() - moving)};
    // The rows kept so far, unit norm, in a matrix that grows by doubling; every redundancy test
    // is an LP over them (detail/row_lp.hpp: warm-started dense simplex, GLPK as the fallback).
    Eigen::MatrixXd kept_H(64, n + d);
    Eigen::VectorXd kept_h(64);
    Eigen::Index kept = 0;
    // For a row kept after its redundancy LP: that LP's optimal active rows. They are optimal for
    // the same objective over fewer rows, hence dual feasible for the final pass's LP of the row,
    // which then only pivots in the later rows that cut the old optimum off.
    std::vector<detail::LpWarmStart> found;
    auto keep = [&](const Eigen::VectorXd& a, double b, const detail::LpWarmStart& start = {}) {
      found.push_back(start);
      if (kept == kept_H.rows()) {
        kept_H.conservativeResize(2 * kept, Eigen::NoChange);
        kept_h.conservativeResize(2 * kept);
      }
      const double norm = a.norm();
      const double scale = norm > 0 ? 1.0 / norm : 1.0;  // a zero row (0 <= b < 0) stays: it empties the set
      kept_H.row(kept) = a.transpose() * scale;
      kept_h[kept] = b * scale;
      ++kept;
    };
    auto maximise_kept = [&](const Eigen::VectorXd& c) {
      return detail::maximise_over_rows(kept_H.topRows(kept), kept_h.head(kept), c);
    };
    for (int i = 0; i < steady.rows(); ++i) keep(steady.H.row(i).transpose(), steady.h[i]);
    for (int i = 0; i < C.rows(); ++i) keep(C.H.row(i).transpose(), C.h[i]);
    const LpResult feasible = maximise_kept(Eigen::VectorXd::Zero(n + d));
    ++result.lps;
    result.rows.push_back(static_cast<int>(kept));
    auto finish = [&](MaximalSetStatus status) {
      Polytope all{kept_H.topRows(kept), kept_h.head(kept)};
      result.status = status;
      if (status == MaximalSetStatus::Converged && settings.minus_disturbance) all = shrink_by_w(all, sys);
      if (status == MaximalSetStatus::Converged) {
        // Redundancy removal, one LP per row against the rows still alive, each started from the
        // row's own redundancy test. Last row first: a row's start holds only rows kept before it,
        // none of which has been tested (and perhaps dropped) yet, so every start is valid.
        std::vector<bool> alive(static_cast<std::size_t>(kept), true);
        for (Eigen::Index q = kept - 1; q >= 0 && result.status == status; --q) {
          if (all.H.row(q).isZero(0)) {
            alive[static_cast<std::size_t>(q)] = all.h[q] < 0;  // 0 <= h: no constraint
            continue;
          }
          const LpResult r = detail::maximise_warm(all.H, all.h, all.H.row(q).transpose(),
                                                   found[static_cast<std::size_t>(q)], alive, static_cast<int>(q));
          ++result.lps;
          if (r.status == LpStatus::Failed || r.status == LpStatus::Infeasible) result.status = MaximalSetStatus::LpFailed;
          if (r.status == LpStatus::Optimal && r.value <= all.h[q] + tol) alive[static_cast<std::size_t>(q)] = false;
        }
        Eigen::Index count = 0;
        for (bool a : alive) count += a ? 1 : 0;
        result.set = Polytope{Eigen::MatrixXd(count, n + d), Eigen::VectorXd(count)};
        for (Eigen::Index q = 0, r = 0; q < kept; ++q)
          if (alive[static_cast<std::size_t>(q)]) {
            result.set.H.row(r) = all.H.row(q);
            result.set.h[r++] = all.h[q];
          }
      } else {
        result.set = normalized(all);
      }
      return result;
    };
    if (feasible.status == LpStatus::Infeasible) return finish(MaximalSetStatus::Empty);
    if (feasible.status == LpStatus::Failed) return finish(MaximalSetStatus::LpFailed);

    // Row i of step k + 1 points almost where row i of step k did: each row keeps its own warm
    // start, so most tests cost a few pivots.
    std::vector<detail::LpWarmStart> warm(static_cast<std::size_t>(C.rows()));
    Eigen::MatrixXd Mk = C.H;                           // C Az^k
    Eigen::VectorXd rhs = C.h;                          // d - offsets and tube of steps < k
    for (int k = 1; k <= settings.max_iterations; ++k) {
      for (Eigen::Index i = 0; i < Mk.rows(); ++i)
        rhs[i] -= Mk.row(i).dot(dyn.bz) + disturbance_support(sys, Mk.row(i).head(n).transpose());
      Mk = Mk * dyn.Az;
      result.iterations = k;
      bool all_redundant = true;
      for (Eigen::Index i = 0; i < Mk.rows(); ++i) {
        const Eigen::VectorXd a = Mk.row(i).transpose();
        const double norm = a.norm();
        if (norm <= 1e-13) {  // 0 <= rhs: holds or empties the set
          if (rhs[i] < -tol) return finish(MaximalSetStatus::Empty);
          continue;
        }
        const LpResult r =
            detail::maximise_warm(kept_H.topRows(kept), kept_h.head(kept), a, warm[static_cast<std::size_t>(i)]);
        ++result.lps;
        if (r.status == LpStatus::Infeasible) return finish(MaximalSetStatus::Empty);
        if (r.status == LpStatus::Failed) return finish(MaximalSetStatus::LpFailed);
        if (r.status == LpStatus::Optimal && r.value <= rhs[i] + tol * norm) continue;  // redundant
        keep(a, rhs[i], warm[static_cast<std::size_t>(i)]);
        all_redundant = false;
      }
      result.rows.push_back(static_cast<int>(kept));
      if (all_redundant) return finish(MaximalSetStatus::Converged);
    }
    // The last step's rows may have emptied the set.
    const LpResult last = maximise_kept(Eigen::VectorXd::Zero(n + d));
    ++result.lps;
    if (last.status == LpStatus::Infeasible) return finish(MaximalSetStatus::Empty);
    return finish(MaximalSetStatus::NotConverged);
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e) != nullptr) throw;
    result.status = MaximalSetStatus::LpFailed;
  }
  return result;
}

}  // namespace lbmpc::design
