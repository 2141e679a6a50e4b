#include "lbmpc/learning/rls_oracle.hpp"

#include <algorithm>
#include <cmath>

#include "detail/dense_linalg.hpp"

namespace lbmpc {

Error RlsSettings::validate() const {
  if (!(forgetting_factor > 0 && forgetting_factor <= 1))
    return Error::settings("forgetting_factor: must be in (0, 1]");
  if (!(prior_weight > 0 && std::isfinite(prior_weight))) return Error::settings("prior_weight: must be > 0 and finite");
  return Error::none();
}

RlsOracle::RlsOracle(ParameterStructure structure, Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd s,
                     const RlsSettings& settings)
    : Oracle(std::move(structure), std::move(A), std::move(B), std::move(s)), settings_(settings) {
  throw_if_error(settings_.validate());
  rows_.resize(static_cast<std::size_t>(structure_.n));
  for (int i = 0; i < structure_.size(); ++i) rows_[static_cast<std::size_t>(structure_.parameters[static_cast<std::size_t>(i)].row)].index.push_back(i);
  for (Row& row : rows_) {
    const auto k = static_cast<Eigen::Index>(row.index.size());
    row.P.resize(k, k);
    row.phi.resize(k);
    row.gain.resize(k);
    row.Pphi.resize(k);
    row.scale.resize(k);
    for (Eigen::Index i = 0; i < k; ++i) {
      const LearnedParameter& p = structure_.parameters[static_cast<std::size_t>(row.index[static_cast<std::size_t>(i)])];
      const double half_range = 0.5 * (p.upper - p.lower);
      row.scale(i) = half_range > 0 ? half_range : 1.0;
    }
  }
  residual_.resize(structure_.n);
  RlsOracle::reset();
}

void RlsOracle::reset() {
  Oracle::reset();
  for (Row& row : rows_) {
    row.P.setZero();
    for (std::size_t i = 0; i < row.index.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      row.P(k, k) = row.scale(k) * row.scale(k) / settings_.prior_weight;
    }
  }
}

// Clipping one parameter of a row alone would leave the others at values that fit the data only
// with the unclipped one (a thrust-effectiveness estimate stuck at its bound and an offset that
// does not make up for it). Each clipped parameter is fixed at its bound and the others of the row
// move to their least-squares values given it: x_F += P_Fc / P_cc (bound - x_c), repeated while
// that pushes another one out.
void RlsOracle::project_row(Row& row) {
  const auto k = static_cast<Eigen::Index>(row.index.size());
  for (Eigen::Index pass = 0; pass < k; ++pass) {
    bool moved = false;
    for (Eigen::Index c = 0; c < k; ++c) {
      const int pc = row.index[static_cast<std::size_t>(c)];
      const LearnedParameter& p = structure_.parameters[static_cast<std::size_t>(pc)];
      const double value = estimate_(pc);
      const double bounded = std::clamp(value, p.lower, p.upper);
      if (bounded == value || !(row.P(c, c) > 0)) continue;
      const double shift = (bounded - value) / row.P(c, c);
      for (Eigen::Index i = 0; i < k; ++i)
        estimate_(row.index[static_cast<std::size_t>(i)]) += row.P(i, c) * shift;
      estimate_(pc) = bounded;
      moved = true;
    }
    if (!moved) break;
  }
}

void RlsOracle::observe(const Transition& tr) {
  residual(tr, residual_);
  const double lambda = settings_.forgetting_factor;
  for (int r = 0; r < structure_.n; ++r) {
    Row& row = rows_[static_cast<std::size_t>(r)];
    const auto k = static_cast<Eigen::Index>(row.index.size());
    if (k == 0) continue;
    double predicted = 0;
    for (Eigen::Index i = 0; i < k; ++i) {
      row.phi(i) = structure_.regressor(row.index[static_cast<std::size_t>(i)], tr.x_prev, tr.u_prev);
      predicted += row.phi(i) * estimate_(row.index[static_cast<std::size_t>(i)]);
    }
    row.Pphi.noalias() = row.P * row.phi;
    const double denominator = lambda + row.phi.dot(row.Pphi);
    row.gain = row.Pphi / denominator;
    const double error = residual_(r) - predicted;
    for (Eigen::Index i = 0; i < k; ++i) estimate_(row.index[static_cast<std::size_t>(i)]) += row.gain(i) * error;
    project_row(row);
    // P = (P - g phi' P) / lambda, kept symmetric.
    row.P.noalias() -= row.gain * row.Pphi.transpose();
    row.P /= lambda;
    detail::symmetrize_in_place(row.P);
    if (settings_.bound_covariance) {
      // The largest diagonal entry relative to its initial value h_i^2 / prior_weight.
      double largest = 0;
      for (Eigen::Index i = 0; i < k; ++i)
        largest = std::max(largest, row.P(i, i) * settings_.prior_weight / (row.scale(i) * row.scale(i)));
      if (largest > 1.0) row.P /= largest;
    }
  }
  clip_estimate();
}

}  // namespace lbmpc
