#pragma once
// max c'x over {x : H x <= h} for the design's LPs, which have few variables and many rows, by
// constraint generation: GLPK solves the LP over a small working set of rows (the rows most
// aligned with c and with each axis, inside an artificial box), the optimum is checked against
// every row, the most violated rows join the working set, and it repeats until the optimum
// satisfies them all -- then it is the optimum of the whole LP. GLPK's cost per solve grows
// faster than linearly with the rows (0.4 ms at 1000 rows against 7 us at 50 on the design
// machine), so this keeps every solve small. The answer is the full LP's: a subset's maximum
// bounds the whole set's from above and is attained by a point of the whole set only when they
// agree.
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

}  // namespace lbmpc::detail
