#include "lbmpc/sim/system_plant.hpp"

#include <utility>

#include "detail/checks.hpp"
#include "lbmpc/sim/system.hpp"

namespace lbmpc {

SystemPlant::SystemPlant(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s, const NoiseSpec& process,
                         const NoiseSpec& measurement, std::vector<DisturbanceEvent> schedule, unsigned seed)
    : A_(std::move(A)), B_(std::move(B)), s_(std::move(s)), schedule_(std::move(schedule)), seed_(seed) {
  const Eigen::Index n = A_.rows();
  if (n < 1) throw InputError("plant.A: must have at least one row");
  throw_if_error(detail::check_matrix("plant.A", A_, n, n));
  if (B_.cols() < 1) throw InputError("plant.B: must have at least one column");
  throw_if_error(detail::check_matrix("plant.B", B_, n, B_.cols()));
  throw_if_error(detail::check_vector("plant.s", s_, n));
  switch (process.kind) {
    case NoiseKind::None: break;
    case NoiseKind::Gaussian:
      throw_if_error(detail::check_vector("plant.process_noise.std", process.std, n));
      if (!(process.std.array() >= 0).all()) throw InputError("plant.process_noise.std: must be >= 0");
      process_kind_ = 1;
      process_a_ = process.std;
      break;
    case NoiseKind::Uniform:
      throw_if_error(detail::check_vector("plant.process_noise.lower", process.lower, n));
      throw_if_error(detail::check_vector("plant.process_noise.upper", process.upper, n));
      if (!(process.lower.array() <= process.upper.array()).all())
        throw InputError("plant.process_noise.lower: above upper");
      process_kind_ = 2;
      process_a_ = process.lower;
      process_b_ = process.upper;
      break;
  }
  if (measurement.kind == NoiseKind::Uniform) throw InputError("plant.measurement_noise: Gaussian or none");
  if (measurement.kind == NoiseKind::Gaussian) {
    throw_if_error(detail::check_vector("plant.measurement_noise.std", measurement.std, n));
    if (!(measurement.std.array() >= 0).all()) throw InputError("plant.measurement_noise.std: must be >= 0");
    measurement_std_ = measurement.std;
  }
  for (std::size_t i = 0; i < schedule_.size(); ++i)
    throw_if_error(detail::check_vector("plant.schedule[" + std::to_string(i) + "].offset", schedule_[i].offset, n));
  x_.setZero(n);
  next_.setZero(n);
  reset(x_);
}

SystemPlant::~SystemPlant() = default;

void SystemPlant::reset(const Eigen::VectorXd& x0) {
  throw_if_error(detail::check_vector("initial_state", x0, A_.rows()));
  x_ = x0;
  k_ = 0;
  std::seed_seq process_seed{seed_, 0u}, measurement_seed{seed_, 1u};
  process_rng_.seed(process_seed);
  measurement_rng_.seed(measurement_seed);
  process_normal_.reset();
  measurement_normal_.reset();
  uniform_.reset();
}

void SystemPlant::step(const Eigen::VectorXd& u) {
  next_.noalias() = A_ * x_;
  next_.noalias() += B_ * u;
  next_ += s_;
  if (process_kind_ == 1)
    for (Eigen::Index i = 0; i < next_.size(); ++i) next_(i) += process_a_(i) * process_normal_(process_rng_);
  else if (process_kind_ == 2)
    for (Eigen::Index i = 0; i < next_.size(); ++i)
      next_(i) += process_a_(i) + (process_b_(i) - process_a_(i)) * uniform_(process_rng_);
  for (const DisturbanceEvent& event : schedule_)
    if (event.active(k_)) next_ += event.offset;
  x_.swap(next_);
  ++k_;
}

void SystemPlant::measure(Eigen::VectorXd& y) {
  y = x_;
  if (measurement_std_.size())
    for (Eigen::Index i = 0; i < y.size(); ++i) y(i) += measurement_std_(i) * measurement_normal_(measurement_rng_);
}

}  // namespace lbmpc
