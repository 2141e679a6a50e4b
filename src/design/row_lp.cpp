// Constraint generation over GLPK (see src/detail/row_lp.hpp).
#include "detail/row_lp.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "detail/design_lp.hpp"

namespace lbmpc::detail {
namespace {

// A point may violate a row by this much (rows of unit norm: a distance) and still count as
// inside; GLPK's own feasibility tolerance is 1e-7 relative, so its optima sit within it.
constexpr double kViolation = 1e-9;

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

}  // namespace lbmpc::detail
