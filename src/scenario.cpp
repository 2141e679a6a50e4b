#include "lbmpc/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <string>

#include "detail/row_check.hpp"
#include "lbmpc/quadrotor.hpp"
#include "lbmpc/solver.hpp"

namespace lbmpc {

std::string_view to_string(Scenario scenario) {
  switch (scenario) {
    case Scenario::Hover: return "hover";
    case Scenario::Steps: return "steps";
    case Scenario::Disturbed: return "disturbed";
  }
  return "?";
}
std::optional<Scenario> scenario_from_string(std::string_view name) {
  if (name == "hover") return Scenario::Hover;
  if (name == "steps") return Scenario::Steps;
  if (name == "disturbed") return Scenario::Disturbed;
  return std::nullopt;
}
std::string_view to_string(OracleMode mode) {
  return mode == OracleMode::Constant ? "constant" : "varying";
}
std::optional<OracleMode> oracle_mode_from_string(std::string_view name) {
  if (name == "constant") return OracleMode::Constant;
  if (name == "varying") return OracleMode::Varying;
  return std::nullopt;
}

TimingStats timing_stats(const std::vector<double>& values) {
  TimingStats t;
  if (values.empty()) return t;
  std::vector<double> v(values);
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  t.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  t.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(n);
  // nearest-rank percentile
  const std::size_t rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n)));
  t.p99 = v[std::max<std::size_t>(rank, 1) - 1];
  t.max = v.back();
  return t;
}

ScenarioResult run_scenario(const ScenarioSettings& settings) {
  return run_scenario_with(settings, {settings.solver}).front();
}

