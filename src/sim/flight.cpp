#include "lbmpc/sim/flight.hpp"

#include <cmath>
#include <memory>
#include <random>

#include "lbmpc/quadrotor.hpp"

namespace lbmpc {

std::string_view to_string(FlightScenario scenario) {
  switch (scenario) {
    case FlightScenario::Hover: return "hover";
    case FlightScenario::Steps: return "steps";
    case FlightScenario::Compare: return "compare";
    case FlightScenario::Random: return "random";
  }
  return "?";
}
std::optional<FlightScenario> flight_scenario_from_string(std::string_view name) {
  for (FlightScenario s : {FlightScenario::Hover, FlightScenario::Steps, FlightScenario::Compare, FlightScenario::Random})
    if (to_string(s) == name) return s;
  return std::nullopt;
}
std::string_view to_string(EstimatorKind kind) { return kind == EstimatorKind::None ? "none" : "kalman"; }
std::optional<EstimatorKind> estimator_kind_from_string(std::string_view name) {
  if (name == "none") return EstimatorKind::None;
  if (name == "kalman") return EstimatorKind::Kalman;
  return std::nullopt;
}

std::string_view to_string(OracleKind kind) {
  switch (kind) {
    case OracleKind::None: return "none";
    case OracleKind::Constant: return "constant";
    case OracleKind::Rls: return "rls";
    case OracleKind::Ekf: return "ekf";
  }
  return "?";
}
std::optional<OracleKind> oracle_kind_from_string(std::string_view name) {
  for (OracleKind k : {OracleKind::None, OracleKind::Constant, OracleKind::Rls, OracleKind::Ekf})
    if (to_string(k) == name) return k;
  return std::nullopt;
}

Error FlightSettings::validate() const {
  if (N < 1) return Error::settings("N: must be >= 1");
  if (steps < 0) return Error::settings("steps: must be >= 0 (0: the scenario's default)");
  if (solvers.empty()) return Error::settings("solvers: at least one solver is needed");
  if (Error e = rls.validate(); !e.ok()) return e;
  if (Error e = ekf.validate(quadrotor::kStates); !e.ok()) return e;
  if (Error e = plant.validate(); !e.ok()) return e;
  return safety.validate();
}

namespace {

constexpr int kHoldSteps = 200, kSegmentSteps = 80, kCycles = 10;

std::unique_ptr<Oracle> make_oracle(const FlightSettings& settings, const Problem& problem) {
  ParameterStructure structure = quadrotor::learning_structure();
  switch (settings.oracle) {
    case OracleKind::None: return std::make_unique<ConstantOracle>(structure, problem.A, problem.B, problem.s);
    case OracleKind::Constant: {
      const Eigen::VectorXd values = quadrotor::constant_oracle_values();
      for (int i = 0; i < structure.size(); ++i) structure.parameters[static_cast<std::size_t>(i)].prior = values(i);
      return std::make_unique<ConstantOracle>(structure, problem.A, problem.B, problem.s);
    }
    case OracleKind::Rls: return std::make_unique<RlsOracle>(structure, problem.A, problem.B, problem.s, settings.rls);
    case OracleKind::Ekf: return std::make_unique<EkfOracle>(structure, problem.A, problem.B, problem.s, settings.ekf);
  }
  return nullptr;
}

// Hover thrust of the learned model at the last estimate: 0 = (B + M)(9,2) T + (s + t)(9).
double learned_hover_thrust(const Problem& problem, const SimulationLog& log) {
  const ParameterStructure structure = quadrotor::learning_structure();
  StepData step = StepData::zeros(Dimensions::uniform(problem.dims.n, problem.dims.m, 1, 0, 0, 0, 1));
  structure.write(log.parameters.col(log.steps - 1), step);
  return -(problem.s(9) + step.t(9)) / (problem.B(9, 2) + step.M(9, 2));
}

}  // namespace

FlightResult fly(const FlightSettings& settings) {
  throw_if_error(settings.validate());
  const Problem problem = settings.soft ? quadrotor::soft_problem(settings.N) : quadrotor::problem(settings.N);
  const bool hover = settings.scenario == FlightScenario::Hover;
  FlightResult result;
  result.total_steps = settings.steps > 0 ? settings.steps : hover ? 1000 : kHoldSteps + 2 * kSegmentSteps * kCycles;
  const Eigen::VectorXd hold = quadrotor::hover_state(-1.0);
  Eigen::VectorXd left = hold;
  left(4) = -1.0;  // y = -1: 1 m left (north-east-down)
  const bool random = settings.scenario == FlightScenario::Random;
  std::vector<Eigen::VectorXd> random_targets;  // one per segment after the hover
  if (random) {
    std::mt19937 rng(settings.reference_seed);
    for (int k = kHoldSteps; k < result.total_steps; k += kSegmentSteps) random_targets.push_back(quadrotor::random_target(rng));
  }
  const auto target = [&](int k) -> const Eigen::VectorXd& {
    if (hover || k < kHoldSteps) return hold;
    const int segment = (k - kHoldSteps) / kSegmentSteps;
    if (random) return random_targets[static_cast<std::size_t>(segment)];
    return segment % 2 == 0 ? left : hold;
  };
  if (hover) {
    result.segment_starts = {0};
  } else {
    result.segment_starts = {0};
    for (int k = kHoldSteps; k < result.total_steps; k += kSegmentSteps) result.segment_starts.push_back(k);
  }

  StepData initial = StepData::zeros(problem.dims);
  initial.set_constant_reference(hold);
  SimulationSettings sim;
  sim.steps = result.total_steps;
  sim.period = quadrotor::kPeriod;
  sim.learning = settings.oracle == OracleKind::Rls || settings.oracle == OracleKind::Ekf;
  sim.safety = settings.safety;
  sim.references = [&](int k, StepData& step) { step.set_constant_reference(target(k)); };
  const Eigen::VectorXd x0 = quadrotor::hover_state(hover ? -2.0 : -1.0);

  const std::size_t flights = settings.scenario == FlightScenario::Compare ? settings.solvers.size() : 1;
  for (std::size_t f = 0; f < flights; ++f) {
    std::unique_ptr<Oracle> oracle = make_oracle(settings, problem);
    std::unique_ptr<Plant> plant;
    if (settings.nominal_plant)
      plant = std::make_unique<LinearPlant>(LinearPlant::nominal(problem));
    else
      plant = std::make_unique<QuadrotorPlant>(problem, settings.plant);
    std::unique_ptr<KalmanEstimator> estimator;
    sim.estimator = nullptr;
    if (settings.estimator == EstimatorKind::Kalman) {
      KalmanSettings ks;
      ks.measured = {0, 2, 4, 6, 8};
      ks.process_std.resize(10);
      ks.process_std << 1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2;
      ks.measurement_std = settings.nominal_plant ? Eigen::VectorXd::Constant(10, 1e-6)
                                                  : QuadrotorPlant(problem, settings.plant).settings().measurement_noise_std;
      if (!(ks.measurement_std.minCoeff() > 0)) ks.measurement_std = ks.measurement_std.cwiseMax(1e-6);
      estimator = std::make_unique<KalmanEstimator>(problem, *oracle, ks);
      KalmanEstimator* filter = estimator.get();
      sim.estimator = [filter](int, const Eigen::VectorXd& y, const Eigen::VectorXd& u_prev, Eigen::VectorXd& x_hat) {
        filter->update(u_prev, y);
        x_hat = filter->estimate();
      };
    }
    if (settings.on_step) {
      const int offset = static_cast<int>(f) * result.total_steps;
      sim.on_step = [&, offset](int k) { settings.on_step(offset + k); };
    }
    // One flight's steps make a replayable record; compare's later flights would append another
    // trajectory from its start.
    sim.on_step_data = f == 0 ? settings.on_step_data : nullptr;
    result.logs.push_back(simulate(problem, *plant, *oracle, initial, x0, settings.solvers[f], sim));
    result.logs.back().oracle = std::string(to_string(settings.oracle));
  }

  // Figures.
  const int steps = result.total_steps;
  for (const SimulationLog& log : result.logs) {
    FlightMetrics fm;
    const int tail_start = static_cast<int>(0.6 * steps);
    double error = 0;
    for (int k = tail_start; k < steps; ++k) error += std::abs(log.x_true(8, k) - log.reference(8, k));
    fm.steady_state_altitude_error = error / std::max(1, steps - tail_start);
    double cost = 0;
    for (int k = 0; k < steps; ++k) {
      const Eigen::VectorXd e = log.x_true.col(k) - log.reference.col(k);
      cost += e.dot(problem.Qt * e);
    }
    fm.tracking_cost = cost / steps;
    if (!hover) {
      for (std::size_t s = 1; s < result.segment_starts.size(); ++s) {
        const int end = s + 1 < result.segment_starts.size() ? result.segment_starts[s + 1] - 1 : steps - 1;
        const auto error = [&](int k) {
          if (!random) return std::abs(log.x_true(4, k) - log.reference(4, k));
          const Eigen::Vector3d d(log.x_true(0, k) - log.reference(0, k), log.x_true(4, k) - log.reference(4, k),
                                  log.x_true(8, k) - log.reference(8, k));
          return d.norm();
        };
        double closest = error(end);
        for (int k = result.segment_starts[s]; k <= end; ++k) {
          closest = std::min(closest, error(k));
          fm.max_altitude_deviation = std::max(fm.max_altitude_deviation, std::abs(log.x_true(8, k) - log.reference(8, k)));
        }
        fm.segment_end_error.push_back(error(end));
        fm.segment_min_error.push_back(closest);
        if (closest <= 0.05) ++fm.segments_reached;
      }
    }
    const SimulationLog& base = result.logs.front();
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector3d d(log.x_true(0, k) - base.x_true(0, k), log.x_true(4, k) - base.x_true(4, k),
                              log.x_true(8, k) - base.x_true(8, k));
      fm.max_position_difference = std::max(fm.max_position_difference, d.norm());
    }
    // True thrust effectiveness at the final reference height: B92_true = -dT eta ge(h) / mass.
    const double h = -log.reference(8, steps - 1);
    double gain = 1.0, eta = 0.91, mass = 1.3;
    if (!settings.nominal_plant) {
      QuadrotorPlant plant(problem, settings.plant);
      gain = plant.ground_effect_gain(h);
      eta = settings.plant.thrust_efficiency;
      mass = settings.plant.mass;
    }
    const double b92_true = settings.nominal_plant ? problem.B(9, 2) : -quadrotor::kPeriod * eta * gain / mass;
    fm.true_thrust_correction = b92_true - problem.B(9, 2);
    fm.true_hover_thrust = settings.nominal_plant ? -problem.s(9) / problem.B(9, 2)
                                                  : settings.plant.mass * settings.plant.gravity / (eta * gain);
    fm.learned_hover_thrust = learned_hover_thrust(problem, log);
    result.metrics.push_back(std::move(fm));
  }
  return result;
}

}  // namespace lbmpc
