// The L1 weight of soft rows from sampled multipliers of the hard problem (soft_weights.hpp).
#include "lbmpc/design/soft_weights.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "lbmpc/design/polytope.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace lbmpc::design {

Error SoftWeightSettings::validate() const {
  if (samples < 1) return Error::settings("soft.samples: must be >= 1, got " + std::to_string(samples));
  if (!(std::isfinite(margin) && margin >= 1)) return Error::settings("soft.margin: must be finite and >= 1");
  return Error::none();
}

namespace {

// The rows of the problem's row order (stage i: Fu, then Fx; the terminal rows last) that the soft
// variant softens: every Fx row, every terminal row with a nonzero F_xTheta row.
std::vector<char> softened_rows(const Problem& p) {
  std::vector<char> soft;
  for (int i = 0; i < p.dims.N; ++i) {
    soft.insert(soft.end(), static_cast<std::size_t>(p.dims.lu[i]), 0);
    soft.insert(soft.end(), static_cast<std::size_t>(p.dims.lx[i]), 1);
  }
  for (Eigen::Index r = 0; r < p.terminal.F_xTheta.rows(); ++r)
    soft.push_back(p.terminal.F_xTheta.row(r).cwiseAbs().maxCoeff() > 0 ? 1 : 0);
  return soft;
}

}  // namespace

SoftWeightSuggestion suggest_soft_weight(const Problem& problem, const SoftWeightSettings& settings) {
  throw_if_error(settings.validate());
  const Problem hard = problem.hardened();
  throw_if_error(hard.validate());
  const int n = hard.dims.n;
  const Polytope X{hard.stages[0].Fx, hard.stages[0].fx};
  // the bounding box of the stage-0 state set
  Eigen::VectorXd lower(n), upper(n);
  constexpr double kUnbounded = 1e3;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd e = Eigen::VectorXd::Unit(n, i);
    const LpResult hi = maximise(X, e), lo = maximise(X, -e);
    if (hi.status == LpStatus::Infeasible || lo.status == LpStatus::Infeasible)
      throw InputError("stages[0].Fx, stages[0].fx: the state set is empty");
    upper(i) = hi.status == LpStatus::Optimal ? hi.value : kUnbounded;
    lower(i) = lo.status == LpStatus::Optimal ? -lo.value : -kUnbounded;
  }
  std::mt19937 rng(settings.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto draw = [&](Eigen::VectorXd& x) {
    for (int attempt = 0; attempt < 1000; ++attempt) {
      for (int i = 0; i < n; ++i) x(i) = lower(i) + (upper(i) - lower(i)) * unit(rng);
      if (violation(X, x) <= 0) return;
    }
  };
  SparseIpmSolver solver;
  IpmSettings cold;  // the sampled states are unrelated: no solve starts from the one before
  cold.warm_start = WarmStart::Cold;
  throw_if_error(solver.setup(hard, cold));
  StepData step = StepData::zeros(hard.dims);
  Eigen::VectorXd reference(n);
  const std::vector<char> soft = softened_rows(hard);
  std::vector<double> largest;
  SoftWeightSuggestion out;
  out.samples = settings.samples;
  out.margin = settings.margin;
  for (int k = 0; k < settings.samples; ++k) {
    draw(step.x_hat);
    draw(reference);
    step.set_constant_reference(reference);
    throw_if_error(solver.update(step));
    if (solver.solve() != SolveStatus::Solved) continue;
    const Eigen::VectorXd& lambda = solver.solution().multipliers;
    double worst = 0;
    for (Eigen::Index r = 0; r < lambda.size(); ++r)
      if (soft[static_cast<std::size_t>(r)]) worst = std::max(worst, lambda(r));
    largest.push_back(worst);
  }
  out.solved = static_cast<int>(largest.size());
  if (largest.empty())
    throw InputError("soft: none of the " + std::to_string(settings.samples) +
                     " sampled QPs is feasible with the rows hard: give soft.l1 by hand");
  std::sort(largest.begin(), largest.end());
  out.largest_multiplier = largest.back();
  // the 90th percentile of the samples where such a row binds (most bind none: their multipliers
  // are zero to rounding, and would make the percentile a matter of how many were drawn; the
  // largest ones grow with the sample, towards the edge of the feasible set)
  const double binds = 1e-6 * std::max(1.0, out.largest_multiplier);
  const auto first = std::upper_bound(largest.begin(), largest.end(), binds);
  out.binding = static_cast<int>(largest.end() - first);
  if (out.binding > 0) {
    const std::size_t rank = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(out.binding)));
    out.p90_multiplier = *(first + static_cast<std::ptrdiff_t>(std::max<std::size_t>(rank, 1) - 1));
  }
  out.l1 = settings.margin * std::max(out.p90_multiplier, 1.0);
  const auto exact = std::upper_bound(largest.begin(), largest.end(), out.l1) - largest.begin();
  out.exact_fraction = static_cast<double>(exact) / static_cast<double>(largest.size());
  return out;
}

}  // namespace lbmpc::design
