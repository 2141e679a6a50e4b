// Constraint generation over GLPK (see src/detail/row_lp.hpp).
#include "detail/row_lp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "detail/design_lp.hpp"

namespace lbmpc::detail {
namespace {

// A point may violate a row by this much (rows of unit norm: a distance) and still count as
// inside; GLPK's own feasibility tolerance is 1e-7 relative, so its optima sit within it.
constexpr double kViolation = 1e-9;
// Smallest pivot the dense method's ratio test accepts.
constexpr double kPivot = 1e-11;

}  // namespace

design::LpResult maximise_over_rows(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& h,
                                    const Eigen::VectorXd& c, const std::vector<bool>& alive, int exclude,
                                    double unbounded_at) {
  const Eigen::Index m = H.rows(), d = H.cols();
  auto counts = [&](Eigen::Index i) {
    return i != exclude && (alive.empty() || alive[static_cast<std::size_t>(i)]);
  };
  std::vector<bool> in(static_cast<std::size_t>(m), false);
  std::vector<Eigen::Index> start;
  // The rows most aligned with c, and with each axis in both directions: a guess at the active
  // rows of the optimum and a set that is bounded in most directions.
  auto best_along = [&](const Eigen::VectorXd& dir, int how_many) {
    const Eigen::VectorXd score = H * dir;
    std::vector<Eigen::Index> idx;
    for (Eigen::Index i = 0; i < m; ++i)
      if (counts(i) && !in[static_cast<std::size_t>(i)]) idx.push_back(i);
    const auto k = std::min<std::size_t>(static_cast<std::size_t>(how_many), idx.size());
    std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx.end(),
                      [&](Eigen::Index a, Eigen::Index b) { return score[a] > score[b]; });
    for (std::size_t q = 0; q < k; ++q) {
      in[static_cast<std::size_t>(idx[q])] = true;
      start.push_back(idx[q]);
    }
  };
  if (c.norm() > 0) best_along(c, static_cast<int>(2 * d));
  for (Eigen::Index j = 0; j < d; ++j)
    for (double sign : {1.0, -1.0}) best_along(sign * Eigen::VectorXd::Unit(d, j), 1);
  // The artificial box keeps the working LP bounded.
  Eigen::MatrixXd W0(2 * d + static_cast<Eigen::Index>(start.size()), d);
  Eigen::VectorXd w0(W0.rows());
  W0.topRows(d).setIdentity();
  W0.middleRows(d, d) = -Eigen::MatrixXd::Identity(d, d);
  w0.head(2 * d).setConstant(unbounded_at);
  for (std::size_t q = 0; q < start.size(); ++q) {
    W0.row(2 * d + static_cast<Eigen::Index>(q)) = H.row(start[q]);
    w0[2 * d + static_cast<Eigen::Index>(q)] = h[start[q]];
  }
  DesignLp lp(W0, w0);
  std::vector<std::pair<double, Eigen::Index>> violated;
  for (int round = 0; round <= m; ++round) {
    design::LpResult r = lp.maximise(c);
    if (r.status != design::LpStatus::Optimal) return r;  // infeasible subset: infeasible set; failed: failed
    const Eigen::VectorXd slack = H * r.x - h;
    violated.clear();
    for (Eigen::Index i = 0; i < m; ++i)
      if (counts(i) && !in[static_cast<std::size_t>(i)] && slack[i] > kViolation) violated.emplace_back(slack[i], i);
    if (violated.empty()) {
      if (r.x.cwiseAbs().maxCoeff() >= 0.5 * unbounded_at) r.status = design::LpStatus::Unbounded;
      return r;
    }
    // The most violated rows first, a few at a time: each round cuts the optimum off.
    const auto k = std::min<std::size_t>(violated.size(), static_cast<std::size_t>(std::max<Eigen::Index>(2, d / 2)));
    std::partial_sort(violated.begin(), violated.begin() + static_cast<std::ptrdiff_t>(k), violated.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t q = 0; q < k; ++q) {
      in[static_cast<std::size_t>(violated[q].second)] = true;
      lp.add_row(H.row(violated[q].second).transpose(), h[violated[q].second]);
    }
  }
  return design::LpResult{};  // unreachable: every row would have joined
}

