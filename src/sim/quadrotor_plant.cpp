#include "lbmpc/sim/quadrotor_plant.hpp"

#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "detail/checks.hpp"
#include "lbmpc/quadrotor.hpp"

namespace lbmpc {

Error QuadrotorPlantSettings::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(mass)) return Error::settings("mass: must be > 0");
  if (!positive(gravity)) return Error::settings("gravity: must be > 0");
  if (!positive(thrust_efficiency)) return Error::settings("thrust_efficiency: must be > 0");
  if (!positive(rotor_radius)) return Error::settings("rotor_radius: must be > 0");
  if (!(std::isfinite(drag) && drag >= 0)) return Error::settings("drag: must be >= 0");
  if (substeps < 1) return Error::settings("substeps: must be >= 1");
  for (const auto& [field, v] : {std::pair{"process_noise_std", &process_noise_std},
                                 std::pair{"measurement_noise_std", &measurement_noise_std}}) {
    if (v->size() == 0) continue;
    if (Error e = detail::check_vector(field, *v, 10); !e.ok()) return e;
    if (v->minCoeff() < 0) return Error::settings(std::string(field) + ": must be >= 0");
  }
  return Error::none();
}

Eigen::VectorXd QuadrotorPlantSettings::default_process_noise_std() {
  Eigen::VectorXd v(10);
  v << 1e-4, 2e-3, 1e-4, 2e-3, 1e-4, 2e-3, 1e-4, 2e-3, 1e-4, 2e-3;
  return v;
}

Eigen::VectorXd QuadrotorPlantSettings::default_measurement_noise_std() {
  Eigen::VectorXd v(10);
  v << 1e-3, 5e-3, 1e-3, 5e-3, 1e-3, 5e-3, 1e-3, 5e-3, 1e-3, 5e-3;
  return v;
}

QuadrotorPlant::QuadrotorPlant(const Problem& problem, const QuadrotorPlantSettings& settings)
    : settings_(settings) {
  throw_if_error(settings_.validate());
  if (problem.dims.n != 10 || problem.dims.m != 3)
    throw InputError("problem: the quadrotor plant needs n = 10, m = 3 (got n = " + std::to_string(problem.dims.n) +
                     ", m = " + std::to_string(problem.dims.m) + ")");
  period_ = quadrotor::kPeriod;
  // The continuous-time axis system whose zero-order-hold discretisation is the identified block:
  // log of the augmented matrix [A B; 0 1] over one period.
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Matrix<double, 5, 5> discrete = Eigen::Matrix<double, 5, 5>::Zero();
    discrete.topLeftCorner<4, 4>() = problem.A.block<4, 4>(4 * axis, 4 * axis);
    discrete.topRightCorner<4, 1>() = problem.B.block<4, 1>(4 * axis, axis);
    discrete(4, 4) = 1.0;
    const Eigen::Matrix<double, 5, 5> continuous = discrete.log() / period_;
    if (!continuous.allFinite()) throw InputError("problem.A: the axis block has no real logarithm");
    axis_A_[axis] = continuous.topLeftCorner<4, 4>();
    axis_B_[axis] = continuous.topRightCorner<4, 1>();
  }
  if (settings_.process_noise_std.size() == 0) settings_.process_noise_std = QuadrotorPlantSettings::default_process_noise_std();
  if (settings_.measurement_noise_std.size() == 0)
    settings_.measurement_noise_std = QuadrotorPlantSettings::default_measurement_noise_std();
  if (!settings_.noise) {
    settings_.process_noise_std.setZero(10);
    settings_.measurement_noise_std.setZero(10);
  }
  for (auto* v : {&x_, &k1_, &k2_, &k3_, &k4_, &tmp_}) v->setZero(10);
  rng_.seed(settings_.seed);
}

double QuadrotorPlant::ground_effect_gain(double height) const {
  if (!settings_.ground_effect) return 1.0;
  const double r = settings_.rotor_radius;
  const double h = std::max(height, 0.5 * r);  // the model holds for h > r / 4; stay well inside
  const double ratio = r / (4.0 * h);
  return 1.0 / (1.0 - ratio * ratio);
}

void QuadrotorPlant::derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& u, Eigen::VectorXd& dx) const {
  for (int axis = 0; axis < 2; ++axis) {
    const auto state = x.segment<4>(4 * axis);
    auto rate = dx.segment<4>(4 * axis);
    rate.noalias() = axis_A_[axis] * state;
    rate += axis_B_[axis] * u(axis);
    rate(1) -= settings_.drag * state(1);
  }
  const double tilt = settings_.tilt_coupling ? std::cos(x(2)) * std::cos(x(6)) : 1.0;
  const double thrust = std::max(u(2), 0.0);  // rotors cannot pull
  dx(8) = x(9);
  dx(9) = settings_.gravity -
          settings_.thrust_efficiency / settings_.mass * thrust * ground_effect_gain(-x(8)) * tilt -
          settings_.drag * x(9);
}

void QuadrotorPlant::reset(const Eigen::VectorXd& x0) {
  throw_if_error(detail::check_vector("x0", x0, 10));
  x_ = x0;
  rng_.seed(settings_.seed);
  normal_.reset();
}

void QuadrotorPlant::step(const Eigen::VectorXd& u) {
  const double h = period_ / settings_.substeps;
  for (int k = 0; k < settings_.substeps; ++k) {
    derivative(x_, u, k1_);
    tmp_ = x_ + 0.5 * h * k1_;
    derivative(tmp_, u, k2_);
    tmp_ = x_ + 0.5 * h * k2_;
    derivative(tmp_, u, k3_);
    tmp_ = x_ + h * k3_;
    derivative(tmp_, u, k4_);
    x_ += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
  }
  for (int i = 0; i < 10; ++i) x_(i) += settings_.process_noise_std(i) * normal_(rng_);
}

void QuadrotorPlant::measure(Eigen::VectorXd& y) {
  y = x_;
  for (int i = 0; i < 10; ++i) y(i) += settings_.measurement_noise_std(i) * normal_(rng_);
}

}  // namespace lbmpc
