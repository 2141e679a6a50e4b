#pragma once
/// \file ekf_oracle.hpp
/// The parameter half of a dual extended Kalman filter (the estimator on the paper's vehicle): the
/// parameters p follow a random walk, and each transition is a measurement
/// x_now = f(x_prev, u_prev; p) + v, whose Jacobian in p is the regressor matrix. Unlike
/// `RlsOracle` it couples all rows through one covariance and one measurement-noise model, and it
/// forgets by the random walk instead of a forgetting factor. It takes the state estimates it is
/// given (in `simulate`, those of the estimator hook: a state filter there makes it a dual EKF).
#include "lbmpc/learning/oracle.hpp"

namespace lbmpc {

/// Settings of `EkfOracle`. Each parameter's scale is its half range h = (upper - lower) / 2.
struct EkfSettings {
  /// Initial standard deviation of each parameter, as a fraction of h. Default 0.5.
  double initial_std_fraction = 0.5;
  /// Standard deviation of the random walk per step, as a fraction of h. Default 0.002.
  double random_walk_fraction = 0.002;
  /// Standard deviation of the one-step residual noise v per state (n entries), in the state's
  /// units; empty: `measurement_std_default` for every state.
  Eigen::VectorXd measurement_std;
  /// Residual noise standard deviation used when `measurement_std` is empty. Default 5e-3 (the
  /// velocity measurement noise of the simulated quadrotor, which dominates its residuals; too
  /// small a value makes the filter chase transients such as drag during a descent).
  double measurement_std_default = 5e-3;
  /// Checks ranges (and the size of measurement_std against n); the message names the field.
  [[nodiscard]] Error validate(int n) const;
};

/// Extended Kalman filter over the parameters; the estimate is clipped into its bounds.
class EkfOracle final : public Oracle {
 public:
  /// Throws InputError on bad settings, structure or model.
  EkfOracle(ParameterStructure structure, Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s,
            const EkfSettings& settings = {});
  void reset() override;
  void observe(const Transition& transition) override;
  [[nodiscard]] std::string name() const override { return "ekf"; }
  /// Covariance of the parameter estimate.
  [[nodiscard]] const Eigen::MatrixXd& covariance() const { return P_; }

 private:
  EkfSettings settings_;
  Eigen::VectorXd walk_variance_, noise_variance_, residual_, innovation_;
  Eigen::MatrixXd P_, H_, HP_, S_, gain_, tmp_;  // gain_ = S^-1 H P (n x np)
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace lbmpc
