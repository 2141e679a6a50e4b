#pragma once
// A small wrapper around GLPK's simplex for the polytope operations of the design tools:
// maximise c'x subject to H x <= h, x free. Rows are scaled to unit 2-norm before they reach GLPK
// (the right-hand side with them), GLPK's terminal output is off, and every outcome GLPK can give
// is mapped to an explicit status; a failed simplex is retried from a fresh basis with the dual
// method and then with exact arithmetic before it is reported as Failed.
#include <Eigen/Dense>
#include <vector>

#include "lbmpc/design/polytope.hpp"

struct glp_prob;

namespace lbmpc::detail {

using design::LpResult;

class DesignLp {
 public:
  /// The feasible set {x : H x <= h}; H and h must be finite.
  DesignLp(const Eigen::MatrixXd& H, const Eigen::VectorXd& h);
  ~DesignLp();
  DesignLp(const DesignLp&) = delete;
  DesignLp& operator=(const DesignLp&) = delete;

  /// Maximises c'x; the value is in the original (unscaled) units of c.
  LpResult maximise(const Eigen::VectorXd& c);
  /// Drops row i from the constraints (it becomes free) or brings it back.
  void set_active(int i, bool active);
  /// Sets the right-hand side of row i (original units).
  void set_rhs(int i, double rhs);
  /// Appends the row a'x <= b (scaled like the others) and returns its index; the simplex keeps
  /// its basis, so a sequence of add-then-maximise costs a few pivots each.
  int add_row(const Eigen::VectorXd& a, double b);
  /// Number of rows (given at construction or added).
  [[nodiscard]] int rows() const { return static_cast<int>(scale_.size()); }

 private:
  glp_prob* lp_ = nullptr;
  std::vector<double> scale_;  // 1 / ||H_i||, or 0 for a zero row
  std::vector<double> rhs_;    // scaled right-hand sides
  int n_ = 0;
};

}  // namespace lbmpc::detail
