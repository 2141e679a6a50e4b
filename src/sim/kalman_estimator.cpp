#include "lbmpc/sim/kalman_estimator.hpp"

#include <cmath>
#include <set>

#include "detail/checks.hpp"
#include "detail/dense_linalg.hpp"

namespace lbmpc {

Error KalmanSettings::validate(int n) const {
  std::set<int> seen;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    if (measured[i] < 0 || measured[i] >= n || !seen.insert(measured[i]).second)
      return Error::settings("measured[" + std::to_string(i) + "]: must be a state index in [0, " + std::to_string(n) +
                             ") listed once");
  }
  for (const auto& [field, v] : {std::pair{"process_std", &process_std}, std::pair{"measurement_std", &measurement_std}}) {
    if (Error e = detail::check_vector(field, *v, n); !e.ok()) return e;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!((*v)(i) >= 0)) return Error::settings(std::string(field) + "[" + std::to_string(i) + "]: must be >= 0");
  }
  for (int i : measured.empty() ? std::vector<int>{} : measured)
    if (!(measurement_std(i) > 0)) return Error::settings("measurement_std[" + std::to_string(i) + "]: a measured state needs > 0");
  if (measured.empty() && !(measurement_std.minCoeff() > 0))
    return Error::settings("measurement_std: every state is measured, so every entry must be > 0");
  if (!(std::isfinite(initial_std) && initial_std > 0)) return Error::settings("initial_std: must be > 0");
  return Error::none();
}

KalmanEstimator::KalmanEstimator(const Problem& problem, const Oracle& oracle, const KalmanSettings& settings)
    : oracle_(oracle),
      settings_(settings),
      A_(problem.A),
      B_(problem.B),
      s_(problem.s),
      // Sized here: copying an LLT copies its uninitialised status (UB). At most n measured states.
      llt_(problem.dims.n) {
  const int n = problem.dims.n;
  throw_if_error(settings_.validate(n));
  if (oracle.structure().n != n || oracle.structure().m != problem.dims.m)
    throw InputError("oracle: its structure does not match the problem's n and m");
  if (settings_.measured.empty())
    for (int i = 0; i < n; ++i) settings_.measured.push_back(i);
  const auto p = static_cast<Eigen::Index>(settings_.measured.size());
  C_.setZero(p, n);
  for (Eigen::Index r = 0; r < p; ++r) C_(r, settings_.measured[static_cast<std::size_t>(r)]) = 1.0;
  F_.resize(n, n);
  Bt_.resize(n, problem.dims.m);
  P_.resize(n, n);
  FP_.resize(n, n);
  CP_.resize(p, n);
  S_.resize(p, p);
  gain_.resize(p, n);
  x_.setZero(n);
  x_pred_.setZero(n);
  innovation_.setZero(p);
  model_ = StepData::zeros(Dimensions::uniform(n, problem.dims.m, 1, 0, 0, 0, 1));
  llt_.compute(Eigen::MatrixXd::Identity(p, p));  // a defined status, so copies are defined too
}

void KalmanEstimator::reset(const Eigen::VectorXd& x0) {
  throw_if_error(detail::check_vector("x0", x0, A_.rows()));
  x_ = x0;
  P_.setIdentity();
  P_ *= settings_.initial_std * settings_.initial_std;
  started_ = true;
}

void KalmanEstimator::update(const Eigen::VectorXd& u_prev, const Eigen::VectorXd& y) {
  if (!started_) {
    Eigen::VectorXd x0 = Eigen::VectorXd::Zero(A_.rows());
    for (int i : settings_.measured) x0(i) = y(i);
    reset(x0);
    return;
  }
  oracle_.write(model_);
  F_ = A_ + model_.L;
  x_pred_.noalias() = F_ * x_;
  Bt_ = B_ + model_.M;
  x_pred_.noalias() += Bt_ * u_prev;
  x_pred_ += s_ + model_.t;
  FP_.noalias() = F_ * P_;
  P_.noalias() = FP_ * F_.transpose();
  P_.diagonal() += settings_.process_std.array().square().matrix();
  // Correct with the measured entries: S = C P C' + R, gain' = S^-1 C P.
  CP_.noalias() = C_ * P_;
  S_.noalias() = CP_ * C_.transpose();
  for (Eigen::Index r = 0; r < C_.rows(); ++r) {
    const int i = settings_.measured[static_cast<std::size_t>(r)];
    S_(r, r) += settings_.measurement_std(i) * settings_.measurement_std(i);
    innovation_(r) = y(i) - x_pred_(i);
  }
  llt_.compute(S_);
  gain_ = CP_;
  llt_.solveInPlace(gain_);
  x_ = x_pred_;
  x_.noalias() += gain_.transpose() * innovation_;
  P_.noalias() -= CP_.transpose() * gain_;
  detail::symmetrize_in_place(P_);
}

}  // namespace lbmpc
