// Halfspace-form polytope operations. Rows are scaled to unit norm; the LPs over a polytope's
// rows (redundancy, containment) go through the dense dual simplex of detail/row_lp.hpp, with
// GLPK (DesignLp) behind it and for the LPs of other shapes (Chebyshev ball, supports).
#include "lbmpc/design/polytope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "detail/checks.hpp"
#include "detail/design_lp.hpp"
#include "detail/row_lp.hpp"

namespace lbmpc::design {
namespace {

void require_same_dim(const Polytope& a, const Polytope& b, const char* what) {
  if (a.dim() != b.dim())
    throw InputError(std::string(what) + ": dimensions differ (" + std::to_string(a.dim()) + " and " +
                     std::to_string(b.dim()) + ")");
}

void require_valid(const Polytope& P, const char* what) { throw_if_error(P.validate(what)); }

}  // namespace

std::string_view to_string(LpStatus status) {
  switch (status) {
    case LpStatus::Optimal: return "optimal";
    case LpStatus::Unbounded: return "unbounded";
    case LpStatus::Infeasible: return "infeasible";
    case LpStatus::Failed: return "failed";
  }
  return "failed";
}

Error Polytope::validate(const std::string& field) const {
  if (H.rows() != h.size())
    return Error::dimensions(field + ".h: expected " + std::to_string(H.rows()) + " entries, got " +
                             std::to_string(h.size()));
  LBMPC_RETURN_IF_ERROR(detail::check_finite(field + ".H", H));
  return detail::check_finite(field + ".h", h);
}

Polytope Polytope::box(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  if (lower.size() != upper.size()) throw InputError("box: lower and upper differ in size");
  const Eigen::Index n = lower.size();
  Polytope P;
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::isnan(lower[i]) || std::isnan(upper[i])) throw InputError("box: bound " + std::to_string(i) + " is NaN");
    if (lower[i] > upper[i]) throw InputError("box: lower[" + std::to_string(i) + "] > upper[" + std::to_string(i) + "]");
    count += std::isfinite(upper[i]) + std::isfinite(lower[i]);
  }
  P.H = Eigen::MatrixXd::Zero(count, n);
  P.h.resize(count);
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    if (std::isfinite(upper[i])) {
      P.H(r, i) = 1;
      P.h[r++] = upper[i];
    }
  for (Eigen::Index i = 0; i < n; ++i)
    if (std::isfinite(lower[i])) {
      P.H(r, i) = -1;
      P.h[r++] = -lower[i];
    }
  return P;
}

Polytope Polytope::whole_space(int dim) { return {Eigen::MatrixXd(0, dim), Eigen::VectorXd(0)}; }

Error PolytopeSettings::validate() const {
  if (!(tolerance >= 0 && tolerance < 1)) return Error::settings("tolerance: must be in [0, 1)");
  return Error::none();
}

LpResult maximise(const Polytope& P, const Eigen::VectorXd& c) {
  require_valid(P, "maximise");
  if (c.size() != P.dim()) throw InputError("maximise: objective has " + std::to_string(c.size()) +
                                            " entries, the polytope dimension is " + std::to_string(P.dim()));
  detail::DesignLp lp(P.H, P.h);
  return lp.maximise(c);
}

LpResult support(const Polytope& P, const Eigen::VectorXd& d) { return maximise(P, d); }

Polytope intersect(const Polytope& a, const Polytope& b) {
  require_same_dim(a, b, "intersect");
  Polytope P;
  P.H.resize(a.rows() + b.rows(), a.dim());
  P.H << a.H, b.H;
  P.h.resize(a.rows() + b.rows());
  P.h << a.h, b.h;
  return P;
}

Polytope preimage(const Polytope& P, const Eigen::MatrixXd& M, const Eigen::VectorXd& c) {
  if (M.rows() != P.dim() || c.size() != P.dim())
    throw InputError("preimage: the map must have " + std::to_string(P.dim()) + " rows");
  return {P.H * M, P.h - P.H * c};
}

