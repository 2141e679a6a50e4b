#include "lbmpc/learning/ekf_oracle.hpp"

#include <cmath>

#include "detail/dense_linalg.hpp"

namespace lbmpc {

Error EkfSettings::validate(int n) const {
  if (!(initial_std_fraction > 0 && std::isfinite(initial_std_fraction)))
    return Error::settings("initial_std_fraction: must be > 0 and finite");
  if (!(random_walk_fraction >= 0 && std::isfinite(random_walk_fraction)))
    return Error::settings("random_walk_fraction: must be >= 0 and finite");
  if (!(measurement_std_default > 0 && std::isfinite(measurement_std_default)))
    return Error::settings("measurement_std_default: must be > 0 and finite");
  if (measurement_std.size() != 0) {
    if (measurement_std.size() != n)
      return Error::dimensions("measurement_std: expected " + std::to_string(n) + " entries, got " +
                               std::to_string(measurement_std.size()));
    for (Eigen::Index i = 0; i < n; ++i)
      if (!(measurement_std(i) > 0 && std::isfinite(measurement_std(i))))
        return Error::settings("measurement_std[" + std::to_string(i) + "]: must be > 0 and finite");
  }
  return Error::none();
}

EkfOracle::EkfOracle(ParameterStructure structure, Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s,
                     const EkfSettings& settings)
    : Oracle(std::move(structure), std::move(A), std::move(B), std::move(s)),
      settings_(settings),
      llt_(structure_.n) {  // sized here: copying an LLT copies its uninitialised status (UB)
  const int n = structure_.n, np = structure_.size();
  throw_if_error(settings_.validate(n));
  walk_variance_.resize(np);
  for (int i = 0; i < np; ++i) {
    const LearnedParameter& p = structure_.parameters[static_cast<std::size_t>(i)];
    const double h = 0.5 * (p.upper - p.lower);
    walk_variance_(i) = std::pow(settings_.random_walk_fraction * h, 2);
  }
  noise_variance_ = settings_.measurement_std.size() ? Eigen::VectorXd(settings_.measurement_std.array().square())
                                                     : Eigen::VectorXd::Constant(n, std::pow(settings_.measurement_std_default, 2));
  residual_.resize(n);
  innovation_.resize(n);
  P_.resize(np, np);
  H_.setZero(n, np);
  HP_.resize(n, np);
  S_.resize(n, n);
  gain_.resize(n, np);
  tmp_.resize(np, np);
  llt_.compute(Eigen::MatrixXd::Identity(n, n));  // a defined status, so copies are defined too
  EkfOracle::reset();
}

void EkfOracle::reset() {
  Oracle::reset();
  P_.setZero();
  for (int i = 0; i < structure_.size(); ++i) {
    const LearnedParameter& p = structure_.parameters[static_cast<std::size_t>(i)];
    P_(i, i) = std::pow(settings_.initial_std_fraction * 0.5 * (p.upper - p.lower), 2);
  }
}

void EkfOracle::observe(const Transition& tr) {
  const int np = structure_.size();
  if (np == 0) return;
  // Predict: random walk.
  P_.diagonal() += walk_variance_;
  // Measurement x_now = A x + B u + s + H(x, u) p + v: innovation = residual - H p.
  residual(tr, residual_);
  for (int i = 0; i < np; ++i)
    H_(structure_.parameters[static_cast<std::size_t>(i)].row, i) = structure_.regressor(i, tr.x_prev, tr.u_prev);
  innovation_ = residual_;
  innovation_.noalias() -= H_ * estimate_;
  HP_.noalias() = H_ * P_;
  S_.noalias() = HP_ * H_.transpose();
  S_.diagonal() += noise_variance_;
  llt_.compute(S_);
  if (llt_.info() != Eigen::Success) return;  // cannot happen with positive noise variances
  // Gain K = P H' S^-1 = (S^-1 H P)'; with G = S^-1 H P: p += G' innovation, P -= (H P)' G.
  gain_ = HP_;
  llt_.solveInPlace(gain_);
  estimate_.noalias() += gain_.transpose() * innovation_;
  tmp_.noalias() = HP_.transpose() * gain_;
  P_ -= tmp_;
  detail::symmetrize_in_place(P_);
  clip_estimate();
}

}  // namespace lbmpc
