#include <utility>

#include "detail/checks.hpp"
#include "lbmpc/sim/plant.hpp"

namespace lbmpc {

namespace {
Error check_noise(const std::string& field, const Eigen::VectorXd& v, Eigen::Index n) {
  if (v.size() == 0) return Error::none();
  if (Error e = detail::check_vector(field, v, n); !e.ok()) return e;
  for (Eigen::Index i = 0; i < n; ++i)
    if (v(i) < 0) return Error::value(field + "[" + std::to_string(i) + "]: must be >= 0");
  return Error::none();
}
}  // namespace

LinearPlant::LinearPlant(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s, Eigen::VectorXd process_noise_std,
                         Eigen::VectorXd measurement_noise_std, unsigned seed)
    : A_(std::move(A)), B_(std::move(B)), s_(std::move(s)), process_std_(std::move(process_noise_std)),
      measurement_std_(std::move(measurement_noise_std)), seed_(seed) {
  const Eigen::Index n = A_.rows();
  if (n < 1) throw InputError("A: must have at least one row");
  throw_if_error(detail::check_matrix("A", A_, n, n));
  if (B_.cols() < 1) throw InputError("B: must have at least one column");
  throw_if_error(detail::check_matrix("B", B_, n, B_.cols()));
  throw_if_error(detail::check_vector("s", s_, n));
  throw_if_error(check_noise("process_noise_std", process_std_, n));
  throw_if_error(check_noise("measurement_noise_std", measurement_std_, n));
  x_.setZero(n);
  next_.setZero(n);
  rng_.seed(seed_);
}

LinearPlant LinearPlant::nominal(const Problem& problem) { return LinearPlant(problem.A, problem.B, problem.s); }

void LinearPlant::reset(const Eigen::VectorXd& x0) {
  throw_if_error(detail::check_vector("x0", x0, A_.rows()));
  x_ = x0;
  rng_.seed(seed_);
  normal_.reset();
}

void LinearPlant::step(const Eigen::VectorXd& u) {
  // The same operations, in the same order, as the reference scenarios' loop: bitwise equal.
  next_.noalias() = A_ * x_;
  next_.noalias() += B_ * u;
  next_ += s_;
  if (process_std_.size())
    for (Eigen::Index i = 0; i < next_.size(); ++i) next_(i) += process_std_(i) * normal_(rng_);
  x_.swap(next_);
}

void LinearPlant::measure(Eigen::VectorXd& y) {
  y = x_;
  if (measurement_std_.size())
    for (Eigen::Index i = 0; i < y.size(); ++i) y(i) += measurement_std_(i) * normal_(rng_);
}

}  // namespace lbmpc