namespace {

// What every solver of a loop or a replay carries from step to step: its controller (which keeps
// the warm start) and the result it fills.
struct SolverRuns {
  std::vector<SafeController> controllers;
  std::vector<ScenarioResult> results;
};

SolverRuns start_runs(const Problem& problem, const std::vector<SolverOptions>& solvers,
                      const SafeControllerSettings& safety, int steps) {
  if (steps < 1) throw InputError("steps: must be >= 1");
  if (solvers.empty()) throw InputError("solvers: at least one solver is needed");
  SolverRuns runs{std::vector<SafeController>(solvers.size()), std::vector<ScenarioResult>(solvers.size())};
  for (std::size_t s = 0; s < solvers.size(); ++s) {
    throw_if_error(runs.controllers[s].setup(problem, solvers[s], safety));
    ScenarioResult& r = runs.results[s];
    r.solver = solvers[s].kind;
    r.N = problem.dims.N;
    r.steps = steps;
    for (auto* v : {&r.u0, &r.applied, &r.x}) v->reserve(steps);
    r.solve_us.reserve(steps);
    r.iterations.reserve(steps);
    r.status.reserve(steps);
    r.source.reserve(steps);
    r.slack.reserve(steps);
  }
  return runs;
}

// How far x violates the state rows of stage 0 beyond 1e-9 (1 + |fx|): the largest F_i x - f_i of
// such a row, or 0 when every row holds.
double state_excess(const Problem& problem, const Eigen::VectorXd& x) {
  const Eigen::MatrixXd& Fx = problem.stages[0].Fx;
  const Eigen::VectorXd& fx = problem.stages[0].fx;
  double worst = 0;
  for (Eigen::Index i = 0; i < Fx.rows(); ++i) {
    const double excess = Fx.row(i).dot(x) - fx(i);
    if (!(excess <= 1e-9 * (1.0 + std::abs(fx(i))))) worst = std::isnan(excess) ? std::numeric_limits<double>::infinity() : std::max(worst, excess);
  }
  return worst;
}

// One step: every controller solves `step` and its result records what happened. The closed loops
// and replay_steps share this, so a replay fills exactly what the flight did.
void solve_with_all(const Problem& problem, const StepData& step, SolverRuns& runs) {
  const Eigen::MatrixXd& Fu = problem.stages[0].Fu;
  const Eigen::VectorXd& fu = problem.stages[0].fu;
  std::vector<ScenarioResult>& results = runs.results;
  for (std::size_t s = 0; s < runs.controllers.size(); ++s) {
    SafeController& controller = runs.controllers[s];
    throw_if_error(controller.update(step));
    const ControlSource source = controller.compute();
    const SolveInfo& info = controller.solver().info();
    ScenarioResult& r = results[s];
    r.solve_us.push_back(info.solve_time_us);
    r.iterations.push_back(info.iterations);
    r.mean_polish_attempts += info.polish_attempts;  // a sum until finish_runs
    r.status.push_back(info.status);
    r.source.push_back(source);
    if (info.status != SolveStatus::Solved) ++r.failures;
    if (controller.fell_back()) ++r.fallbacks;
    if (source == ControlSource::Softened) ++r.softened_steps;
    const double slack = info.status == SolveStatus::Solved ? info.max_slack : 0.0;
    r.slack.push_back(slack);
    r.max_slack = std::max(r.max_slack, slack);
    const double excess = state_excess(problem, step.x_hat);
    if (excess > 0) {
      ++r.state_violations;
      r.max_state_violation = std::max(r.max_state_violation, excess);
    }
    const Eigen::VectorXd error = step.x_hat - step.xstar.col(0);
    r.tracking_cost += error.dot(problem.Qt * error);  // a sum until finish_runs
    if (controller.projected()) ++r.projections;
    const Eigen::VectorXd& u = controller.input();
    if (!detail::rows_hold(Fu, fu, u, 1e-9)) ++r.input_violations;
    r.x.push_back(step.x_hat);
    r.u0.push_back(controller.solver().solution().u.col(0));
    r.applied.push_back(u);
    if (const auto* automatic = dynamic_cast<const AutoSolver*>(&controller.solver())) {
      const AutoPath path = automatic->last_path();
      r.paths.push_back(path);
      r.unconstrained_steps += path == AutoPath::Unconstrained;
      r.riccati_active_set_steps += path == AutoPath::RiccatiActiveSet;
      r.handed_over_steps += is_hand_over(path);
    }
    if (s > 0 && info.status == SolveStatus::Solved && results[0].status.back() == SolveStatus::Solved)
      r.max_u0_difference =
          std::max(r.max_u0_difference, (r.u0.back() - results[0].u0.back()).cwiseAbs().maxCoeff());
  }
}

// The statistics of every result once all steps are in; final_z is x_final(8).
void finish_runs(std::vector<ScenarioResult>& results, const Eigen::VectorXd& x_final) {
  for (ScenarioResult& r : results) {
    const TimingStats t = timing_stats(r.solve_us);
    r.median_us = t.median;
    r.mean_us = t.mean;
    r.p99_us = t.p99;
    r.max_us = t.max;
    r.mean_iterations =
        std::accumulate(r.iterations.begin(), r.iterations.end(), 0.0) / static_cast<double>(r.steps);
    r.max_iterations = *std::max_element(r.iterations.begin(), r.iterations.end());
    r.mean_polish_attempts /= static_cast<double>(r.steps);
    r.tracking_cost /= static_cast<double>(r.steps);
    r.final_z = x_final.size() > 8 ? x_final(8) : 0.0;
  }
}

// The loop shared by the scenarios and `tune`: before step k, `prepare(k, step)` sets the oracle
// and references; after it, the plant moves with the first solver's u0 plus `disturb(x)`.
using StepDataHook = std::function<void(int, const StepData&)>;

template <class Prepare, class Disturb>
std::vector<ScenarioResult> run_loop(const Problem& problem, StepData step, Eigen::VectorXd x, int steps,
                                     const std::vector<SolverOptions>& solvers, const SafeControllerSettings& safety,
                                     Prepare&& prepare, Disturb&& disturb, const std::function<void(int)>& on_step,
                                     const StepDataHook& on_step_data = {}) {
  SolverRuns runs = start_runs(problem, solvers, safety, steps);
  Eigen::VectorXd next(x.size());
  for (int k = 0; k < steps; ++k) {
    prepare(k, step);
    step.x_hat = x;
    if (on_step_data) on_step_data(k, step);
    solve_with_all(problem, step, runs);
    next.noalias() = problem.A * x;
    next.noalias() += problem.B * runs.controllers[0].input();
    next += problem.s;
    disturb(k, next);
    x.swap(next);
    if (on_step) on_step(k + 1);
  }
  finish_runs(runs.results, x);
  return std::move(runs.results);
}

// The model-mismatch box W of quadrotor.md, per state.
constexpr double kMismatchBox[quadrotor::kStates] = {0.01, 0.1, 0.01, 0.1, 0.01, 0.1, 0.01, 0.1, 0.01, 0.1};

void check_disturbance(double fraction, int hold_steps) {
  if (!(std::isfinite(fraction) && fraction >= 0 && fraction <= 1))
    throw InputError("disturbance_fraction: must be in [0, 1]");
  if (hold_steps < 1) throw InputError("hold_steps: must be >= 1");
}

}  // namespace

