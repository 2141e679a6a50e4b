#pragma once
// max c'x over {x : H x <= h} for the design's LPs, which have few variables (d = n + m, a few
// dozen at most) and many rows (hundreds to thousands), by a dense dual simplex over the vertices
// of the set: the active set is d rows, each step costs one d x d LU and one pass over the rows,
// and the start (a vertex of an artificial box) needs no phase 1. GLPK, whose cost per solve grows
// faster than linearly with the rows (0.4 ms at 1000 rows against 7 us at 50 on the design
// machine), is the fallback when the active set turns singular or the method cycles.
#include <Eigen/Dense>
#include <vector>

#include "lbmpc/design/polytope.hpp"

namespace lbmpc::detail {

/// Rows of H must have unit norm (or be zero) and be finite. `alive` (empty: every row) marks
/// the rows that count; `exclude` (-1: none) is left out as well. An optimum beyond
/// `unbounded_at` in any coordinate is reported Unbounded.
design::LpResult maximise_over_rows(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& h,
                                    const Eigen::VectorXd& c, const std::vector<bool>& alive = {}, int exclude = -1,
                                    double unbounded_at = 1e6);

/// The active rows of the last optimum of `maximise_warm`, to start the next solve from.
struct LpWarmStart {
  std::vector<Eigen::Index> active;  ///< d entries: a row of H (>= 0) or a face of the box (< 0)
};

/// The same LP by a dense dual simplex that starts from `warm` when its rows
/// are still dual feasible for c: a sequence of LPs whose objectives drift slowly (the same row of
/// the maximal set's construction, one step of look-ahead later) costs a few pivots each. After
/// 4 d + 50 pivots it switches to Bland's rule against cycling; falls back to
/// `maximise_over_rows` after 20 d + 300 more, on a singular active set, or when the ratio test
/// finds nothing (an empty set is left to GLPK to prove).
design::LpResult maximise_warm(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& h,
                               const Eigen::VectorXd& c, LpWarmStart& warm, const std::vector<bool>& alive = {},
                               int exclude = -1, double unbounded_at = 1e6);

}  // namespace lbmpc::detail
