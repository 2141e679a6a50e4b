// A system's closed loop (system.hpp): its problem, plant, oracle and references, flown by
// simulate(). For the built-in quadrotor it builds exactly what `fly` builds, so the logs are the same.
#include "lbmpc/sim/system.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "detail/checks.hpp"
#include "detail/log_json.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/scenario.hpp"
#include "lbmpc/sim/system_plant.hpp"

namespace lbmpc {

bool DisturbanceEvent::active(int k) const {
  if (k < start) return false;
  if (every > 0) return (k - start) % every < end - start;
  return end < 0 || k < end;
}

Error SystemSpec::validate() const {
  const int n = num_states(), m = num_inputs();
  if (n < 1 || m < 1) return Error::dimensions("plant: the model needs n >= 1 and m >= 1");
  if (!state_names.empty() && static_cast<int>(state_names.size()) != n)
    return Error::dimensions("names.states: expected " + std::to_string(n) + " names");
  if (!input_names.empty() && static_cast<int>(input_names.size()) != m)
    return Error::dimensions("names.inputs: expected " + std::to_string(m) + " names");
  if (N < 0) return Error::settings("N: must be >= 1 (0: the design's)");
  if (!(std::isfinite(period) && period > 0)) return Error::settings("period: must be > 0");
  if (steps < 1) return Error::settings("steps: must be >= 1");
  if (Error e = detail::check_matrix("plant.A", plant_dA, n, n); !e.ok()) return e;
  if (Error e = detail::check_matrix("plant.B", plant_dB, n, m); !e.ok()) return e;
  if (Error e = detail::check_vector("plant.s", plant_ds, n); !e.ok()) return e;
  for (const auto& [name, value] : {std::pair{"plant.mismatch_scale", mismatch_scale}, std::pair{"plant.noise_scale", noise_scale},
                                    std::pair{"plant.measurement_noise_scale", measurement_noise_scale},
                                    std::pair{"plant.schedule_scale", schedule_scale}})
    if (!(std::isfinite(value) && value >= 0)) return Error::settings(std::string(name) + ": must be >= 0");
  if (plant_kind == SystemPlantKind::Quadrotor) {
    if (n != quadrotor::kStates || m != quadrotor::kInputs)
      return Error::dimensions("plant.kind: \"quadrotor\" needs n = 10, m = 3");
    if (Error e = quadrotor.validate(); !e.ok()) return Error::settings("plant." + e.message);
  }
  if (measurement_noise.kind == NoiseKind::Uniform) return Error::settings("plant.measurement_noise.kind: none or gaussian");
  for (std::size_t i = 0; i < disturbances.size(); ++i) {
    const DisturbanceEvent& e = disturbances[i];
    const std::string at = "plant.schedule[" + std::to_string(i) + "]";
    if (e.start < 0) return Error::settings(at + ".start: must be >= 0");
    if (e.end >= 0 && e.end <= e.start) return Error::settings(at + ".end: must be after start");
    if (e.every < 0 || (e.every > 0 && (e.end < 0 || e.end - e.start > e.every)))
      return Error::settings(at + ".end: a repeating disturbance needs end - start <= every");
    if (Error err = detail::check_vector(at + ".offset", e.offset, n); !err.ok()) return err;
  }
  if (structure.n != n || structure.m != m) return Error::dimensions("learning.parameters: the structure is for another size");
  if (Error e = structure.validate(); !e.ok()) return Error{e.code, "learning." + e.message};
  if (Error e = rls.validate(); !e.ok()) return Error::settings("learning.rls." + e.message);
  if (Error e = ekf.validate(n); !e.ok()) return Error::settings("learning.ekf." + e.message);
  const ReferenceSpec& r = references;
  switch (r.kind) {
    case ReferenceKind::Constant:
      if (Error e = detail::check_vector("references.target", r.target, n); !e.ok()) return e;
      break;
    case ReferenceKind::Schedule:
      if (r.starts.empty() || r.starts.size() != r.targets.size() || r.starts.front() != 0)
        return Error::settings("references.targets: one target per start, the first at step 0");
      for (std::size_t i = 0; i < r.targets.size(); ++i) {
        if (i > 0 && r.starts[i] <= r.starts[i - 1])
          return Error::settings("references.targets[" + std::to_string(i) + "].start: must increase");
        if (Error e = detail::check_vector("references.targets[" + std::to_string(i) + "].target", r.targets[i], n); !e.ok())
          return e;
      }
      break;
    case ReferenceKind::Random:
      if (Error e = detail::check_vector("references.lower", r.lower, n); !e.ok()) return e;
      if (Error e = detail::check_vector("references.upper", r.upper, n); !e.ok()) return e;
      if (!(r.lower.array() <= r.upper.array()).all()) return Error::value("references.lower: above upper");
      if (r.every < 1) return Error::settings("references.every: must be >= 1");
      break;
  }
  if (Error e = detail::check_vector("initial_state", x0, n); !e.ok()) return e;
  if (estimator == EstimatorKind::Kalman) {
    if (Error e = kalman.validate(n); !e.ok()) return Error::settings("estimator." + e.message);
    if (initial_estimate.size() > 0)
      if (Error e = detail::check_vector("estimator.initial_estimate", initial_estimate, n); !e.ok()) return e;
  }
  return safety.validate();
}

NominalModel system_model(const SystemSpec& system) {
  if (system.design) return {system.design->A, system.design->B, system.design->s};
  if (system.problem) return {system.problem->A, system.problem->B, system.problem->s};
  const Problem q = quadrotor::problem(1);
  return {q.A, q.B, q.s};
}

namespace {

bool has_soft_rows(const Problem& p) {
  if (!p.terminal.soft.empty()) return true;
  return std::any_of(p.stages.begin(), p.stages.end(), [](const StageConstraints& s) { return !s.soft_x.empty(); });
}

// The targets of a random reference, one per segment of `every` steps, drawn as the quadrotor's
// random flights draw theirs: one generator, in segment order.
std::vector<Eigen::VectorXd> random_targets(const ReferenceSpec& r, int segments) {
  std::mt19937 rng(r.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::VectorXd> targets;
  for (int s = 0; s < segments; ++s) {
    Eigen::VectorXd x(r.lower.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = r.lower(i) + (r.upper(i) - r.lower(i)) * unit(rng);
    targets.push_back(std::move(x));
  }
  return targets;
}

const Eigen::VectorXd& scheduled_target(const ReferenceSpec& r, int k) {
  const auto it = std::upper_bound(r.starts.begin(), r.starts.end(), k);
  return r.targets[static_cast<std::size_t>(it - r.starts.begin() - 1)];
}

}  // namespace

Problem system_problem(const SystemSpec& system, design::DesignReport* report) {
  if (system.design) {
    design::DesignSpec spec = *system.design;
    if (system.soft && !spec.soft) spec.soft = design::SoftDesign{};
    try {
      return design::design_problem(spec, system.N, report);
    } catch (const InputError& e) {
      throw InputError(std::string("design: ") + e.what());
    }
  }
  if (system.problem) {
    Problem p = system.N > 0 ? system.problem->with_horizon(system.N) : *system.problem;
    if (system.soft && !has_soft_rows(p))
      throw InputError("soft: the problem file has no soft rows (a \"design\" designs them; or soften the file, "
                       "docs/soft-constraints.md)");
    return p;
  }
  const int N = system.N > 0 ? system.N : 5;
  return system.soft ? quadrotor::soft_problem(N) : quadrotor::problem(N);
}

void use_nominal_plant(SystemSpec& system) {
  system.plant_kind = SystemPlantKind::Linear;
  system.mismatch_scale = 0;
  system.disturbances.clear();
  system.process_noise = NoiseSpec{};
  system.measurement_noise = NoiseSpec{};
}

std::unique_ptr<Oracle> make_system_oracle(const SystemSpec& system, const Problem& problem) {
  ParameterStructure structure = system.structure;
  switch (system.oracle) {
    case OracleKind::None:  // the nominal model: every entry at 0 (or the nearest bound)
      for (LearnedParameter& p : structure.parameters) p.prior = std::clamp(0.0, p.lower, p.upper);
      return std::make_unique<ConstantOracle>(structure, problem.A, problem.B, problem.s);
    case OracleKind::Constant: return std::make_unique<ConstantOracle>(structure, problem.A, problem.B, problem.s);
    case OracleKind::Rls: return std::make_unique<RlsOracle>(structure, problem.A, problem.B, problem.s, system.rls);
    case OracleKind::Ekf: return std::make_unique<EkfOracle>(structure, problem.A, problem.B, problem.s, system.ekf);
  }
  return nullptr;
}

std::unique_ptr<Plant> make_system_plant(const SystemSpec& system, const Problem& problem) {
  if (system.plant_kind == SystemPlantKind::Quadrotor) {
    QuadrotorPlantSettings q = system.quadrotor;
    q.seed = system.seed;
    if (system.noise_scale != 1.0)
      q.process_noise_std = system.noise_scale * (q.process_noise_std.size() ? q.process_noise_std
                                                                              : QuadrotorPlantSettings::default_process_noise_std());
    if (system.measurement_noise_scale != 1.0)
      q.measurement_noise_std =
          system.measurement_noise_scale *
          (q.measurement_noise_std.size() ? q.measurement_noise_std : QuadrotorPlantSettings::default_measurement_noise_std());
    return std::make_unique<QuadrotorPlant>(problem, q);
  }
  NoiseSpec process = system.process_noise, measurement = system.measurement_noise;
  process.std *= system.noise_scale;
  process.lower *= system.noise_scale;
  process.upper *= system.noise_scale;
  measurement.std *= system.measurement_noise_scale;
  const double scale = system.mismatch_scale;
  std::vector<DisturbanceEvent> schedule = system.disturbances;
  for (DisturbanceEvent& event : schedule) event.offset *= system.schedule_scale;
  return std::make_unique<SystemPlant>(problem.A + scale * system.plant_dA, problem.B + scale * system.plant_dB,
                                       problem.s + scale * system.plant_ds, process, measurement, std::move(schedule),
                                       system.seed);
}

Eigen::VectorXd system_reference(const SystemSpec& system, int k) {
  const ReferenceSpec& r = system.references;
  switch (r.kind) {
    case ReferenceKind::Constant: return r.target;
    case ReferenceKind::Schedule: return scheduled_target(r, k);
    case ReferenceKind::Random: return random_targets(r, k / r.every + 1).back();
  }
  return r.target;
}

SystemFlight fly_system(const SystemSpec& system, const SystemFlightSettings& settings) {
  throw_if_error(system.validate());
  const Problem owned = settings.problem != nullptr ? Problem{} : system_problem(system);
  const Problem& problem = settings.problem != nullptr ? *settings.problem : owned;
  if (problem.dims.n != system.num_states() || problem.dims.m != system.num_inputs())
    throw InputError("problem: n = " + std::to_string(problem.dims.n) + ", m = " + std::to_string(problem.dims.m) +
                     ", the system has n = " + std::to_string(system.num_states()) + ", m = " +
                     std::to_string(system.num_inputs()));
  std::unique_ptr<Oracle> own_oracle = settings.oracle != nullptr ? nullptr : make_system_oracle(system, problem);
  Oracle& oracle = settings.oracle != nullptr ? *settings.oracle : *own_oracle;
  std::unique_ptr<Plant> own_plant = settings.plant != nullptr ? nullptr : make_system_plant(system, problem);
  Plant& plant = settings.plant != nullptr ? *settings.plant : *own_plant;

  const ReferenceSpec& refs = system.references;
  std::vector<Eigen::VectorXd> drawn;
  if (refs.kind == ReferenceKind::Random) drawn = random_targets(refs, (system.steps - 1) / refs.every + 1);
  const auto target = [&](int k) -> const Eigen::VectorXd& {
    switch (refs.kind) {
      case ReferenceKind::Constant: return refs.target;
      case ReferenceKind::Schedule: return scheduled_target(refs, k);
      case ReferenceKind::Random: break;
    }
    return drawn[static_cast<std::size_t>(k / refs.every)];
  };

  StepData initial = StepData::zeros(problem.dims);
  initial.set_constant_reference(target(0));
  SimulationSettings sim;
  sim.steps = system.steps;
  sim.period = system.period;
  // the library's constant oracles never learn; a user's oracle learns unless the file says no
  sim.learning = system.learning && (settings.oracle != nullptr || system.oracle == OracleKind::Rls ||
                                     system.oracle == OracleKind::Ekf);
  sim.safety = system.safety;
  sim.references = [&](int k, StepData& step) { step.set_constant_reference(target(k)); };
  sim.on_step = settings.on_step;
  sim.on_step_data = settings.on_step_data;

  std::unique_ptr<KalmanEstimator> filter;
  if (system.estimator == EstimatorKind::Kalman) {
    filter = std::make_unique<KalmanEstimator>(problem, oracle, system.kalman);
    if (system.initial_estimate.size() > 0) filter->reset(system.initial_estimate);
    KalmanEstimator* f = filter.get();
    sim.estimator = [f](int, const Eigen::VectorXd& y, const Eigen::VectorXd& u_prev, Eigen::VectorXd& x_hat) {
      f->update(u_prev, y);
      x_hat = f->estimate();
    };
  }

  SystemFlight flight;
  flight.log = simulate(problem, plant, oracle, initial, system.x0, settings.solver, sim);
  if (settings.oracle == nullptr) flight.log.oracle = std::string(to_string(system.oracle));

  SystemMetrics& metrics = flight.metrics;
  const SimulationLog& log = flight.log;
  std::vector<double> cost(static_cast<std::size_t>(log.steps));
  for (int k = 0; k < log.steps; ++k) {
    const Eigen::VectorXd e = log.x_true.col(k) - log.reference.col(k);
    cost[static_cast<std::size_t>(k)] = e.dot(problem.Qt * e);
  }
  double total = 0, settled = 0;
  int settled_steps = 0;
  for (int begin = 0; begin < log.steps;) {
    int end = begin + 1;
    while (end < log.steps && log.reference.col(end) == log.reference.col(begin)) ++end;
    for (int k = begin; k < end; ++k) {
      total += cost[static_cast<std::size_t>(k)];
      if (2 * (k - begin) >= end - begin) settled += cost[static_cast<std::size_t>(k)], ++settled_steps;
    }
    begin = end;
  }
  metrics.tracking_cost = total / log.steps;
  metrics.settled_tracking_cost = settled / std::max(1, settled_steps);
  for (int k = 0; k < log.steps && system.schedule_scale != 0; ++k)
    metrics.disturbed_steps += std::any_of(system.disturbances.begin(), system.disturbances.end(),
                                           [k](const DisturbanceEvent& e) { return e.active(k); });
  if (system.plant_kind == SystemPlantKind::Linear && settings.plant == nullptr) {
    const ParameterStructure& s = oracle.structure();
    metrics.true_parameters.resize(s.size());
    for (int i = 0; i < s.size(); ++i) {
      const LearnedParameter& p = s.parameters[static_cast<std::size_t>(i)];
      const double delta = p.kind == ParameterKind::A   ? system.plant_dA(p.row, p.col)
                           : p.kind == ParameterKind::B ? system.plant_dB(p.row, p.col)
                                                        : system.plant_ds(p.row);
      metrics.true_parameters(i) = system.mismatch_scale * delta;
      metrics.final_parameter_error =
          std::max(metrics.final_parameter_error, std::abs(log.parameters(i, log.steps - 1) - metrics.true_parameters(i)));
    }
  }
  return flight;
}

ScenarioResult scenario_result(const SystemFlight& flight) {
  const SimulationLog& log = flight.log;
  ScenarioResult r;
  r.solver = log.solver;
  r.N = log.N;
  r.steps = log.steps;
  r.median_us = log.timing.median;
  r.mean_us = log.timing.mean;
  r.p99_us = log.timing.p99;
  r.max_us = log.timing.max;
  r.solve_us = log.solve_us;
  r.iterations = log.iterations;
  r.status = log.status;
  r.source = log.source;
  double iterations = 0;
  for (int it : log.iterations) {
    iterations += it;
    r.max_iterations = std::max(r.max_iterations, it);
  }
  r.mean_iterations = log.steps > 0 ? iterations / log.steps : 0;
  r.failures = log.failures;
  r.fallbacks = log.fallbacks;
  r.softened_steps = log.softened_steps;
  r.max_slack = log.max_slack;
  r.state_violations = log.state_violations;
  r.max_state_violation = log.max_state_violation;
  r.tracking_cost = flight.metrics.tracking_cost;
  r.input_violations = log.input_violations;
  r.unconstrained_steps = log.unconstrained_steps;
  r.riccati_active_set_steps = log.riccati_active_set_steps;
  r.handed_over_steps = log.handed_over_steps;
  for (int k = 0; k < log.steps; ++k) {
    r.x.push_back(log.x_true.col(k));
    r.applied.push_back(log.u.col(k));
  }
  return r;
}

SystemBench bench_system(const SystemSpec& system, const Problem& problem, const std::vector<SolverOptions>& solvers,
                         const std::function<void(int)>& on_step) {
  if (solvers.empty()) throw InputError("solvers: at least one solver is needed");
  std::vector<StepData> steps;
  steps.reserve(static_cast<std::size_t>(system.steps));
  SystemFlightSettings settings;
  settings.solver = solvers.front();
  settings.problem = &problem;
  settings.on_step_data = [&steps](int, const StepData& step) { steps.push_back(step); };
  SystemBench bench;
  bench.flight = fly_system(system, settings);
  bench.results = replay_steps(problem, steps, solvers, system.safety, on_step);
  return bench;
}

std::string system_figures_to_json(const SystemSpec& system, const SystemFlight& flight, double deadline_us) {
  const SimulationLog& log = flight.log;
  const SystemMetrics& m = flight.metrics;
  nlohmann::ordered_json j;
  j["system"] = system.name;
  j["solver"] = std::string(to_string(log.solver));
  j["oracle"] = log.oracle;
  j["learning"] = system.learning && log.oracle != "none" && log.oracle != "constant";
  j["estimator"] = std::string(to_string(system.estimator));
  j["N"] = log.N;
  j["steps"] = log.steps;
  j["period_s"] = log.period;
  detail::log_figures_to_json(log, deadline_us, j);
  j["tracking_cost"] = m.tracking_cost;
  j["settled_tracking_cost"] = m.settled_tracking_cost;
  j["disturbed_steps"] = m.disturbed_steps;
  j["parameter_names"] = log.parameter_names;
  const auto list = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  j["parameter_lower"] = list(log.parameter_lower);
  j["parameter_upper"] = list(log.parameter_upper);
  j["final_parameters"] = list(log.parameters.col(log.steps - 1));
  if (m.true_parameters.size() > 0 || log.parameters.rows() == 0) {
    j["true_parameters"] = list(m.true_parameters);
    j["final_parameter_error"] = m.final_parameter_error;
  }
  return j.dump();
}

}  // namespace lbmpc
