#pragma once
// Goldfarb-Idnani dual active-set method for  min 0.5 w'Hw + g'w  s.t.  G w <= b,  H SPD
// (D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly convex quadratic
// programs", Math. Programming 27, 1983). Private to the dense active-set solver.
//
// It keeps J = L^{-T} Q (H = L L') and the upper-triangular R with J' N_A = [R; 0] for the normals
// N_A of the active rows, updated by Givens rotations when a row is added or dropped (O(nw^2) each)
// instead of refactoring. Every iterate is the optimum of the QP restricted to its active rows with
// non-negative multipliers (dual feasible); each iteration adds the most violated row, dropping
// rows whose multiplier would turn negative. A violated row that can be reached neither by a primal
// nor by a dual step proves the QP infeasible.
//
// Warm start: the rows of a previous active set are factored in first as equalities, then rows with
// negative multipliers are dropped one at a time, which yields a dual feasible start.
//
// Bounded multipliers (soft rows with an L1 weight only, docs/dense.md): a row may have an upper
// bound on its multiplier, 0 <= u_i <= upper_i. A row whose multiplier reaches it leaves the active
// set "capped": its multiplier stays there, as the term -upper_i n_i of the gradient (the iterate
// does not move). A capped row that the iterate satisfies strictly re-enters from its cap with its
// normal reversed, its multiplier falling from upper_i (out at 0). The steps are GI's own, with
// these bounds as two more kinds of blocking; without bounds the method is unchanged.
// All storage is sized by resize(); nothing else allocates.
#include <Eigen/Dense>
#include <chrono>
#include <vector>

#include "lbmpc/status.hpp"

namespace lbmpc::detail {

class GoldfarbIdnani {
 public:
  void resize(int num_variables, int num_constraints);
  // Upper bounds of the rows' multipliers (num_constraints entries, +infinity: none; all
  // +infinity by default). Takes effect at the next start().
  void set_multiplier_bounds(const Eigen::VectorXd& upper);

  // Factors H (SPD). False when H is not numerically positive definite.
  bool factor(const Eigen::MatrixXd& H);

  // Starts with the rows `warm` (indices into G, any order, duplicates and dependent rows skipped)
  // factored in as equalities, then makes the start dual feasible (one iteration per row dropped
  // for a negative multiplier). The factors J, R left by the last solve are kept and only
  // the rows that differ are dropped or added when H has not been refactored since, unless the
  // factors have been updated in place for `kRefreshAfter` solves (rounding accumulates); otherwise
  // they are rebuilt from L^{-T}.
  // `warm_capped` (bounded rows only): rows to start capped at their bounds.
  void start(const Eigen::VectorXd& g, const Eigen::MatrixXd& Gt, const Eigen::VectorXd& b,
             const std::vector<int>& warm, int num_warm, const std::vector<int>* warm_capped = nullptr,
             int num_warm_capped = 0);
  // The same active set with a new gradient (H unchanged): recomputes the iterate and restores
  // dual feasibility.
  void change_gradient(const Eigen::VectorXd& g, const Eigen::VectorXd& b);

  // Main loop until every row holds to `tolerance[i]` (Solved), or `iteration_budget` adds and
  // drops were made in total since start() (MaxIterations), or, checked after every add or drop,
  // the clock passed `deadline` (TimeLimit; time_point::max() for none).
  // Gt = G' (columns are the rows' normals), row_norm = |G_i|.
  SolveStatus run(const Eigen::MatrixXd& Gt, const Eigen::VectorXd& b, const Eigen::VectorXd& row_norm,
                  const Eigen::VectorXd& tolerance, int iteration_budget,
                  std::chrono::steady_clock::time_point deadline);

  [[nodiscard]] const Eigen::VectorXd& w() const { return w_; }
  [[nodiscard]] const Eigen::VectorXd& slack() const { return slack_; }  // b - G w after run()
  [[nodiscard]] int iterations() const { return iterations_; }
  [[nodiscard]] int num_active() const { return q_; }
  [[nodiscard]] const std::vector<int>& active() const { return active_; }  // first num_active() used
  [[nodiscard]] const Eigen::VectorXd& multipliers() const { return u_; }   // first num_active() used
  // Rows capped at their multiplier bound after run(), first num_capped() used.
  [[nodiscard]] int num_capped() const { return static_cast<int>(capped_count_); }
  [[nodiscard]] const std::vector<int>& capped() const { return capped_; }

 private:
  // Adds the row with normal n (>= form, n = -G_p') using d = J' n; false when it is dependent.
  bool add_row(int row);
  void drop_row(int position);
  void solve_on_active_set(const Eigen::VectorXd& b);
  void make_dual_feasible(const Eigen::VectorXd& b);
  // Bounded multipliers: the row leaves the active set (or never enters it) at its bound, or
  // gives it back before it re-enters; the gradient carries the capped rows' terms.
  void cap_row(int row);
  void uncap_row(int row);

  int nw_ = 0, nc_ = 0, q_ = 0, iterations_ = 0;
  Eigen::MatrixXd L_, J0_, J_, R_;
  Eigen::VectorXd g_, w_, d_, z_, r_, u_, y_, slack_, work_;
  std::vector<int> active_;
  // 0 out, 1 active, 2 capped (kCapped)
  std::vector<char> in_active_, in_warm_;
  static constexpr char kCapped = 2;
  Eigen::VectorXd upper_;      // multiplier bounds (+infinity: none)
  bool has_bounds_ = false;    // some bound is finite
  std::vector<int> capped_;    // capped rows, first capped_count_ used
  std::size_t capped_count_ = 0;
  bool factors_reusable_ = false;  // J, R match the current H and active rows
  int reuse_streak_ = 0;
  static constexpr int kRefreshAfter = 100;
  const Eigen::MatrixXd* Gt_ = nullptr;
};

}  // namespace lbmpc::detail
