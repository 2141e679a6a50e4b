#pragma once
/// \file oracle.hpp
/// The oracle of LBMPC: the learned corrections `L, M, t` of the model (`At = A + L`,
/// `Bt = B + M`, `tt = s + t`), estimated online from the measured transitions. An oracle here
/// estimates a fixed set of entries (a `ParameterStructure`: which entries of `[A B s]` may be
/// corrected, each with bounds) and always keeps its estimate inside the bounds, as LBMPC's
/// guarantees require a bounded oracle. Derive from `Oracle` to plug in your own estimator.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "lbmpc/error.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc {

/// Which matrix an estimated entry corrects.
enum class ParameterKind {
  A,       ///< an entry L(row, col) of the state correction
  B,       ///< an entry M(row, col) of the input correction
  Offset,  ///< an entry t(row) of the offset correction (col unused)
};

/// One estimated entry of `[L M t]` and the interval it is kept in.
struct LearnedParameter {
  ParameterKind kind = ParameterKind::Offset;  ///< which matrix
  int row = 0;             ///< row of the state equation it corrects, 0 <= row < n
  int col = 0;             ///< column in A (state) or B (input); ignored for offsets
  double lower = 0;        ///< smallest value allowed (the estimate is clipped to it)
  double upper = 0;        ///< largest value allowed, >= lower
  double prior = 0;        ///< initial estimate, in [lower, upper]
  std::string name;        ///< label for logs and plots, e.g. "L_3_2" (CSV: no commas)
};

/// The entries an oracle estimates, for a model with n states and m inputs.
struct ParameterStructure {
  int n = 0;                               ///< states
  int m = 0;                               ///< inputs
  std::vector<LearnedParameter> parameters; ///< estimated entries (each at most once)

  /// Ranges, bounds, priors and duplicates; the message names the field.
  [[nodiscard]] Error validate() const;
  /// Number of estimated entries.
  [[nodiscard]] int size() const { return static_cast<int>(parameters.size()); }
  /// Regressor of parameter `index` for the transition from (x, u): x(col), u(col) or 1.
  [[nodiscard]] double regressor(int index, const Eigen::VectorXd& x, const Eigen::VectorXd& u) const;
  /// Writes the entries `values` into zeroed L, M, t of `step` (sized n x n, n x m, n).
  void write(const Eigen::VectorXd& values, StepData& step) const;
  /// Clips `values` into the bounds; returns how many entries were clipped.
  int clip(Eigen::VectorXd& values) const;
};

/// One measured transition of the system: the state estimate `x_prev`, the input `u_prev` applied
/// for one period, and the state estimate `x_now` one period later.
struct Transition {
  const Eigen::VectorXd& x_prev;  ///< n
  const Eigen::VectorXd& u_prev;  ///< m
  const Eigen::VectorXd& x_now;   ///< n
};

/// Base of every oracle: holds the structure, the nominal model it corrects and the estimate.
/// `observe` updates the estimate from one transition and must leave it within the bounds.
class Oracle {
 public:
  /// The nominal model x+ = A x + B u + s whose residual the oracle explains. Throws InputError
  /// on a bad structure or mismatched model.
  Oracle(ParameterStructure structure, Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s);
  virtual ~Oracle() = default;

  /// Back to the priors.
  virtual void reset();
  /// Learns from one transition. Allocates nothing in the oracles of this library.
  virtual void observe(const Transition& transition) = 0;
  /// Short name for logs: "constant", "rls", "ekf".
  [[nodiscard]] virtual std::string name() const = 0;

  /// Current estimate, one value per parameter, always within the bounds.
  [[nodiscard]] const Eigen::VectorXd& estimate() const { return estimate_; }
  /// Sets L, M, t of `step` from the estimate (other entries zero).
  void write(StepData& step) const { structure_.write(estimate_, step); }
  /// The structure it estimates.
  [[nodiscard]] const ParameterStructure& structure() const { return structure_; }
  /// Number of times an estimate had to be clipped into its bounds since the last reset.
  [[nodiscard]] long clip_count() const { return clip_count_; }

 protected:
  /// Residual of the transition w.r.t. the nominal model: x_now - (A x_prev + B u_prev + s).
  void residual(const Transition& transition, Eigen::VectorXd& out) const;
  /// Clips the estimate into its bounds and counts it.
  void clip_estimate();

  ParameterStructure structure_;
  Eigen::MatrixXd A_, B_;
  Eigen::VectorXd s_;
  Eigen::VectorXd estimate_;
  long clip_count_ = 0;
};

/// An oracle that never learns: its estimate stays at the priors (zero priors: no learning).
class ConstantOracle final : public Oracle {
 public:
  using Oracle::Oracle;
  void observe(const Transition&) override {}
  [[nodiscard]] std::string name() const override { return "constant"; }
};

}  // namespace lbmpc
