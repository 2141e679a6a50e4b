#pragma once
/// \file polytope.hpp
/// Polytopes in halfspace form {x : H x <= h} and the operations the terminal-set design needs:
/// intersection, affine preimage, Pontryagin difference (support functions by LP), redundancy
/// removal, emptiness and containment tests. Every LP is solved by GLPK's simplex; nothing
/// enumerates vertices, so 13-dimensional sets with hundreds of rows are cheap.
#include <Eigen/Dense>
#include <string_view>

#include "lbmpc/error.hpp"

namespace lbmpc::design {

/// Outcome of one linear program.
enum class LpStatus {
  Optimal,     ///< finite optimum found
  Unbounded,   ///< the objective is unbounded on the feasible set
  Infeasible,  ///< the feasible set is empty
  Failed,      ///< GLPK could not solve it (numerical trouble, even after retries)
};
/// Lower-case name ("optimal", "unbounded", "infeasible", "failed").
std::string_view to_string(LpStatus status);

/// Result of `maximise c'x` over a polytope.
struct LpResult {
  LpStatus status = LpStatus::Failed;  ///< outcome
  double value = 0;                    ///< optimal value (valid when Optimal)
  Eigen::VectorXd x;                   ///< a maximiser (valid when Optimal)
};

/// {x : H x <= h}. Rows may be redundant; an empty H (0 rows) is the whole space.
struct Polytope {
  Eigen::MatrixXd H;  ///< rows x dim
  Eigen::VectorXd h;  ///< rows

  /// Dimension of the space (columns of H).
  [[nodiscard]] int dim() const { return static_cast<int>(H.cols()); }
  /// Number of halfspaces.
  [[nodiscard]] int rows() const { return static_cast<int>(H.rows()); }
  /// Shapes agree and every entry is finite; the message starts with `field`.
  [[nodiscard]] Error validate(const std::string& field = "polytope") const;
  /// The box lower <= x <= upper; infinite bounds give no row. lower <= upper entrywise.
  static Polytope box(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper);
  /// The whole space R^dim (no rows).
  static Polytope whole_space(int dim);
};

/// Tolerances of the LP-based operations.
struct PolytopeSettings {
  /// A row i is redundant when max H_i x over the other rows is <= h_i + tolerance (rows scaled
  /// to unit 2-norm, so this is a distance in the units of x). Also the containment tolerance.
  double tolerance = 1e-9;
  /// Checks the field ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// max c'x over P (c has P.dim() entries). Throws InputError on a size mismatch.
LpResult maximise(const Polytope& P, const Eigen::VectorXd& c);
/// Support function h_P(d) = max d'x over P (the status says when it is not finite).
LpResult support(const Polytope& P, const Eigen::VectorXd& d);

/// A ∩ B (rows stacked). Same dimension required.
Polytope intersect(const Polytope& a, const Polytope& b);
/// Preimage {x : M x + c ∈ P} (M is P.dim() x k; the result lives in R^k).
Polytope preimage(const Polytope& P, const Eigen::MatrixXd& M, const Eigen::VectorXd& c);
/// Pontryagin difference P ⊖ W = {x : x + w ∈ P for all w ∈ W}: h_i - h_W(H_i) row by row, by LP.
/// Throws InputError when W is empty or unbounded in a direction of a row of P.
Polytope pontryagin_difference(const Polytope& P, const Polytope& W);
/// Support function of the box [lower, upper] in direction d: max over the box of d'x, i.e.
/// sum_j max(d_j lower_j, d_j upper_j) (finite bounds, same sizes; not checked).
double box_support(const Eigen::VectorXd& d, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper);
/// P ⊖ box(lower, upper) in closed form (finite bounds required, lower <= upper).
Polytope pontryagin_difference_box(const Polytope& P, const Eigen::VectorXd& lower,
                                   const Eigen::VectorXd& upper);
/// Rows scaled to unit 2-norm (zero rows are dropped when 0 <= h_i, kept otherwise).
Polytope normalized(const Polytope& P);
/// The same set with rows scaled to unit 2-norm, duplicate rows merged and every row whose
/// removal leaves the set unchanged (up to `settings.tolerance`) removed, one LP per row.
/// An empty set is returned unchanged (normalised). Throws std::runtime_error if an LP fails.
Polytope remove_redundant(const Polytope& P, const PolytopeSettings& settings = {});

/// Largest ball inside P: the centre and radius (radius < 0 when P is empty; status Unbounded
/// when P contains arbitrarily large balls).
struct ChebyshevBall {
  LpStatus status = LpStatus::Failed;  ///< outcome of the LP
  Eigen::VectorXd center;              ///< centre (valid when Optimal)
  double radius = 0;                   ///< radius (valid when Optimal)
};
/// Chebyshev ball of P, one LP.
ChebyshevBall chebyshev_ball(const Polytope& P);
/// True when P has no point (its LP is infeasible, or its largest ball has radius below -tolerance).
bool is_empty(const Polytope& P, const PolytopeSettings& settings = {});

/// Result of `inner ⊆ outer`.
struct Containment {
  bool contained = false;  ///< every row of `outer` holds on `inner` up to the tolerance
  /// Largest (max over inner of H_i x) - h_i over the rows of `outer`, rows scaled to unit
  /// 2-norm (a distance in the units of x): <= tolerance when contained; +inf when unbounded.
  double max_violation = 0;
  bool inner_empty = false;  ///< inner is empty (then it is contained in anything)
};
/// Checks inner ⊆ outer by one LP per row of `outer`. Throws std::runtime_error if an LP fails.
Containment contains(const Polytope& outer, const Polytope& inner, const PolytopeSettings& settings = {});
/// Largest violation max_i (H_i x - h_i) / ||H_i|| of a point (<= 0 inside).
double violation(const Polytope& P, const Eigen::VectorXd& x);

}  // namespace lbmpc::design
