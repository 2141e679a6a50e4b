#pragma once
/// \file rls_oracle.hpp
/// Recursive least squares with exponential forgetting, one regression per row of the state
/// equation: the residual x_now(r) - (A x_prev + B u_prev + s)(r) is explained by the estimated
/// entries of row r, whose regressors are x_prev(col), u_prev(col) or 1.
#include <vector>

#include "lbmpc/learning/oracle.hpp"

namespace lbmpc {

/// Settings of `RlsOracle` (defaults: the least-squares variant of quadrotor.md).
struct RlsSettings {
  /// Weight of the previous step's data, in (0, 1]; 1 never forgets. Default 0.99 (a memory of
  /// about 100 steps, 2.5 s on the quadrotor).
  double forgetting_factor = 0.99;
  /// Weight of the prior in the least-squares cost, > 0, for parameters measured in units of
  /// their half range h_i = (upper - lower) / 2: the initial covariance is diag(h_i^2) /
  /// prior_weight. Default 0.001.
  double prior_weight = 0.001;
  /// Bound on the covariance (its diagonal stays <= its initial value): with forgetting and no
  /// excitation, the covariance would otherwise grow without bound ("wind-up"). Default true.
  bool bound_covariance = true;
  /// Checks ranges; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// Least-squares oracle. After every update, a parameter outside its bounds is fixed at the bound
/// and the other parameters of its row are moved to their least-squares values given it; any
/// estimate still outside is then clipped.
class RlsOracle final : public Oracle {
 public:
  /// Throws InputError on bad settings, structure or model.
  RlsOracle(ParameterStructure structure, Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s,
            const RlsSettings& settings = {});
  void reset() override;
  void observe(const Transition& transition) override;
  [[nodiscard]] std::string name() const override { return "rls"; }
  /// Covariance of the parameters of state row `row` (in the order they appear in the structure).
  [[nodiscard]] const Eigen::MatrixXd& covariance(int row) const { return rows_[static_cast<std::size_t>(row)].P; }

 private:
  struct Row {
    std::vector<int> index;  // parameters of this row
    Eigen::MatrixXd P;       // their covariance
    Eigen::VectorXd phi, gain, Pphi;
    Eigen::VectorXd scale;   // half range of each parameter (its unit for the prior)
  };
  void project_row(Row& row);

  RlsSettings settings_;
  std::vector<Row> rows_;
  Eigen::VectorXd residual_;
};

}  // namespace lbmpc
