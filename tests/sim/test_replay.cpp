// replay_steps: the steps a closed loop solved, recorded through the JSONL step records
// (--record), solved again by every solver. The solver that drove the loop must reproduce its
// inputs exactly, the others agree to the solver tolerance.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sim/flight.hpp"
#include "support/input_error.hpp"

namespace lbmpc {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using test::error_of;

constexpr int kN = 5, kSteps = 60;

// The steps a loop hands its solver, through the file format: a record that is not exact to the
// last bit makes the replay differ from the flight.
class Recording {
 public:
  Recording() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("lbmpc_test_replay_" + std::to_string(rd()) + ".jsonl");
    out_.open(path_);
  }
  ~Recording() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  std::function<void(int, const StepData&)> hook() {
    return [this](int k, const StepData& step) { out_ << step_record_to_json(step, k) << '\n'; };
  }
  std::vector<StepData> read(const Dimensions& dims, std::vector<int>* k = nullptr) {
    out_.close();
    return read_step_records(path_.string(), dims, k);
  }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

ScenarioSettings disturbed(SolverKind driver) {
  ScenarioSettings s;
  s.scenario = Scenario::Disturbed;
  s.N = kN;
  s.steps = kSteps;
  s.hold_steps = 20;  // three target jumps in 60 steps
  s.solver.kind = driver;
  return s;
}

double max_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).cwiseAbs().maxCoeff(); }

TEST(Replay, TheDrivingSolverReproducesTheDisturbedLoopExactlyAndTheOthersAgree) {
  Recording recording;
  ScenarioSettings s = disturbed(SolverKind::SparseIpm);
  s.on_step_data = recording.hook();
  const ScenarioResult flown = run_scenario(s);
  ASSERT_EQ(flown.failures, 0);

  const Problem problem = quadrotor::problem(kN);
  std::vector<int> k;
  const std::vector<StepData> steps = recording.read(problem.dims, &k);
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(kSteps));
  for (int i = 0; i < kSteps; ++i) ASSERT_EQ(k[static_cast<std::size_t>(i)], i);

  std::vector<SolverOptions> solvers;
  for (SolverKind kind : {SolverKind::SparseIpm, SolverKind::DenseActiveSet, SolverKind::Auto})
    solvers.push_back(SolverOptions{kind, {}, {}});
  int progress = 0;
  const auto replayed = replay_steps(problem, steps, solvers, {}, [&](int done) { progress = done; });
  EXPECT_EQ(progress, kSteps);
  ASSERT_EQ(replayed.size(), solvers.size());

  const ScenarioResult& same = replayed[0];
  ASSERT_EQ(same.u0.size(), flown.u0.size());
  for (std::size_t i = 0; i < flown.u0.size(); ++i) {
    EXPECT_EQ(same.u0[i], flown.u0[i]) << "step " << i << ": " << max_difference(same.u0[i], flown.u0[i]);
    EXPECT_EQ(same.applied[i], flown.applied[i]) << "step " << i;
    EXPECT_EQ(same.x[i], flown.x[i]) << "step " << i;  // x is the recorded x_hat
    EXPECT_EQ(same.iterations[i], flown.iterations[i]) << "step " << i;
  }
  EXPECT_EQ(same.max_u0_difference, 0.0);
  EXPECT_EQ(same.final_z, steps.back().x_hat(8));

  for (const ScenarioResult& r : replayed) {
    SCOPED_TRACE(std::string(to_string(r.solver)));
    EXPECT_EQ(r.N, kN);
    EXPECT_EQ(r.steps, kSteps);
    EXPECT_EQ(r.failures, 0);
    EXPECT_EQ(r.fallbacks, 0);
    EXPECT_EQ(r.input_violations, 0);
    ASSERT_EQ(r.solve_us.size(), static_cast<std::size_t>(kSteps));
    ASSERT_EQ(r.status.size(), static_cast<std::size_t>(kSteps));
    EXPECT_GT(r.median_us, 0.0);
    EXPECT_LE(r.median_us, r.p99_us);
    EXPECT_LE(r.p99_us, r.max_us);
    EXPECT_GE(r.max_iterations, r.mean_iterations);
    EXPECT_LT(r.max_u0_difference, 1e-6);
    double against_flight = 0;
    for (std::size_t i = 0; i < flown.u0.size(); ++i)
      against_flight = std::max(against_flight, max_difference(r.u0[i], flown.u0[i]));
    EXPECT_LT(against_flight, 1e-6);
  }
}

