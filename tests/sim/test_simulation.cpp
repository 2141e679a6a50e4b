// The closed loop with learning: reproduction of the reference scenario, reproducibility, and the
// paper's experiments' acceptance figures (docs/simulation.md).
#include <gtest/gtest.h>

#include <sstream>

#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sim/flight.hpp"

namespace lbmpc {
namespace {

TEST(Simulation, NominalPlantAndConstantOracleReproduceScenarioHoverExactly) {
  for (SolverKind kind : kAllSolverKinds) {
    ScenarioSettings reference;
    reference.N = 10;
    reference.steps = 300;
    reference.solver.kind = kind;
    const ScenarioResult expected = run_scenario(reference);

    FlightSettings flight;
    flight.N = 10;
    flight.steps = 300;
    flight.nominal_plant = true;
    flight.oracle = OracleKind::Constant;
    flight.solvers = {reference.solver};
    const FlightResult got = fly(flight);
    const SimulationLog& log = got.logs.front();
    ASSERT_EQ(log.steps, 300);
    for (int k = 0; k < 300; ++k) {
      ASSERT_EQ(Eigen::VectorXd(log.x_true.col(k)), expected.x[k]) << to_string(kind) << " step " << k;
      ASSERT_EQ(Eigen::VectorXd(log.u.col(k)), expected.applied[k]) << to_string(kind) << " step " << k;
    }
  }
}

TEST(Simulation, TheSameSeedGivesTheSameFlightAndAnotherSeedAnother) {
  FlightSettings s;
  s.steps = 150;
  s.plant.seed = 7;
  const FlightResult a = fly(s), b = fly(s);
  EXPECT_EQ(a.logs[0].x_true, b.logs[0].x_true);
  EXPECT_EQ(a.logs[0].parameters, b.logs[0].parameters);
  s.plant.seed = 8;
  const FlightResult c = fly(s);
  EXPECT_NE(a.logs[0].x_true, c.logs[0].x_true);
}

TEST(Simulation, LearningHalvesTheSteadyStateAltitudeErrorInHover) {
  FlightSettings s;  // hover, N = 5, simulated quadrotor (ground effect, 0.88 thrust efficiency)
  s.oracle = OracleKind::None;
  const FlightMetrics none = fly(s).metrics[0];
  for (OracleKind kind : {OracleKind::Rls, OracleKind::Ekf}) {
    s.oracle = kind;
    const FlightResult learned = fly(s);
    const FlightMetrics& m = learned.metrics[0];
    EXPECT_LE(m.steady_state_altitude_error, 0.5 * none.steady_state_altitude_error) << to_string(kind);
    EXPECT_LT(m.tracking_cost, none.tracking_cost) << to_string(kind);
    // The learned model's hover thrust is the true one to 1 %.
    EXPECT_NEAR(m.learned_hover_thrust, m.true_hover_thrust, 0.01 * m.true_hover_thrust) << to_string(kind);
    EXPECT_EQ(learned.logs[0].failures, 0) << to_string(kind);
    EXPECT_EQ(learned.logs[0].state_violations, 0) << to_string(kind);
  }
  EXPECT_GT(none.steady_state_altitude_error, 0.05);  // the mismatch is real
}

TEST(Simulation, DualKalmanFilterFromPositionsAndAnglesAlsoLearnsTheHover) {
  FlightSettings s;
  s.estimator = EstimatorKind::Kalman;  // measures x, pitch, y, roll, z only
  s.oracle = OracleKind::None;
  const FlightMetrics none = fly(s).metrics[0];
  s.oracle = OracleKind::Ekf;  // with the Kalman state filter: the vehicle's dual EKF
  const FlightResult dual = fly(s);
  EXPECT_LE(dual.metrics[0].steady_state_altitude_error, 0.5 * none.steady_state_altitude_error);
  EXPECT_EQ(dual.logs[0].failures, 0);
  EXPECT_EQ(dual.logs[0].state_violations, 0);
  // The unmeasured vertical velocity is estimated: within 5 cm/s of the truth after the descent.
  const SimulationLog& log = dual.logs[0];
  for (int k = 200; k < log.steps; ++k) ASSERT_NEAR(log.x_hat(9, k), log.x_true(9, k), 0.05) << "step " << k;
}

TEST(KalmanEstimator, TracksTheStateOfTheNominalPlantFromPositionsOnly) {
  const Problem problem = quadrotor::problem(5);
  ConstantOracle oracle(quadrotor::learning_structure(), problem.A, problem.B, problem.s);
  KalmanSettings ks;
  ks.measured = {0, 4, 8};
  ks.process_std = Eigen::VectorXd::Constant(10, 1e-4);
  ks.measurement_std = Eigen::VectorXd::Constant(10, 1e-3);
  KalmanEstimator filter(problem, oracle, ks);
  LinearPlant plant(problem.A, problem.B, problem.s, Eigen::VectorXd::Constant(10, 1e-4),
                    Eigen::VectorXd::Constant(10, 1e-3), 3);
  Eigen::VectorXd x0 = quadrotor::hover_state(-1.0);
  x0(1) = 0.5;  // moving: the filter must find the velocity it does not measure
  plant.reset(x0);
  Eigen::VectorXd y(10), u(3);
  u << 0.0, 0.0, 14.01;
  for (int k = 0; k < 200; ++k) {
    plant.measure(y);
    filter.update(u, y);
    plant.step(u);
  }
  plant.measure(y);
  filter.update(u, y);
  EXPECT_LT((filter.estimate() - plant.state()).cwiseAbs().maxCoeff(), 0.02);
  KalmanSettings bad = ks;
  bad.measured = {0, 12};
  EXPECT_NE(bad.validate(10).message.find("measured[1]"), std::string::npos);
}

TEST(Simulation, StepsReachEveryTargetWithoutFailuresOrViolations) {
  for (SolverKind kind : kAllSolverKinds) {
    FlightSettings s;
    s.scenario = FlightScenario::Steps;
    s.solvers = {SolverOptions{kind, {}, {}}};
    const FlightResult r = fly(s);
    const SimulationLog& log = r.logs[0];
    EXPECT_EQ(log.steps, 1800);
    EXPECT_EQ(log.failures, 0) << to_string(kind);
    EXPECT_EQ(log.input_violations, 0) << to_string(kind);
    EXPECT_EQ(log.state_violations, 0) << to_string(kind);
    EXPECT_EQ(log.prediction_violations, 0) << to_string(kind);
    ASSERT_EQ(r.metrics[0].segment_min_error.size(), 20u);
    EXPECT_EQ(r.metrics[0].segments_reached, 20) << to_string(kind);
    for (double e : r.metrics[0].segment_min_error) EXPECT_LE(e, 0.05);
  }
}

TEST(Simulation, CompareFliesEverySolverAndTheirTrajectoriesAgree) {
  FlightSettings s;
  s.scenario = FlightScenario::Compare;
  s.steps = 400;
  s.solvers = {SolverOptions{SolverKind::SparseIpm, {}, {}}, SolverOptions{SolverKind::DenseActiveSet, {}, {}}};
  const FlightResult r = fly(s);
  ASSERT_EQ(r.logs.size(), 2u);
  EXPECT_EQ(r.metrics[0].max_position_difference, 0.0);
  // Both solve the same QPs to ~1e-7; over 400 steps the flights stay within a millimetre.
  EXPECT_LT(r.metrics[1].max_position_difference, 1e-3);
}

TEST(Simulation, CsvHasOneRowPerStepAndNamedColumns) {
  FlightSettings s;
  s.steps = 20;
  const SimulationLog log = fly(s).logs[0];
  std::ostringstream out;
  std::vector<std::string> states, inputs;
  for (int i = 0; i < 10; ++i) states.emplace_back(quadrotor::state_name(i));
  for (int i = 0; i < 3; ++i) inputs.emplace_back(quadrotor::input_name(i));
  write_csv(log, out, states, inputs);
  std::istringstream in(out.str());
  std::string header, line;
  std::getline(in, header);
  EXPECT_NE(header.find("x_z,"), std::string::npos);
  EXPECT_NE(header.find("u_thrust,"), std::string::npos);
  EXPECT_NE(header.find("p_M_9_2"), std::string::npos);
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  int rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(fields(line), fields(header));
    ++rows;
  }
  EXPECT_EQ(rows, 20);
}

TEST(Simulation, BadInputIsReportedNamingTheField) {
  FlightSettings s;
  s.N = 0;
  EXPECT_THROW(fly(s), InputError);
  QuadrotorPlantSettings plant;
  plant.thrust_efficiency = -1;
  EXPECT_NE(plant.validate().message.find("thrust_efficiency"), std::string::npos);
  plant = {};
  plant.process_noise_std = Eigen::VectorXd::Ones(3);
  EXPECT_NE(plant.validate().message.find("process_noise_std"), std::string::npos);
  const Problem problem = quadrotor::problem(5);
  LinearPlant wrong(Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Ones(2, 1), Eigen::VectorXd::Zero(2));
  RlsOracle oracle(quadrotor::learning_structure(), problem.A, problem.B, problem.s);
  StepData step = StepData::zeros(problem.dims);
  try {
    simulate(problem, wrong, oracle, step, Eigen::VectorXd::Zero(10), SolverOptions{}, SimulationSettings{});
    FAIL() << "a plant of the wrong size was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plant"), std::string::npos);
  }
}