design::LpResult maximise_warm(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& h,
                               const Eigen::VectorXd& c, LpWarmStart& warm, const std::vector<bool>& alive, int exclude,
                               double unbounded_at) {
  const Eigen::Index m = H.rows(), d = H.cols();
  auto counts = [&](Eigen::Index i) { return i != exclude && (alive.empty() || alive[static_cast<std::size_t>(i)]); };
  design::LpResult result;
  if (d == 0) {
    result.status = design::LpStatus::Optimal;
    for (Eigen::Index i = 0; i < m; ++i)
      if (counts(i) && h[i] < -kViolation) result.status = design::LpStatus::Infeasible;
    result.x.resize(0);
    return result;
  }
  // The active set: d rows, each a row of H (index >= 0) or a face of the artificial box
  // (-1 - j for x_j <= B, -1 - d - j for -x_j <= B). Start at the box's vertex that maximises c:
  // its multipliers |c_j| are >= 0, so the start is dual feasible; each step brings in the most
  // violated row and lets go of the active row the ratio test picks, keeping the multipliers >= 0
  // (the dual simplex method on the LP in inequality form). Every quantity is recomputed from a
  // fresh LU of the d x d active rows, so errors do not accumulate.
  std::vector<Eigen::Index> active(static_cast<std::size_t>(d));
  for (Eigen::Index j = 0; j < d; ++j) active[static_cast<std::size_t>(j)] = c[j] >= 0 ? -1 - j : -1 - d - j;
  Eigen::MatrixXd B(d, d);
  Eigen::VectorXd b(d), x(d), lambda(d), alpha(d), slack(m);
  auto row_of = [&](Eigen::Index a, Eigen::Index k) {
    if (a >= 0) {
      B.row(k) = H.row(a);
      b[k] = h[a];
    } else {
      const Eigen::Index j = (-1 - a) % d;
      const double sign = (-1 - a) < d ? 1.0 : -1.0;
      B.row(k).setZero();
      B(k, j) = sign;
      b[k] = unbounded_at;
    }
  };
  std::vector<bool> in(static_cast<std::size_t>(m), false);
  // The warm start: the last optimum's active rows, if they are still d valid rows. Dual feasible
  // for this c (multipliers >= 0): the dual simplex below continues from them. Otherwise, if their
  // vertex still satisfies every row, primal simplex steps from it (a new objective near the old
  // one is a few pivots away); failing both, the box.
  if (static_cast<Eigen::Index>(warm.active.size()) == d &&
      std::all_of(warm.active.begin(), warm.active.end(), [&](Eigen::Index a) { return a < m && (a < 0 || counts(a)); })) {
    for (Eigen::Index k = 0; k < d; ++k) row_of(warm.active[static_cast<std::size_t>(k)], k);
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(B);
    if (std::abs(lu.determinant()) > 1e-12) {
      std::vector<Eigen::Index> cand = warm.active;
      x = lu.solve(b);
      lambda = lu.transpose().solve(c);
      slack.noalias() = H * x - h;
      double worst_slack = -std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < m; ++i)
        if (counts(i)) worst_slack = std::max(worst_slack, slack[i]);
      const bool primal_feasible = x.allFinite() && worst_slack <= kViolation &&
                                   x.cwiseAbs().maxCoeff() <= unbounded_at * (1 + 1e-12);
      const double eps = 1e-12 * std::max(1.0, c.norm());
      for (Eigen::Index step = 0; primal_feasible && lambda.allFinite() && step < 4 * d + 50; ++step) {
        Eigen::Index k_out = 0;
        lambda.minCoeff(&k_out);
        if (lambda[k_out] >= -eps) break;  // optimal for c: hand the active set to the loop below
        // Leave face k_out: B p = -e_k keeps the other active rows tight, c'p = -lambda_k > 0.
        const Eigen::VectorXd p = lu.solve(-Eigen::VectorXd::Unit(d, k_out));
        const Eigen::VectorXd Hp = H * p;
        double t = std::numeric_limits<double>::infinity();
        Eigen::Index enter = std::numeric_limits<Eigen::Index>::min();
        std::vector<bool> is_active(static_cast<std::size_t>(m), false);
        for (Eigen::Index a : cand)
          if (a >= 0) is_active[static_cast<std::size_t>(a)] = true;
        for (Eigen::Index i = 0; i < m; ++i)
          if (counts(i) && !is_active[static_cast<std::size_t>(i)] && Hp[i] > kPivot) {
            const double ti = std::max(-slack[i], 0.0) / Hp[i];
            if (ti < t) {
              t = ti;
              enter = i;
            }
          }
        for (Eigen::Index j = 0; j < d; ++j)
          for (double sign : {1.0, -1.0}) {
            const Eigen::Index face = sign > 0 ? -1 - j : -1 - d - j;
            if (std::find(cand.begin(), cand.end(), face) != cand.end() || sign * p[j] <= kPivot) continue;
            const double tj = std::max(unbounded_at - sign * x[j], 0.0) / (sign * p[j]);
            if (tj < t) {
              t = tj;
              enter = face;
            }
          }
        if (enter == std::numeric_limits<Eigen::Index>::min()) break;  // cannot happen inside the box
        cand[static_cast<std::size_t>(k_out)] = enter;
        for (Eigen::Index k = 0; k < d; ++k) row_of(cand[static_cast<std::size_t>(k)], k);
        lu.compute(B);
        if (!(std::abs(lu.determinant()) > 1e-12)) break;
        x = lu.solve(b);
        lambda = lu.transpose().solve(c);
        slack.noalias() = H * x - h;
        bool drifted = false;
        for (Eigen::Index i = 0; i < m && !drifted; ++i) drifted = counts(i) && slack[i] > 1e3 * kViolation;
        if (drifted) break;  // restart from the box
      }
      if (lambda.allFinite() && lambda.minCoeff() >= -1e-12 * std::max(1.0, c.norm())) {
        active = cand;
        for (Eigen::Index a : active)
          if (a >= 0) in[static_cast<std::size_t>(a)] = true;
      }
    }
  }
  // The most violated row enters, the ratio test's first minimum leaves: fast, but degenerate
  // vertices (ties at zero multipliers, common in redundancy tests) can make it cycle. After
  // `greedy_steps` the rules turn to Bland's (the violated row of lowest index enters; among tied
  // ratios the active row of lowest index leaves), which cannot cycle; GLPK is the last resort.
  // On the 4-mass chain's maximal set (d = 11, 800 rows) the extra steps cut GLPK's fallbacks
  // from 495 to 93 of 5600 LPs. (A longer greedy phase is a little faster there and a little
  // slower on the quadrotor's; Bland's rule is what makes the cap rarely reached.)
  const Eigen::Index greedy_steps = 4 * d + 50;
  const Eigen::Index max_steps = greedy_steps + 20 * d + 300;
  auto bland_id = [&](Eigen::Index a) { return a >= 0 ? a : m + (-1 - a); };  // box faces after rows
  for (Eigen::Index step = 0; step < max_steps; ++step) {
    const bool bland = step >= greedy_steps;
    for (Eigen::Index k = 0; k < d; ++k) row_of(active[static_cast<std::size_t>(k)], k);
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(B);
    x = lu.solve(b);
    lambda = lu.transpose().solve(c);
    if (!x.allFinite() || !lambda.allFinite()) break;  // singular active set: let GLPK do it
    slack.noalias() = H * x - h;
    Eigen::Index enter = -1;
    double worst = kViolation;
    for (Eigen::Index i = 0; i < m; ++i)
      if (counts(i) && !in[static_cast<std::size_t>(i)] && slack[i] > worst) {
        worst = slack[i];
        enter = i;
        if (bland) break;  // the first violated row
      }
    if (enter < 0) {
      result.status = design::LpStatus::Optimal;
      // A face of the box that carries weight at the optimum: the set reaches it, so the LP is
      // unbounded (or its optimum lies beyond `unbounded_at`).
      for (Eigen::Index k = 0; k < d; ++k)
        if (active[static_cast<std::size_t>(k)] < 0 && lambda[k] > 1e-9 * std::max(1.0, c.norm()))
          result.status = design::LpStatus::Unbounded;
      result.x = x;
      result.value = c.dot(x);
      warm.active = active;
      return result;
    }
    // H_enter = B' alpha: how the entering row is made of the active ones.
    alpha = lu.transpose().solve(H.row(enter).transpose());
    Eigen::Index leave = -1;
    double ratio = std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k < d; ++k)
      if (alpha[k] > kPivot) {
        const double r = std::max(lambda[k], 0.0) / alpha[k];
        bool take = r < ratio;
        if (bland && leave >= 0) {
          const double tie = 1e-12 * std::max(1.0, ratio);
          take = r < ratio - tie || (r <= ratio + tie && bland_id(active[static_cast<std::size_t>(k)]) <
                                                             bland_id(active[static_cast<std::size_t>(leave)]));
        }
        if (take) {
          ratio = std::min(r, ratio);
          leave = k;
        }
      }
    if (leave < 0) break;  // an empty set, or a numerically doubtful step: GLPK decides
    const Eigen::Index out = active[static_cast<std::size_t>(leave)];
    if (out >= 0) in[static_cast<std::size_t>(out)] = false;
    active[static_cast<std::size_t>(leave)] = enter;
    in[static_cast<std::size_t>(enter)] = true;
  }
  warm.active.clear();
  return maximise_over_rows(H, h, c, alive, exclude, unbounded_at);  // slow start, cycling or a singular active set
}

}  // namespace lbmpc::detail
