#pragma once
/// \file plant.hpp
/// The system a closed-loop simulation controls. Derive from `Plant` to simulate your own;
/// `LinearPlant` is the nominal model itself (the reference scenarios' plant), optionally noisy.
#include <Eigen/Dense>
#include <random>

#include "lbmpc/error.hpp"
#include "lbmpc/problem.hpp"

namespace lbmpc {

/// A plant advanced one control period at a time, with the input held constant over the period.
class Plant {
 public:
  virtual ~Plant() = default;
  /// State dimension n.
  [[nodiscard]] virtual int num_states() const = 0;
  /// Input dimension m.
  [[nodiscard]] virtual int num_inputs() const = 0;
  /// Sets the true state (n) and restarts the noise sequence from the plant's seed.
  virtual void reset(const Eigen::VectorXd& x0) = 0;
  /// Advances one control period under input `u` (m).
  virtual void step(const Eigen::VectorXd& u) = 0;
  /// The true state.
  [[nodiscard]] virtual const Eigen::VectorXd& state() const = 0;
  /// A measurement of every state, measurement noise included, written into `y` (sized n).
  virtual void measure(Eigen::VectorXd& y) = 0;
};

/// x+ = A x + B u + s (+ Gaussian process noise), measured with Gaussian noise. With zero noise it
/// is exactly the plant of the reference scenarios (`run_scenario`).
class LinearPlant final : public Plant {
 public:
  /// Noise standard deviations per state (n entries each, or empty for none); throws InputError.
  LinearPlant(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s, Eigen::VectorXd process_noise_std = {},
              Eigen::VectorXd measurement_noise_std = {}, unsigned seed = 1);
  /// The nominal model of `problem`, without noise.
  static LinearPlant nominal(const Problem& problem);

  [[nodiscard]] int num_states() const override { return static_cast<int>(A_.rows()); }
  [[nodiscard]] int num_inputs() const override { return static_cast<int>(B_.cols()); }
  void reset(const Eigen::VectorXd& x0) override;
  void step(const Eigen::VectorXd& u) override;
  [[nodiscard]] const Eigen::VectorXd& state() const override { return x_; }
  void measure(Eigen::VectorXd& y) override;

 private:
  Eigen::MatrixXd A_, B_;
  Eigen::VectorXd s_, process_std_, measurement_std_, x_, next_;
  unsigned seed_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace lbmpc
