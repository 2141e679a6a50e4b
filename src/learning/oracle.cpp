#include "lbmpc/learning/oracle.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "detail/checks.hpp"

namespace lbmpc {

Error ParameterStructure::validate() const {
  if (n < 1 || m < 1) return Error::dimensions("structure: n and m must be >= 1");
  std::set<std::pair<int, std::pair<int, int>>> seen;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const LearnedParameter& p = parameters[i];
    const std::string field = "parameters[" + std::to_string(i) + "]";
    if (p.row < 0 || p.row >= n) return Error::dimensions(field + ".row: must be in [0, " + std::to_string(n) + ")");
    const int cols = p.kind == ParameterKind::A ? n : p.kind == ParameterKind::B ? m : 1;
    const int col = p.kind == ParameterKind::Offset ? 0 : p.col;
    if (col < 0 || col >= cols) return Error::dimensions(field + ".col: must be in [0, " + std::to_string(cols) + ")");
    if (!std::isfinite(p.lower) || !std::isfinite(p.upper) || p.lower > p.upper)
      return Error::value(field + ": bounds must be finite with lower <= upper");
    if (!std::isfinite(p.prior) || p.prior < p.lower || p.prior > p.upper)
      return Error::value(field + ".prior: must be within [lower, upper]");
    if (!seen.insert({static_cast<int>(p.kind), {p.row, col}}).second)
      return Error::value(field + ": the same entry is estimated twice");
  }
  return Error::none();
}

double ParameterStructure::regressor(int index, const Eigen::VectorXd& x, const Eigen::VectorXd& u) const {
  const LearnedParameter& p = parameters[static_cast<std::size_t>(index)];
  switch (p.kind) {
    case ParameterKind::A: return x(p.col);
    case ParameterKind::B: return u(p.col);
    case ParameterKind::Offset: return 1.0;
  }
  return 0.0;
}

void ParameterStructure::write(const Eigen::VectorXd& values, StepData& step) const {
  step.L.setZero();
  step.M.setZero();
  step.t.setZero();
  for (int i = 0; i < size(); ++i) {
    const LearnedParameter& p = parameters[static_cast<std::size_t>(i)];
    switch (p.kind) {
      case ParameterKind::A: step.L(p.row, p.col) = values(i); break;
      case ParameterKind::B: step.M(p.row, p.col) = values(i); break;
      case ParameterKind::Offset: step.t(p.row) = values(i); break;
    }
  }
}

int ParameterStructure::clip(Eigen::VectorXd& values) const {
  int clipped = 0;
  for (int i = 0; i < size(); ++i) {
    const LearnedParameter& p = parameters[static_cast<std::size_t>(i)];
    // A NaN estimate (a broken custom oracle) goes back to the prior rather than through.
    const double v = std::isnan(values(i)) ? p.prior : std::clamp(values(i), p.lower, p.upper);
    if (v != values(i)) ++clipped;
    values(i) = v;
  }
  return clipped;
}

Oracle::Oracle(ParameterStructure structure, Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s)
    : structure_(std::move(structure)), A_(std::move(A)), B_(std::move(B)), s_(std::move(s)) {
  throw_if_error(structure_.validate());
  const int n = structure_.n, m = structure_.m;
  throw_if_error(detail::check_matrix("A", A_, n, n));
  throw_if_error(detail::check_matrix("B", B_, n, m));
  throw_if_error(detail::check_vector("s", s_, n));
  Oracle::reset();
}

void Oracle::reset() {
  estimate_.resize(structure_.size());
  for (int i = 0; i < structure_.size(); ++i) estimate_(i) = structure_.parameters[static_cast<std::size_t>(i)].prior;
  clip_count_ = 0;
}

void Oracle::residual(const Transition& tr, Eigen::VectorXd& out) const {
  out = tr.x_now;
  out.noalias() -= A_ * tr.x_prev;
  out.noalias() -= B_ * tr.u_prev;
  out -= s_;
}

void Oracle::clip_estimate() { clip_count_ += structure_.clip(estimate_); }

}  // namespace lbmpc
