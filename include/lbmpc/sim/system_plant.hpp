#pragma once
/// \file system_plant.hpp
/// The true plant of a system file (docs/systems.md): a linear model that differs from the
/// nominal one, with process noise (Gaussian or uniform in a box), Gaussian measurement noise
/// and a schedule of disturbances.
#include <Eigen/Dense>
#include <random>
#include <vector>

#include "lbmpc/sim/plant.hpp"

namespace lbmpc {

struct NoiseSpec;
struct DisturbanceEvent;

/// x+ = A x + B u + s + w(k) + d(k): w the process noise, d the sum of the schedule's active
/// offsets at step k (steps counted from the last reset); y = x + v. The process and the
/// measurement noise have separate generators (seeds `seed` and `seed` + 1 in a seed sequence), so
/// measuring more or less often never changes the process noise.
class SystemPlant final : public Plant {
 public:
  /// Throws InputError on shapes, non-finite entries or a bad noise.
  SystemPlant(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s, const NoiseSpec& process,
              const NoiseSpec& measurement, std::vector<DisturbanceEvent> schedule, unsigned seed);
  ~SystemPlant() override;

  [[nodiscard]] int num_states() const override { return static_cast<int>(A_.rows()); }
  [[nodiscard]] int num_inputs() const override { return static_cast<int>(B_.cols()); }
  void reset(const Eigen::VectorXd& x0) override;
  void step(const Eigen::VectorXd& u) override;
  [[nodiscard]] const Eigen::VectorXd& state() const override { return x_; }
  void measure(Eigen::VectorXd& y) override;
  /// Steps since the last reset.
  [[nodiscard]] int steps_taken() const { return k_; }

 private:
  Eigen::MatrixXd A_, B_;
  Eigen::VectorXd s_, x_, next_;
  int process_kind_ = 0;  // 0 none, 1 Gaussian, 2 uniform
  Eigen::VectorXd process_a_, process_b_;  // Gaussian: std, unused; uniform: lower, upper
  Eigen::VectorXd measurement_std_;        // empty: no measurement noise
  std::vector<DisturbanceEvent> schedule_;
  unsigned seed_;
  int k_ = 0;
  std::mt19937_64 process_rng_, measurement_rng_;
  std::normal_distribution<double> process_normal_{0.0, 1.0}, measurement_normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace lbmpc