Polytope pontryagin_difference(const Polytope& P, const Polytope& W) {
  require_same_dim(P, W, "pontryagin_difference");
  require_valid(W, "pontryagin_difference: W");
  Polytope out = P;
  detail::DesignLp lp(W.H, W.h);
  for (int i = 0; i < P.rows(); ++i) {
    if (P.H.row(i).isZero(0)) continue;
    const LpResult r = lp.maximise(P.H.row(i).transpose());
    if (r.status == LpStatus::Infeasible) throw InputError("pontryagin_difference: W is empty");
    if (r.status == LpStatus::Unbounded)
      throw InputError("pontryagin_difference: W is unbounded along row " + std::to_string(i));
    if (r.status != LpStatus::Optimal) throw std::runtime_error("pontryagin_difference: support LP failed");
    out.h[i] -= r.value;
  }
  return out;
}

double box_support(const Eigen::VectorXd& d, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  double total = 0;
  for (Eigen::Index j = 0; j < d.size(); ++j) total += std::max(d[j] * lower[j], d[j] * upper[j]);
  return total;
}

Polytope pontryagin_difference_box(const Polytope& P, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  if (lower.size() != P.dim() || upper.size() != P.dim())
    throw InputError("pontryagin_difference_box: bounds must have " + std::to_string(P.dim()) + " entries");
  if (!lower.allFinite() || !upper.allFinite() || (lower.array() > upper.array()).any())
    throw InputError("pontryagin_difference_box: bounds must be finite with lower <= upper");
  Polytope out = P;
  for (int i = 0; i < P.rows(); ++i) out.h[i] -= box_support(P.H.row(i).transpose(), lower, upper);
  return out;
}

Polytope normalized(const Polytope& P) {
  require_valid(P, "normalized");
  std::vector<int> keep;
  for (int i = 0; i < P.rows(); ++i)
    if (P.H.row(i).norm() > 0 || P.h[i] < 0) keep.push_back(i);
  Polytope out{Eigen::MatrixXd(static_cast<Eigen::Index>(keep.size()), P.dim()),
               Eigen::VectorXd(static_cast<Eigen::Index>(keep.size()))};
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    const double norm = P.H.row(keep[k]).norm();
    const double sc = norm > 0 ? 1.0 / norm : 1.0;
    out.H.row(r) = P.H.row(keep[k]) * sc;
    out.h[r] = P.h[keep[k]] * sc;
  }
  return out;
}

Polytope remove_redundant(const Polytope& P, const PolytopeSettings& settings) {
  throw_if_error(settings.validate());
  Polytope Q = normalized(P);
  const int m = Q.rows();
  // Duplicates (same direction to 1e-12): keep the tightest. The LP test would drop only one of
  // two identical rows anyway, but merging them first saves LPs and avoids ties.
  std::vector<bool> alive(static_cast<std::size_t>(m), true);
  for (int i = 0; i < m; ++i) {
    if (!alive[static_cast<std::size_t>(i)]) continue;
    for (int k = i + 1; k < m; ++k)
      if (alive[static_cast<std::size_t>(k)] && (Q.H.row(i) - Q.H.row(k)).cwiseAbs().maxCoeff() <= 1e-12) {
        Q.h[i] = std::min(Q.h[i], Q.h[k]);
        alive[static_cast<std::size_t>(k)] = false;
      }
  }
  // An empty set has no meaningful irredundant form: return it as it is.
  {
    const LpResult feas = detail::maximise_over_rows(Q.H, Q.h, Eigen::VectorXd::Zero(Q.dim()), alive);
    if (feas.status == LpStatus::Infeasible) return Q;
    if (feas.status != LpStatus::Optimal) throw std::runtime_error("remove_redundant: feasibility LP failed");
  }
  for (int i = 0; i < m; ++i) {
    if (!alive[static_cast<std::size_t>(i)]) continue;
    if (Q.H.row(i).isZero(0)) {  // 0 <= h_i with h_i >= 0 (else the set would be empty)
      alive[static_cast<std::size_t>(i)] = false;
      continue;
    }
    // Do the other rows alone keep H_i x <= h_i?
    // The dense dual simplex from the box (a chained warm start would hold row i, left out here,
    // more often than not): about 100 pivots for the chain's 800 rows in 11 dimensions, 3x faster
    // than constraint generation over GLPK; 10 % slower on the quadrotor's 1755 rows in 13.
    detail::LpWarmStart from_box;
    const LpResult r = detail::maximise_warm(Q.H, Q.h, Q.H.row(i).transpose(), from_box, alive, i);
    if (r.status == LpStatus::Failed || r.status == LpStatus::Infeasible)
      throw std::runtime_error("remove_redundant: LP " + std::string(to_string(r.status)) + " at row " + std::to_string(i));
    if (r.status == LpStatus::Optimal && r.value <= Q.h[i] + settings.tolerance) alive[static_cast<std::size_t>(i)] = false;
  }
  std::vector<int> keep;
  for (int i = 0; i < m; ++i)
    if (alive[static_cast<std::size_t>(i)]) keep.push_back(i);
  Polytope out{Eigen::MatrixXd(static_cast<Eigen::Index>(keep.size()), Q.dim()),
               Eigen::VectorXd(static_cast<Eigen::Index>(keep.size()))};
  for (std::size_t k = 0; k < keep.size(); ++k) {
    out.H.row(static_cast<Eigen::Index>(k)) = Q.H.row(keep[k]);
    out.h[static_cast<Eigen::Index>(k)] = Q.h[keep[k]];
  }
  return out;
}

