// System files (docs/systems.md): the quadrotor's files fly bitwise the built-in experiments, bad
// files are refused naming the field, the guarantee holds on the true plant where the design says
// invariant and the disturbance stays in W, and learning through a file finds the true mismatch.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lbmpc/io.hpp"
#include "lbmpc/sim/flight_json.hpp"
#include "lbmpc/sim/system.hpp"
#include "lbmpc/sim/system_plant.hpp"

namespace lbmpc {
namespace {

const std::string kSystems = std::string(LBMPC_SOURCE_DIR) + "/examples/systems/";

void expect_same_logs(const SimulationLog& a, const SimulationLog& b, const std::string& what) {
  ASSERT_EQ(a.steps, b.steps) << what;
  EXPECT_EQ(a.x_true, b.x_true) << what;
  EXPECT_EQ(a.x_hat, b.x_hat) << what;
  EXPECT_EQ(a.reference, b.reference) << what;
  EXPECT_EQ(a.u, b.u) << what;
  EXPECT_EQ(a.parameters, b.parameters) << what;
  EXPECT_EQ(a.iterations, b.iterations) << what;
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_EQ(a.source, b.source) << what;
  EXPECT_EQ(a.x_final, b.x_final) << what;
  EXPECT_EQ(a.oracle, b.oracle) << what;
  EXPECT_EQ(a.parameter_names, b.parameter_names) << what;
}

TEST(SystemFile, TheQuadrotorFilesFlyTheBuiltInExperimentsBitwise) {
  for (const auto& [file, scenario] : {std::pair{"quadrotor_hover", FlightScenario::Hover},
                                       std::pair{"quadrotor_steps", FlightScenario::Steps}}) {
    for (SolverKind kind : {SolverKind::Auto, SolverKind::SparseIpm}) {
      for (OracleKind oracle : {OracleKind::Rls, OracleKind::Ekf, OracleKind::None}) {
        FlightSettings flight;
        flight.scenario = scenario;
        flight.oracle = oracle;
        flight.solvers = {SolverOptions{}};
        flight.solvers[0].kind = kind;
        flight.steps = 400;
        const FlightResult built_in = fly(flight);

        SystemSpec system = read_system_file(kSystems + file + ".system.json");
        system.oracle = oracle;
        system.steps = 400;
        SystemFlightSettings settings;
        settings.solver = flight.solvers[0];
        const SystemFlight from_file = fly_system(system, settings);
        expect_same_logs(from_file.log, built_in.logs.front(),
                         std::string(file) + " " + std::string(to_string(kind)) + " " + std::string(to_string(oracle)));
      }
    }
  }
}

TEST(SystemFile, TheStepsFileHasTheBuiltInReferenceScheduleOverTheWholeFlight) {
  FlightSettings flight;
  flight.scenario = FlightScenario::Steps;
  const FlightResult built_in = fly(flight);
  const SystemSpec system = read_system_file(kSystems + "quadrotor_steps.system.json");
  ASSERT_EQ(system.steps, built_in.total_steps);
  for (int k = 0; k < system.steps; ++k)
    ASSERT_EQ(system_reference(system, k), Eigen::VectorXd(built_in.logs.front().reference.col(k))) << k;
}

// A minimal valid system on the double integrator's design, as JSON, for the bad-file tests.
nlohmann::json minimal_system() {
  return nlohmann::json::parse(R"({
    "format": "lbmpc-system", "version": 1,
    "design": ")" + kSystems + R"(double_integrator.design.json",
    "period": 0.1,
    "plant": {"mismatch": [{"matrix": "B", "row": 1, "col": 0, "scale": 0.9}]},
    "learning": {"oracle": "rls", "parameters": [{"matrix": "M", "row": 1, "col": 0, "lower": -0.02, "upper": 0.02}]},
    "references": {"kind": "constant", "target": [1, 0]},
    "initial_state": [0, 0],
    "steps": 50
  })");
}

std::string refusal(const nlohmann::json& system) {
  try {
    (void)system_from_json(system.dump());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SystemFile, AKalmanEstimatorInTheFileIsTheBuiltInFlightsFilter) {
  // --estimator kalman of the built-in flights: x, pitch, y, roll, z measured
  FlightSettings flight;
  flight.scenario = FlightScenario::Steps;
  flight.estimator = EstimatorKind::Kalman;
  flight.oracle = OracleKind::Ekf;
  flight.steps = 400;
  const FlightResult built_in = fly(flight);

  nlohmann::json j = nlohmann::json::parse(read_text_file(kSystems + "quadrotor_steps.system.json"));
  j["estimator"] = {{"kind", "kalman"},
                    {"measured", {0, 2, 4, 6, 8}},
                    {"process_std", {1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2}}};
  SystemSpec system = system_from_json(j.dump(), kSystems);
  system.oracle = OracleKind::Ekf;
  system.steps = 400;
  ASSERT_EQ(system.estimator, EstimatorKind::Kalman);
  SystemFlightSettings settings;
  settings.solver.kind = SolverKind::SparseIpm;
  flight.solvers = {settings.solver};
  expect_same_logs(fly_system(system, settings).log, fly(flight).logs.front(), "kalman, sparse-ipm");
  settings.solver.kind = SolverKind::Auto;
  expect_same_logs(fly_system(system, settings).log, built_in.logs.front(), "kalman, auto");
}

TEST(SystemFile, TheBuildingFliesOnItsAirTemperaturesAlone) {
  nlohmann::json j = nlohmann::json::parse(read_text_file(kSystems + "building.system.json"));
  j["estimator"] = {{"kind", "kalman"}, {"measured", {0, 1, 2}}, {"process_std", {0.05, 0.05, 0.05, 0.02, 0.02, 0.02}},
                    {"initial_estimate", {20, 20, 20, 19, 19, 19}}};
  const SystemSpec system = system_from_json(j.dump(), kSystems);
  SystemFlightSettings settings;
  settings.solver.kind = SolverKind::Auto;
  const SystemFlight flight = fly_system(system, settings);
  EXPECT_EQ(flight.log.failures, 0);
  // The air is measured (0.02 K noise): its estimate is close (0.11 K at the snap's first step).
  // The slabs never are, and the cold snap cools them in a way the model does not know: their
  // estimate drifts by up to about 0.8 K, and the air still tracks as well as with every state
  // measured.
  double air = 0, slab = 0;
  for (int k = 48; k < flight.log.steps; ++k)
    for (int i = 0; i < 6; ++i) {
      const double e = std::abs(flight.log.x_hat(i, k) - flight.log.x_true(i, k));
      (i < 3 ? air : slab) = std::max(i < 3 ? air : slab, e);
    }
  EXPECT_LT(air, 0.2);
  EXPECT_GT(slab, 0.05);  // not measured, so not exact
  EXPECT_LT(slab, 1.5);
  const SystemSpec full = read_system_file(kSystems + "building.system.json");
  EXPECT_LT(flight.metrics.tracking_cost, 1.2 * fly_system(full, settings).metrics.tracking_cost);

  for (const auto& [edit, field] : std::vector<std::pair<nlohmann::json, std::string>>{
           {{{"kind", "kalman"}, {"measured", {0, 6}}, {"process_std", 0.1}}, "estimator.measured[1]: 6 is outside the model's 6 states"},
           {{{"kind", "kalman"}, {"measured", {1, 1}}, {"process_std", 0.1}}, "estimator.measured[1]: state 1 is listed twice"},
           {{{"kind", "kalman"}, {"measured", {0}}}, "estimator: missing key \"process_std\""},
           {{{"kind", "luenberger"}}, "estimator.kind: expected none or kalman"},
           {{{"kind", "kalman"}, {"process_std", 0.1}, {"gain", 1}}, "estimator.gain: unknown key"}}) {
    nlohmann::json bad = j;
    bad["estimator"] = edit;
    try {
      (void)system_from_json(bad.dump(), kSystems);
      ADD_FAILURE() << field << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

TEST(SystemFile, BadFilesAreRefusedWithOneLineNamingTheField) {
  ASSERT_EQ(refusal(minimal_system()), "");
  struct Case {
    const char* what;
    std::function<void(nlohmann::json&)> edit;
    const char* field;
  };
  const std::vector<Case> cases = {
      {"wrong shape", [](nlohmann::json& j) { j["initial_state"] = {0, 0, 0}; }, "initial_state: expected 2 entries"},
      {"wrong shape of a plant matrix", [](nlohmann::json& j) { j["plant"]["B"] = {{0.005}, {0.1}, {0.0}}; },
       "plant.B: expected 2 rows, got 3"},
      {"plant of another size", [](nlohmann::json& j) { j["plant"]["A"] = {{1, 0.1, 0}, {0, 1, 0}, {0, 0, 1}}; },
       "plant.A: expected 2 rows, got 3"},
      {"learned entry outside the model", [](nlohmann::json& j) { j["learning"]["parameters"][0]["row"] = 2; },
       "learning.parameters[0].row: 2 is outside the model's 2 states"},
      {"learned input column outside the model", [](nlohmann::json& j) { j["learning"]["parameters"][0]["col"] = 1; },
       "learning.parameters[0].col: 1 is outside the model's 1 inputs"},
      {"bounds that exclude the prior", [](nlohmann::json& j) { j["learning"]["parameters"][0]["prior"] = 0.5; },
       "learning.parameters[0].prior: 0.5 is outside the bounds [-0.02, 0.02]"},
      {"bounds in the wrong order", [](nlohmann::json& j) { j["learning"]["parameters"][0]["lower"] = 0.05; },
       "learning.parameters[0].lower: 0.05 is above upper 0.02"},
      {"unknown key at the top", [](nlohmann::json& j) { j["plnat"] = nlohmann::json::object(); }, "plnat: unknown key"},
      {"unknown key in the plant", [](nlohmann::json& j) { j["plant"]["noize"] = 1; }, "plant.noize: unknown key"},
      {"unknown key in a learned entry", [](nlohmann::json& j) { j["learning"]["parameters"][0]["bound"] = 1; },
       "learning.parameters[0].bound: unknown key"},
      {"mismatch outside the model", [](nlohmann::json& j) { j["plant"]["mismatch"][0]["row"] = 5; },
       "plant.mismatch[0].row: 5 is outside the model's 2 states"},
      {"learned matrix name", [](nlohmann::json& j) { j["learning"]["parameters"][0]["matrix"] = "B"; },
       "learning.parameters[0].matrix: expected L, M or t"},
      {"quadrotor plant on another system", [](nlohmann::json& j) { j["plant"] = {{"kind", "quadrotor"}}; },
       "plant.kind: \"quadrotor\" is the simulated quadrotor of n = 10, m = 3"},
      {"negative noise", [](nlohmann::json& j) { j["plant"]["process_noise"] = {{"kind", "gaussian"}, {"std", {0.1, -1}}}; },
       "plant.process_noise.std[1]: must be >= 0"},
      {"repeating disturbance without an end",
       [](nlohmann::json& j) { j["plant"]["schedule"] = {{{"start", 3}, {"every", 10}, {"offset", {0, 0.1}}}}; },
       "plant.schedule[0].end: a repeating disturbance needs an end"},
      {"schedule not from step 0",
       [](nlohmann::json& j) { j["references"] = {{"kind", "schedule"}, {"targets", {{{"start", 5}, {"target", {1, 0}}}}}}; },
       "references.targets[0].start: the first target starts at step 0"},
      {"random box upside down",
       [](nlohmann::json& j) { j["references"] = {{"kind", "random"}, {"lower", {1, 0}}, {"upper", {0, 0}}}; },
       "references.lower[0]: above upper"},
      {"missing period", [](nlohmann::json& j) { j.erase("period"); }, "system: missing key \"period\""},
      {"names of another count", [](nlohmann::json& j) { j["names"] = {{"states", {"p"}}}; },
       "names.states: expected 2 names, got 1"},
      {"no model", [](nlohmann::json& j) { j.erase("design"); }, "design: give either \"design\""},
      {"a bad design inline", [](nlohmann::json& j) { j["design"] = {{"model", {{"A", "x"}}}}; }, "design.model.A"},
      {"not a system file", [](nlohmann::json& j) { j["format"] = "lbmpc-design"; }, "format: expected \"lbmpc-system\""},
      {"rls forgetting out of range", [](nlohmann::json& j) { j["learning"]["rls"] = {{"forgetting_factor", 2}}; },
       "learning.rls.forgetting_factor"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = minimal_system();
    c.edit(j);
    const std::string message = refusal(j);
    EXPECT_NE(message.find(c.field), std::string::npos) << c.what << ": got '" << message << "'";
    EXPECT_EQ(message.find('\n'), std::string::npos) << c.what;
  }
}

TEST(SystemFile, AFileNamesItsPathInErrorsAndResolvesPathsFromItsDirectory) {
  const std::string dir = (std::filesystem::temp_directory_path() / "lbmpc_test_system_paths").string();
  std::filesystem::create_directories(dir);
  nlohmann::json j = minimal_system();
  j["design"] = "no_such.design.json";
  {
    std::ofstream(dir + "/bad.system.json") << j.dump();
  }
  try {
    (void)read_system_file(dir + "/bad.system.json");
    FAIL() << "a missing design file was accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(dir + "/bad.system.json: design: "), std::string::npos) << message;
    EXPECT_NE(message.find(dir + "/no_such.design.json"), std::string::npos) << message;
  }
}

TEST(SystemPlant, TheScheduleActsOnItsStepsAndUniformNoiseStaysInItsBox) {
  DisturbanceEvent once{"once", 2, 4, 0, Eigen::VectorXd::Constant(1, 1.0)};
  DisturbanceEvent daily{"daily", 1, 3, 5, Eigen::VectorXd::Constant(1, 10.0)};
  std::vector<int> on_once, on_daily;
  for (int k = 0; k < 12; ++k) {
    if (once.active(k)) on_once.push_back(k);
    if (daily.active(k)) on_daily.push_back(k);
  }
  EXPECT_EQ(on_once, (std::vector<int>{2, 3}));
  EXPECT_EQ(on_daily, (std::vector<int>{1, 2, 6, 7, 11}));

  NoiseSpec uniform;
  uniform.kind = NoiseKind::Uniform;
  uniform.lower = Eigen::VectorXd::Constant(1, -0.5);
  uniform.upper = Eigen::VectorXd::Constant(1, 0.25);
  SystemPlant plant(Eigen::MatrixXd::Zero(1, 1), Eigen::MatrixXd::Zero(1, 1), Eigen::VectorXd::Zero(1), uniform, NoiseSpec{},
                    {once, daily}, 7);
  plant.reset(Eigen::VectorXd::Zero(1));
  double lowest = 1, highest = -1;
  for (int k = 0; k < 2000; ++k) {
    plant.step(Eigen::VectorXd::Zero(1));
    const double x = plant.state()(0) - (once.active(k) ? 1.0 : 0.0) - (daily.active(k) ? 10.0 : 0.0);
    lowest = std::min(lowest, x);
    highest = std::max(highest, x);
  }
  EXPECT_GE(lowest, -0.5);
  EXPECT_LE(highest, 0.25);
  EXPECT_LT(lowest, -0.45);  // the draws fill the box
  EXPECT_GT(highest, 0.2);
}

// Where the design says "invariant" and the true plant's deviation stays inside W (state
// feedback, as the guarantee assumes), every QP is feasible and the true state never leaves X.
TEST(SystemFile, TheGuaranteeHoldsOnTheTruePlantOverManySeeds) {
  struct Case {
    const char* file;
    double noise_fraction;  // of W, uniform (the examples' own plant for the double integrator)
    bool keep_mismatch;
  };
  for (const Case& c : {Case{"double_integrator", 0, true}, Case{"mass_chain", 1.0, false}, Case{"building", 1.0, false}}) {
    SystemSpec system = read_system_file(kSystems + c.file + ".system.json");
    design::DesignReport report;
    const Problem problem = system_problem(system, &report);
    ASSERT_TRUE(report.guarantee.holds) << c.file;
    system.measurement_noise_scale = 0;
    if (!c.keep_mismatch) {
      system.mismatch_scale = 0;
      system.disturbances.clear();
      system.process_noise.kind = NoiseKind::Uniform;
      system.process_noise.lower = c.noise_fraction * system.design->w_lower;
      system.process_noise.upper = c.noise_fraction * system.design->w_upper;
    }
    system.steps = 300;
    for (unsigned seed = 1; seed <= 12; ++seed) {
      system.seed = seed;
      for (OracleKind oracle : {OracleKind::Rls, OracleKind::None}) {
        system.oracle = oracle;
        SystemFlightSettings settings;
        settings.solver.kind = SolverKind::Auto;
        settings.problem = &problem;
        const SimulationLog log = fly_system(system, settings).log;
        const std::string what = std::string(c.file) + " seed " + std::to_string(seed) + " " + std::string(to_string(oracle));
        EXPECT_EQ(log.failures, 0) << what;
        EXPECT_EQ(log.fallbacks, 0) << what;
        EXPECT_EQ(log.state_violations, 0) << what << " worst " << log.max_state_violation;
        EXPECT_EQ(log.input_violations, 0) << what;
        EXPECT_EQ(log.prediction_violations, 0) << what;
      }
    }
  }
}

TEST(SystemFile, LearningThroughTheFileFindsTheTrueMismatchAndRemovesTheSteadyStateError) {
  SystemSpec system = read_system_file(kSystems + "double_integrator.system.json");
  SystemFlightSettings settings;
  settings.solver.kind = SolverKind::Auto;
  system.oracle = OracleKind::Rls;
  const SystemFlight learned = fly_system(system, settings);
  system.oracle = OracleKind::None;
  const SystemFlight nominal = fly_system(system, settings);
  ASSERT_EQ(learned.metrics.true_parameters.size(), 2);
  EXPECT_NEAR(learned.metrics.true_parameters(0), -0.15 * 0.1, 1e-15);  // B(1,0) = 0.1 scaled by 0.85
  EXPECT_NEAR(learned.metrics.true_parameters(1), -0.004, 1e-15);
  EXPECT_LT(learned.metrics.final_parameter_error, 1e-3);
  EXPECT_GT(nominal.metrics.final_parameter_error, 1e-2);
  EXPECT_LT(learned.metrics.settled_tracking_cost, 0.2 * nominal.metrics.settled_tracking_cost);
}

TEST(SystemFlightJson, AFlightWithASystemKeyFliesTheFileWithItsOverrides) {
  const std::string file = kSystems + "double_integrator.system.json";
  const std::string text = R"({"system": ")" + file + R"(", "steps": 80, "seed": 3, "oracle": "rls",
                               "mismatch_scale": 0, "solver": "sparse-ipm"})";
  const nlohmann::json figures = nlohmann::json::parse(fly_json(text));
  EXPECT_EQ(figures["steps"], 80);
  EXPECT_EQ(figures["solver"], "sparse-ipm");
  EXPECT_EQ(figures["oracle"], "rls");
  EXPECT_EQ(figures["true_parameters"], (std::vector<double>{0.0, 0.0}));

  SystemSpec system = read_system_file(file);
  system.steps = 80;
  system.seed = 3;
  system.mismatch_scale = 0;
  SystemFlightSettings settings;
  settings.solver.kind = SolverKind::SparseIpm;
  const SystemFlight direct = fly_system(system, settings);
  EXPECT_EQ(figures["tracking_cost"].get<double>(), direct.metrics.tracking_cost);

  for (const char* key : {R"("mass": 1.2)", R"("thrust_efficiency": 0.8)", R"("scenario": "hover")"}) {
    try {
      (void)fly_json(R"({"system": ")" + file + R"(", )" + key + "}");
      ADD_FAILURE() << key << " was accepted on a system flight";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("a key of the built-in quadrotor's flights"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)fly_json(R"({"noise_scale": 2})"), InputError);  // a system key on a quadrotor flight
  EXPECT_THROW((void)fly_json(R"({"system": ")" + file + R"(", "mismatch_scale": -1})"), InputError);
}

TEST(SystemBench, EverySolverSolvesTheSameRecordedLoopAndAgrees) {
  SystemSpec system = read_system_file(kSystems + "mass_chain.system.json");
  system.steps = 150;
  const Problem problem = system_problem(system);
  std::vector<SolverOptions> solvers(3);
  solvers[0].kind = SolverKind::Auto;
  solvers[1].kind = SolverKind::SparseIpm;
  solvers[2].kind = SolverKind::DenseActiveSet;
  const SystemBench bench = bench_system(system, problem, solvers);
  ASSERT_EQ(bench.results.size(), 3u);
  for (const ScenarioResult& r : bench.results) {
    EXPECT_EQ(r.steps, 150);
    EXPECT_EQ(r.failures, 0) << to_string(r.solver);
    EXPECT_LT(r.max_u0_difference, 1e-6) << to_string(r.solver);
  }
  // the replayed first solver answers as it did in the loop
  for (int k = 0; k < 150; ++k)
    ASSERT_EQ(bench.results[0].applied[static_cast<std::size_t>(k)], Eigen::VectorXd(bench.flight.log.u.col(k))) << k;
}

}  // namespace
}  // namespace lbmpc