TEST(QuadrotorPlant, WithoutTheUnmodelledEffectsItIsTheNominalModel) {
  const Problem problem = quadrotor::problem(5);
  QuadrotorPlantSettings s;
  s.thrust_efficiency = 0.91;
  s.ground_effect = false;
  s.drag = 0;
  s.tilt_coupling = false;
  s.noise = false;
  s.substeps = 50;
  QuadrotorPlant plant(problem, s);
  Eigen::VectorXd x(10), u(3);
  x << 0.1, -0.2, 0.05, 0.3, -0.4, 0.1, -0.02, 0.2, -1.5, 0.3;
  u << 0.1, -0.2, 13.0;
  plant.reset(x);
  plant.step(u);
  const Eigen::VectorXd expected = problem.A * x + problem.B * u + problem.s;
  // The identified model (4 digits) and the 1.3 kg / 0.91 / 9.81 altitude model, exactly
  // discretised, up to RK4's error.
  EXPECT_LT((plant.state() - expected).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(QuadrotorPlant, GroundEffectGrowsNearTheFloor) {
  const QuadrotorPlant plant(quadrotor::problem(5));
  EXPECT_GT(plant.ground_effect_gain(0.2), plant.ground_effect_gain(1.0));
  EXPECT_GT(plant.ground_effect_gain(1.0), 1.0);
  EXPECT_NEAR(plant.ground_effect_gain(100.0), 1.0, 1e-6);
  EXPECT_TRUE(std::isfinite(plant.ground_effect_gain(0.0)));
}

}  // namespace
}  // namespace lbmpc