std::vector<ScenarioResult> run_scenario_with(const ScenarioSettings& settings,
                                              const std::vector<SolverOptions>& solvers) {
  Problem problem = settings.problem ? *settings.problem : quadrotor::problem(settings.N);
  if (settings.soft && !problem.has_soft_rows()) problem = problem.softened(quadrotor::kSoftL1, quadrotor::kSoftL2);
  if (problem.dims.n != quadrotor::kStates || problem.dims.m != quadrotor::kInputs)
    throw InputError("problem: the scenarios fly the quadrotor and need n = 10, m = 3 (got n = " +
                     std::to_string(problem.dims.n) + ", m = " + std::to_string(problem.dims.m) +
                     "); another system flies from a system file: --system FILE (docs/systems.md)");
  StepData step = StepData::zeros(problem.dims);
  quadrotor::set_constant_oracle(step);
  const bool steps_scenario = settings.scenario == Scenario::Steps;
  const Eigen::VectorXd hold = quadrotor::hover_state(-1.0);
  if (settings.scenario == Scenario::Disturbed) {
    check_disturbance(settings.disturbance_fraction, settings.hold_steps);
    // one generator for targets and noise, drawn in a fixed order: deterministic from the seed
    std::mt19937 rng(settings.seed);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    Eigen::VectorXd target = hold;
    const auto prepare = [&](int k, StepData& data) {
      quadrotor::set_constant_oracle(data, 1.0 + 0.2 * std::sin(2.0 * std::numbers::pi * k / 100.0));
      if (k % settings.hold_steps == 0) target = quadrotor::random_target(rng);
      data.set_constant_reference(target);
    };
    const auto disturb = [&](int, Eigen::VectorXd& x) {
      for (Eigen::Index i = 0; i < x.size(); ++i) x(i) += settings.disturbance_fraction * kMismatchBox[i] * unit(rng);
    };
    return run_loop(problem, step, hold, settings.steps, solvers, settings.safety, prepare, disturb,
                    settings.on_step, settings.on_step_data);
  }
  Eigen::VectorXd left = hold;
  left(4) = -1.0;  // y = -1: 1 m left in north-east-down axes
  const auto prepare = [&](int k, StepData& data) {
    if (settings.oracle == OracleMode::Varying)
      quadrotor::set_constant_oracle(data, 1.0 + 0.2 * std::sin(2.0 * std::numbers::pi * k / 100.0));
    const bool go_left = steps_scenario && (k / 80) % 2 == 0;
    data.set_constant_reference(go_left ? left : hold);
  };
  return run_loop(problem, step, quadrotor::hover_state(steps_scenario ? -1.0 : -2.0), settings.steps, solvers,
                  settings.safety, prepare, [](int, Eigen::VectorXd&) {}, settings.on_step, settings.on_step_data);
}

