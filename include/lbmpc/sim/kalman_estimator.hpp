#pragma once
/// \file kalman_estimator.hpp
/// The state half of a dual Kalman filter: a Kalman filter on the *learned* model
/// x+ = (A + L) x + (B + M) u + s + t, with L, M, t taken from an oracle every step, measuring a
/// subset of the states (the paper's vehicle measured x, pitch, y, roll and z). With `EkfOracle`
/// learning from its estimates, the pair is the vehicle's dual extended Kalman filter.
#include <vector>

#include "lbmpc/learning/oracle.hpp"
#include "lbmpc/problem.hpp"

namespace lbmpc {

/// Settings of `KalmanEstimator`.
struct KalmanSettings {
  /// Indices of the measured states, each in [0, n) at most once; empty: every state.
  std::vector<int> measured;
  /// Process noise standard deviation per state and period (n entries): the plant's noise plus
  /// what the learned model still gets wrong.
  Eigen::VectorXd process_std;
  /// Measurement noise standard deviation per state (n entries; only measured ones are used).
  Eigen::VectorXd measurement_std;
  /// Initial standard deviation of every state around the first measurement. Default 0.1.
  double initial_std = 0.1;
  /// Sizes, ranges and indices against n; the message names the field.
  [[nodiscard]] Error validate(int n) const;
};

/// Usage: `reset(x0)` (or let the first `update` start from the first measurement), then every
/// period `update(u_prev, y)` after applying u_prev and measuring y; read `estimate()`.
class KalmanEstimator {
 public:
  /// The learned model is problem's (A, B, s) corrected by `oracle` (kept by reference, read at
  /// every update). Throws InputError on bad settings.
  KalmanEstimator(const Problem& problem, const Oracle& oracle, const KalmanSettings& settings);
  /// Starts from `x0` with covariance initial_std^2 I.
  void reset(const Eigen::VectorXd& x0);
  /// Predicts one period under `u_prev` with the oracle's current model, then corrects with the
  /// measured entries of `y` (n entries; the others are ignored). The first call after
  /// construction only starts from `y` (unmeasured states zero).
  void update(const Eigen::VectorXd& u_prev, const Eigen::VectorXd& y);
  /// The state estimate.
  [[nodiscard]] const Eigen::VectorXd& estimate() const { return x_; }
  /// Its covariance.
  [[nodiscard]] const Eigen::MatrixXd& covariance() const { return P_; }

 private:
  const Oracle& oracle_;
  KalmanSettings settings_;
  Eigen::MatrixXd A_, B_, F_, Bt_, P_, FP_, C_, CP_, S_, gain_;
  Eigen::VectorXd s_, x_, x_pred_, innovation_;
  StepData model_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  bool started_ = false;
};

}  // namespace lbmpc
