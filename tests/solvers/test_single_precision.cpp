// The sparse solver in float against the same solver in double, step by step on the paper's
// closed loops (hover and steps, varying oracle) at horizons 5..240: every float solve converges
// with IpmSettings::single_precision() and its u0 agrees with double's to 1e-4 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "lbmpc/scenario.hpp"
#include "lbmpc/sparse_ipm.hpp"
#include "lbmpc/quadrotor.hpp"
#include "support/closed_loops.hpp"

namespace lbmpc {
namespace {

struct Comparison {
  int float_failures = 0;
  int double_failures = 0;
  double worst_relative_u0 = 0;  // max over steps of |u0_f - u0_d|_inf / max(1, |u0_d|_inf)
  double mean_iterations_float = 0;
};

Comparison compare(Scenario scenario, int N, int steps) {
  ScenarioSettings s;
  s.scenario = scenario;
  s.oracle = OracleMode::Varying;
  s.N = N;
  s.steps = steps;
  SolverOptions double_options, float_options;
  float_options.ipm = IpmSettings::single_precision();
  float_options.ipm_precision = Precision::Single;
  const std::vector<ScenarioResult> r = run_scenario_with(s, {double_options, float_options});
  Comparison c;
  c.double_failures = r[0].failures;
  c.float_failures = r[1].failures;
  c.mean_iterations_float = r[1].mean_iterations;
  for (std::size_t k = 0; k < r[0].u0.size(); ++k) {
    const double scale = std::max(1.0, r[0].u0[k].lpNorm<Eigen::Infinity>());
    c.worst_relative_u0 = std::max(c.worst_relative_u0, (r[1].u0[k] - r[0].u0[k]).lpNorm<Eigen::Infinity>() / scale);
  }
  return c;
}

TEST(SinglePrecision, HoverAndStepsAgreeWithDoubleAtEveryHorizon) {
  for (Scenario scenario : {Scenario::Hover, Scenario::Steps}) {
    for (int N : {5, 15, 30, 60, 120, 240}) {
      const int steps = scenario == Scenario::Hover ? 200 : 400;  // steps: 2.5 left/right cycles
      const Comparison c = compare(scenario, N, steps);
      SCOPED_TRACE(std::string(to_string(scenario)) + " N = " + std::to_string(N));
      EXPECT_EQ(c.double_failures, 0);
      EXPECT_EQ(c.float_failures, 0);
      EXPECT_LE(c.worst_relative_u0, 1e-4);
      EXPECT_GT(c.worst_relative_u0, 0.0);  // it really ran in float
      RecordProperty(std::string(to_string(scenario)) + "_N" + std::to_string(N) + "_relative_u0",
                     test::format_number(c.worst_relative_u0));  // --gtest_output=xml shows them
    }
  }
}

TEST(SinglePrecision, SetupKeepsThePrecisionAndRejectsAnUnknownOne) {
  SparseIpmSolver solver;
  const Problem p = quadrotor::problem(5);
  ASSERT_TRUE(solver.setup(p, IpmSettings::single_precision(), Precision::Single).ok());
  EXPECT_EQ(solver.precision(), Precision::Single);
  const Error e = solver.setup(p, {}, static_cast<Precision>(7));
  EXPECT_EQ(e.code, ErrorCode::InvalidSettings);
  EXPECT_NE(e.message.find("precision"), std::string::npos);
}

TEST(SinglePrecision, SettingsAreValid) {
  EXPECT_TRUE(IpmSettings::single_precision().validate().ok());
  EXPECT_EQ(IpmSettings::single_precision().first_invalid(), nullptr);
  IpmSettings bad;
  bad.step_fraction = 2;
  ASSERT_NE(bad.first_invalid(), nullptr);
  EXPECT_EQ(bad.validate().message, bad.first_invalid());
}

}  // namespace
}  // namespace lbmpc