std::vector<ScenarioResult> run_closed_loop(const Problem& problem, const StepData& step,
                                            const ClosedLoopSettings& settings,
                                            const std::vector<SolverOptions>& solvers) {
  throw_if_error(problem.validate());
  throw_if_error(step.validate(problem.dims));
  if (!(std::isfinite(settings.disturbance) && settings.disturbance >= 0))
    throw InputError("disturbance: must be finite and >= 0");
  std::mt19937 rng(settings.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto disturb = [&](int, Eigen::VectorXd& x) {
    if (settings.disturbance > 0)
      for (Eigen::Index i = 0; i < x.size(); ++i) x(i) += settings.disturbance * normal(rng);
  };
  return run_loop(problem, step, step.x_hat, settings.steps, solvers, settings.safety, [](int, StepData&) {},
                  disturb, settings.on_step);
}

ScenarioResult run_soak(const SoakSettings& settings) {
  check_disturbance(settings.disturbance_fraction, settings.hold_steps);
  const Problem problem = settings.soft ? quadrotor::soft_problem(settings.N) : quadrotor::problem(settings.N);
  StepData step = StepData::zeros(problem.dims);
  std::mt19937 rng(settings.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd target = quadrotor::hover_state(-1.0);
  const auto prepare = [&](int k, StepData& data) {
    quadrotor::set_constant_oracle(data, 1.0 + 0.2 * std::sin(2.0 * std::numbers::pi * k / 100.0));
    if (k % settings.hold_steps == 0 && k > 0) target = quadrotor::random_target(rng);
    data.set_constant_reference(target);
  };
  const auto disturb = [&](int, Eigen::VectorXd& x) {
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) += settings.disturbance_fraction * kMismatchBox[i] * unit(rng);
  };
  return run_loop(problem, step, quadrotor::hover_state(-1.0), settings.steps, {settings.solver}, settings.safety,
                  prepare, disturb, settings.on_step, settings.on_step_data)
      .front();
}

std::vector<ScenarioResult> replay_steps(const Problem& problem, const std::vector<StepData>& steps,
                                         const std::vector<SolverOptions>& solvers,
                                         const SafeControllerSettings& safety,
                                         const std::function<void(int)>& on_step) {
  if (steps.empty()) throw InputError("steps: no recorded steps to replay");
  if (steps.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InputError("steps: more than " + std::to_string(std::numeric_limits<int>::max()) + " steps");
  throw_if_error(problem.validate());
  // Every step is checked before the first solve: a bad record far down a long file should not
  // cost the whole replay first.
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const std::string where = "steps[" + std::to_string(k) + "]";
    if (steps[k].xstar.cols() != problem.dims.N)
      throw InputError(where + ".xstar: " + std::to_string(steps[k].xstar.cols()) +
                       " stages (recorded horizon), the problem has N = " + std::to_string(problem.dims.N));
    if (const Error e = steps[k].validate(problem.dims); !e.ok())  // "step.x_hat: ..." -> "steps[3].x_hat: ..."
      throw InputError(e.message.rfind("step.", 0) == 0 ? where + e.message.substr(4) : where + ": " + e.message);
  }
  // A throwaway copy of every solver solves the first step once, untimed: the first solve of a
  // process pays for the first touch of the solver's code (page faults, cold caches; 60-170 us on
  // the quadrotor at N = 5), which no later step, and no controller that has solved before, pays.
  {
    SolverRuns warm_up = start_runs(problem, solvers, safety, 1);
    solve_with_all(problem, steps.front(), warm_up);
  }
  SolverRuns runs = start_runs(problem, solvers, safety, static_cast<int>(steps.size()));
  for (std::size_t k = 0; k < steps.size(); ++k) {
    solve_with_all(problem, steps[k], runs);
    if (on_step) on_step(static_cast<int>(k) + 1);
  }
  finish_runs(runs.results, steps.back().x_hat);
  return std::move(runs.results);
}

}  // namespace lbmpc