TEST(Replay, WarmStartsCarryOverAsInFlight) {
  // The active set warm-starts from the previous step's working set: replaying the steps in order
  // through one controller gives the flight's iterations and inputs; cold, it would not.
  Recording recording;
  ScenarioSettings s = disturbed(SolverKind::DenseActiveSet);
  s.on_step_data = recording.hook();
  const ScenarioResult flown = run_scenario(s);
  const Problem problem = quadrotor::problem(kN);
  const auto replayed = replay_steps(problem, recording.read(problem.dims), {s.solver}).front();
  EXPECT_EQ(replayed.iterations, flown.iterations);
  for (std::size_t i = 0; i < flown.u0.size(); ++i) EXPECT_EQ(replayed.u0[i], flown.u0[i]) << "step " << i;
}

TEST(Replay, ARecordedSimulatedFlightReplaysToTheSameInputs) {
  Recording recording;
  FlightSettings f;
  f.scenario = FlightScenario::Hover;
  f.N = kN;
  f.steps = 60;
  f.on_step_data = recording.hook();
  const FlightResult flight = fly(f);
  const SimulationLog& log = flight.logs.front();
  const Problem problem = quadrotor::problem(kN);
  const std::vector<StepData> steps = recording.read(problem.dims);
  ASSERT_EQ(steps.size(), 60u);
  const ScenarioResult replayed = replay_steps(problem, steps, f.solvers).front();
  for (int k = 0; k < log.steps; ++k) {
    EXPECT_EQ(steps[static_cast<std::size_t>(k)].x_hat, log.x_hat.col(k)) << "step " << k;
    EXPECT_EQ(replayed.applied[static_cast<std::size_t>(k)], log.u.col(k)) << "step " << k;
  }
}

TEST(Replay, BadInputNamesTheStepAndField) {
  const Problem problem = quadrotor::problem(kN);
  const std::vector<SolverOptions> sparse = {SolverOptions{}};
  EXPECT_THAT(error_of([&] { (void)replay_steps(problem, {}, sparse); }), HasSubstr("steps: no recorded steps"));

  std::vector<StepData> steps(3, StepData::zeros(problem.dims));
  for (StepData& step : steps) step.set_constant_reference(quadrotor::hover_state(-1.0));
  EXPECT_THAT(error_of([&] { (void)replay_steps(problem, steps, {}); }), HasSubstr("solvers"));

  std::vector<StepData> short_state = steps;
  short_state[2].x_hat.resize(9);
  EXPECT_THAT(error_of([&] { (void)replay_steps(problem, short_state, sparse); }),
              HasSubstr("steps[2].x_hat: expected 10 entries, got 9"));

  std::vector<StepData> other_horizon = steps;
  other_horizon[1].xstar = Eigen::MatrixXd::Zero(10, 30);
  EXPECT_THAT(error_of([&] { (void)replay_steps(problem, other_horizon, sparse); }),
              AllOf(HasSubstr("steps[1].xstar"), HasSubstr("30"), HasSubstr("N = 5")));

  std::vector<StepData> not_finite = steps;
  not_finite[0].L(3, 4) = std::nan("");
  EXPECT_THAT(error_of([&] { (void)replay_steps(problem, not_finite, sparse); }), HasSubstr("steps[0].L"));
}

}  // namespace
}  // namespace lbmpc
