#include "lbmpc/step_data.hpp"

#include "detail/checks.hpp"

namespace lbmpc {
using detail::check_matrix;
using detail::check_vector;

StepData StepData::zeros(const Dimensions& d) {
  StepData s;
  s.x_hat = Eigen::VectorXd::Zero(d.n);
  s.L = Eigen::MatrixXd::Zero(d.n, d.n);
  s.M = Eigen::MatrixXd::Zero(d.n, d.m);
  s.t = Eigen::VectorXd::Zero(d.n);
  s.xstar = Eigen::MatrixXd::Zero(d.n, d.N);
  s.ustar = Eigen::MatrixXd::Zero(d.m, d.N);
  return s;
}

Error StepData::validate(const Dimensions& d) const {
  LBMPC_RETURN_IF_ERROR(check_vector("step.x_hat", x_hat, d.n));
  LBMPC_RETURN_IF_ERROR(check_matrix("step.L", L, d.n, d.n));
  LBMPC_RETURN_IF_ERROR(check_matrix("step.M", M, d.n, d.m));
  LBMPC_RETURN_IF_ERROR(check_vector("step.t", t, d.n));
  LBMPC_RETURN_IF_ERROR(check_matrix("step.xstar", xstar, d.n, d.N));
  if (has_ustar) LBMPC_RETURN_IF_ERROR(check_matrix("step.ustar", ustar, d.m, d.N));
  return Error::none();
}

void StepData::set_constant_reference(const Eigen::VectorXd& x) {
  for (Eigen::Index i = 0; i < xstar.cols(); ++i) xstar.col(i) = x;
}

}  // namespace lbmpc
