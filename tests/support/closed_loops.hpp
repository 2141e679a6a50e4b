#pragma once
// Pieces of the closed loops the solver tests drive by hand: the varying oracle of lbmpc-qp.md and
// the steps reference, written into a StepData in place (no allocation), the elementwise
// difference of two answers, and a number formatter for the figures the tests record with
// RecordProperty.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "lbmpc/scenario.hpp"
#include "lbmpc/step_data.hpp"

namespace lbmpc::test {

/// Step k of the varying oracle: L, M, t of `base` times 1 + 0.2 sin(2 pi k / 100). Same sizes,
/// so Eigen assigns in place.
inline void set_varying_oracle(StepData& step, const StepData& base, int k) {
  const double f = 1.0 + 0.2 * std::sin(2.0 * M_PI * k / 100.0);
  step.L = f * base.L;
  step.M = f * base.M;
  step.t = f * base.t;
}

/// The steps scenario's reference at step k: `left` for 80 steps, then `hold` for 80, ...
inline void set_steps_reference(StepData& step, int k, const Eigen::VectorXd& left, const Eigen::VectorXd& hold) {
  step.set_constant_reference((k / 80) % 2 == 0 ? left : hold);
}

/// Largest elementwise |a - b| / max(1, |b|), of matrices of any scalar (a fixed solver's float
/// answer against a double one).
template <class A, class B>
double largest_relative_difference(const A& a, const B& b) {
  const Eigen::MatrixXd da = a.template cast<double>(), db = b.template cast<double>();
  return ((da - db).cwiseAbs().array() / db.cwiseAbs().array().max(1.0)).maxCoeff();
}

/// The steps of a short disturbed loop (learning on, noise, a target jump every 40 steps), flown
/// with the default solver and recorded once.
inline std::vector<StepData> disturbed_steps(int N, int steps, unsigned seed) {
  std::vector<StepData> recorded;
  ScenarioSettings settings;
  settings.scenario = Scenario::Disturbed;
  settings.N = N;
  settings.steps = steps;
  settings.seed = seed;
  settings.on_step_data = [&](int, const StepData& step) { recorded.push_back(step); };
  (void)run_scenario(settings);
  return recorded;
}

/// "%.3g" of x, for RecordProperty (std::to_string would print 1e-7 as 0.000000).
inline std::string format_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", x);
  return text;
}

}  // namespace lbmpc::test