ChebyshevBall chebyshev_ball(const Polytope& P) {
  require_valid(P, "chebyshev_ball");
  const int n = P.dim();
  // max r  s.t.  H_i x + ||H_i|| r <= h_i,  r <= 1e6 (keeps a whole-space polytope bounded).
  Eigen::MatrixXd H(P.rows() + 1, n + 1);
  Eigen::VectorXd h(P.rows() + 1);
  H.setZero();
  H.topLeftCorner(P.rows(), n) = P.H;
  for (int i = 0; i < P.rows(); ++i) H(i, n) = P.H.row(i).norm();
  h.head(P.rows()) = P.h;
  H(P.rows(), n) = 1;
  h[P.rows()] = 1e6;
  detail::DesignLp lp(H, h);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n + 1);
  c[n] = 1;
  const LpResult r = lp.maximise(c);
  ChebyshevBall ball;
  ball.status = r.status;
  if (r.status == LpStatus::Optimal) {
    ball.center = r.x.head(n);
    ball.radius = r.x[n];
    if (ball.radius >= 1e6 * (1 - 1e-12)) ball.status = LpStatus::Unbounded;
  }
  return ball;
}

bool is_empty(const Polytope& P, const PolytopeSettings& settings) {
  throw_if_error(settings.validate());
  const ChebyshevBall ball = chebyshev_ball(P);
  if (ball.status == LpStatus::Failed) throw std::runtime_error("is_empty: LP failed");
  if (ball.status == LpStatus::Infeasible) return true;  // cannot happen (r is free), kept for safety
  return ball.status == LpStatus::Optimal && ball.radius < -settings.tolerance;
}

Containment contains(const Polytope& outer, const Polytope& inner, const PolytopeSettings& settings) {
  require_same_dim(outer, inner, "contains");
  throw_if_error(settings.validate());
  require_valid(outer, "contains: outer");
  require_valid(inner, "contains: inner");
  Containment c;
  c.max_violation = -std::numeric_limits<double>::infinity();
  const Polytope in = normalized(inner);
  // Every LP is over the same rows: each starts from the previous optimum (dual feasible when the
  // objectives are close, else primal steps from its vertex).
  detail::LpWarmStart warm;
  for (int i = 0; i < outer.rows(); ++i) {
    const double norm = outer.H.row(i).norm();
    if (norm == 0) {
      c.max_violation = std::max(c.max_violation, -outer.h[i]);
      continue;
    }
    const LpResult r = detail::maximise_warm(in.H, in.h, outer.H.row(i).transpose() / norm, warm);
    if (r.status == LpStatus::Infeasible) {
      c.inner_empty = true;
      c.contained = true;
      c.max_violation = -std::numeric_limits<double>::infinity();
      return c;
    }
    if (r.status == LpStatus::Unbounded) {
      c.max_violation = std::numeric_limits<double>::infinity();
      c.contained = false;
      return c;
    }
    if (r.status != LpStatus::Optimal) throw std::runtime_error("contains: LP failed at row " + std::to_string(i));
    c.max_violation = std::max(c.max_violation, r.value - outer.h[i] / norm);
  }
  c.contained = c.max_violation <= settings.tolerance;
  return c;
}

double violation(const Polytope& P, const Eigen::VectorXd& x) {
  if (x.size() != P.dim()) throw InputError("violation: point has the wrong size");
  double v = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < P.rows(); ++i) {
    const double norm = P.H.row(i).norm();
    const double r = P.H.row(i).dot(x) - P.h[i];
    v = std::max(v, norm > 0 ? r / norm : r);
  }
  return v;
}

}  // namespace lbmpc::design
