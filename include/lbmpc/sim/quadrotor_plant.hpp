#pragma once
/// \file quadrotor_plant.hpp
/// A "true" quadrotor for simulation: the dynamics the nominal model of quadrotor.md leaves out.
/// Continuous time, integrated by RK4 with `substeps` steps per 25 ms period, input held:
/// - each horizontal axis (position, velocity, angle, angle rate): the continuous-time system
///   whose exact discretisation is the identified 4-state block, plus linear drag on the velocity;
/// - altitude (z down): dz/dt = vz, dvz/dt = g - (eta / mass) T ge(h) tilt - drag vz, with the
///   true thrust efficiency eta (the model assumes 0.91), the ground effect
///   ge(h) = 1 / (1 - (r / (4 h))^2) at height h = -z (Cheeseman and Bennett; h clamped to >= r/2),
///   and tilt = cos(pitch) cos(roll) (the model assumes level thrust);
/// - Gaussian process noise added once per period and Gaussian measurement noise, from one seed.
#include "lbmpc/sim/plant.hpp"

namespace lbmpc {

/// Parameters of `QuadrotorPlant`; the defaults are the plant of `lbmpc simulate`.
struct QuadrotorPlantSettings {
  double mass = 1.3;                ///< vehicle mass, kg (as the nominal model)
  double gravity = 9.81;            ///< m/s^2 (as the nominal model)
  /// True thrust efficiency; the nominal model assumes 0.91. Default 0.88: about 3 % less thrust
  /// than modelled, a steady-state altitude error unless learned.
  double thrust_efficiency = 0.88;
  bool ground_effect = true;        ///< thrust gain near the floor, default on
  /// Effective rotor radius r of the ground-effect model, m. Default 0.2 (a single rotor's
  /// Cheeseman-Bennett model with the real 0.127 m would underestimate a quadrotor's).
  double rotor_radius = 0.2;
  double drag = 0.1;                ///< linear drag on vx, vy, vz, 1/s; default 0.1
  bool tilt_coupling = true;        ///< vertical thrust times cos(pitch) cos(roll); default on
  /// Process noise standard deviation per state and period (10 entries); empty: position 1e-4 m,
  /// velocity 2e-3 m/s, angle 1e-4 rad, angle rate 2e-3 rad/s.
  Eigen::VectorXd process_noise_std;
  /// Measurement noise standard deviation per state (10 entries); empty: position 1e-3 m,
  /// velocity 5e-3 m/s, angle 1e-3 rad, angle rate 5e-3 rad/s.
  Eigen::VectorXd measurement_noise_std;
  bool noise = true;                ///< false: no process and no measurement noise
  unsigned seed = 1;                ///< seed of both noise sequences
  int substeps = 10;                ///< RK4 steps per control period, >= 1
  /// The default noise levels above (the `disturbance` and `measurement_noise` multiples of a
  /// flight, docs/campaigns.md, scale them).
  static Eigen::VectorXd default_process_noise_std();
  static Eigen::VectorXd default_measurement_noise_std();
  /// Ranges and sizes; the message names the field.
  [[nodiscard]] Error validate() const;
};

/// The quadrotor above, built from the nominal model of a quadrotor problem (n = 10, m = 3).
class QuadrotorPlant final : public Plant {
 public:
  /// `problem` supplies the identified axis blocks (its A, B); throws InputError on bad settings
  /// or a problem that is not the quadrotor's shape.
  explicit QuadrotorPlant(const Problem& problem, const QuadrotorPlantSettings& settings = {});

  [[nodiscard]] int num_states() const override { return 10; }
  [[nodiscard]] int num_inputs() const override { return 3; }
  void reset(const Eigen::VectorXd& x0) override;
  void step(const Eigen::VectorXd& u) override;
  [[nodiscard]] const Eigen::VectorXd& state() const override { return x_; }
  void measure(Eigen::VectorXd& y) override;

  /// Thrust multiplier of the ground effect at height `h` metres (1 when it is off).
  [[nodiscard]] double ground_effect_gain(double height) const;
  /// The continuous-time dynamics dx/dt at (x, u).
  void derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& dx) const;
  /// The settings in use (noise vectors filled in).
  [[nodiscard]] const QuadrotorPlantSettings& settings() const { return settings_; }

 private:
  QuadrotorPlantSettings settings_;
  Eigen::Matrix4d axis_A_[2];  // continuous-time axis blocks (x, y)
  Eigen::Vector4d axis_B_[2];
  double period_ = 0.025;
  Eigen::VectorXd x_, k1_, k2_, k3_, k4_, tmp_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace lbmpc
