#include "lbmpc/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

#include "detail/checks.hpp"
#include "lbmpc/auto_solver.hpp"
#include "detail/row_check.hpp"

namespace lbmpc {

Error SimulationSettings::validate() const {
  if (steps < 1) return Error::settings("steps: must be >= 1");
  if (!(std::isfinite(period) && period > 0)) return Error::settings("period: must be > 0");
  if (!(std::isfinite(violation_tolerance) && violation_tolerance >= 0))
    return Error::settings("violation_tolerance: must be >= 0");
  return safety.validate();
}

namespace {

// The solved plan against every row of the problem (nominal predictions, inputs, terminal set).
bool plan_feasible(const Problem& problem, const Solution& plan, double tolerance) {
  // a soft row may be violated (by its slack): only the hard ones are checked
  const auto soft = [](const SoftRows& rows, Eigen::Index r) {
    return std::binary_search(rows.rows.begin(), rows.rows.end(), static_cast<int>(r));
  };
  for (int i = 0; i < problem.dims.N; ++i) {
    const StageConstraints& st = problem.stages[static_cast<std::size_t>(i)];
    if (st.soft_x.empty()) {
      if (!detail::rows_hold(st.Fx, st.fx, plan.xb.col(i), tolerance)) return false;
    } else {
      for (Eigen::Index r = 0; r < st.Fx.rows(); ++r)
        if (!soft(st.soft_x, r) && !detail::row_holds(st.Fx.row(r).dot(plan.xb.col(i)), st.fx(r), tolerance))
          return false;
    }
    if (!detail::rows_hold(st.Fu, st.fu, plan.u.col(i), tolerance)) return false;
  }
  const TerminalSet& ts = problem.terminal;
  const Eigen::VectorXd lhs = ts.F_xTheta * plan.xb.col(problem.dims.j - 1) + ts.F_theta * plan.theta;
  for (Eigen::Index i = 0; i < lhs.size(); ++i)
    if (!soft(ts.soft, i) && !detail::row_holds(lhs(i), ts.f_xTheta(i), tolerance)) return false;
  return true;
}

// The largest violation of the rows F x <= f beyond tol (1 + |f|), 0 when all hold.
double largest_excess(const Eigen::MatrixXd& F, const Eigen::VectorXd& f, const Eigen::VectorXd& x, double tol) {
  double worst = 0;
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    const double excess = F.row(i).dot(x) - f(i);
    if (!(excess <= tol * (1.0 + std::abs(f(i))))) worst = std::isnan(excess) ? std::numeric_limits<double>::infinity() : std::max(worst, excess);
  }
  return worst;
}

}  // namespace

SimulationLog simulate(const Problem& problem, Plant& plant, Oracle& oracle, const StepData& initial,
                       const Eigen::VectorXd& x0, const SolverOptions& solver, const SimulationSettings& settings) {
  throw_if_error(settings.validate());
  throw_if_error(problem.validate());
  const Dimensions& dims = problem.dims;
  const int n = dims.n, m = dims.m, steps = settings.steps;
  if (plant.num_states() != n || plant.num_inputs() != m)
    throw InputError("plant: has " + std::to_string(plant.num_states()) + " states and " +
                     std::to_string(plant.num_inputs()) + " inputs, the problem " + std::to_string(n) + " and " +
                     std::to_string(m));
  if (oracle.structure().n != n || oracle.structure().m != m)
    throw InputError("oracle: its structure is for n = " + std::to_string(oracle.structure().n) + ", m = " +
                     std::to_string(oracle.structure().m) + ", the problem has n = " + std::to_string(n) +
                     ", m = " + std::to_string(m));
  throw_if_error(detail::check_vector("x0", x0, n));
  StepData step = initial;
  throw_if_error(step.validate(dims));

  SafeController controller;
  throw_if_error(controller.setup(problem, solver, settings.safety));
  plant.reset(x0);

  SimulationLog log;
  log.solver = solver.kind;
  log.oracle = oracle.name();
  log.N = dims.N;
  log.steps = steps;
  log.period = settings.period;
  const int np = oracle.structure().size();
  log.x_true.resize(n, steps);
  log.x_hat.resize(n, steps);
  log.reference.resize(n, steps);
  log.u.resize(m, steps);
  log.parameters.resize(np, steps);
  log.parameter_lower.resize(np);
  log.parameter_upper.resize(np);
  for (int i = 0; i < np; ++i) {
    const LearnedParameter& p = oracle.structure().parameters[static_cast<std::size_t>(i)];
    log.parameter_names.push_back(p.name.empty() ? "p" + std::to_string(i) : p.name);
    log.parameter_lower(i) = p.lower;
    log.parameter_upper(i) = p.upper;
  }
  log.solve_us.reserve(steps);
  log.iterations.reserve(steps);
  log.status.reserve(steps);
  log.source.reserve(steps);

  const StageConstraints& first = problem.stages[0];
  const double tol = settings.violation_tolerance;
  Eigen::VectorXd y(n), x_hat(n), x_hat_prev(n), u_prev = Eigen::VectorXd::Zero(m);
  for (int k = 0; k < steps; ++k) {
    plant.measure(y);
    if (settings.estimator)
      settings.estimator(k, y, u_prev, x_hat);
    else
      x_hat = y;
    if (k > 0 && settings.learning) oracle.observe(Transition{x_hat_prev, u_prev, x_hat});
    oracle.write(step);
    if (settings.references) settings.references(k, step);
    step.x_hat = x_hat;
    if (settings.on_step_data) settings.on_step_data(k, step);
    throw_if_error(controller.update(step));
    const ControlSource source = controller.compute();
    const SolveInfo& info = controller.solver().info();
    const Eigen::VectorXd& u = controller.input();

    log.x_true.col(k) = plant.state();
    log.x_hat.col(k) = x_hat;
    log.reference.col(k) = step.xstar.col(0);
    log.u.col(k) = u;
    log.parameters.col(k) = oracle.estimate();
    log.solve_us.push_back(info.solve_time_us);
    log.iterations.push_back(info.iterations);
    log.status.push_back(info.status);
    log.source.push_back(source);
    if (info.status != SolveStatus::Solved) {
      ++log.failures;
    } else if (!plan_feasible(problem, controller.solver().solution(), tol)) {
      ++log.prediction_violations;
    }
    if (controller.fell_back()) ++log.fallbacks;
    if (source == ControlSource::Softened) ++log.softened_steps;
    if (info.status == SolveStatus::Solved) log.max_slack = std::max(log.max_slack, info.max_slack);
    if (const auto* automatic = dynamic_cast<const AutoSolver*>(&controller.solver())) {
      const AutoPath path = automatic->last_path();
      log.unconstrained_steps += path == AutoPath::Unconstrained;
      log.riccati_active_set_steps += path == AutoPath::RiccatiActiveSet;
      log.handed_over_steps += is_hand_over(path);
    }
    if (!detail::rows_hold(first.Fu, first.fu, u, tol)) ++log.input_violations;

    plant.step(u);
    if (const double excess = largest_excess(first.Fx, first.fx, plant.state(), tol); excess > 0) {
      ++log.state_violations;
      log.max_state_violation = std::max(log.max_state_violation, excess);
    }
    x_hat_prev = x_hat;
    u_prev = u;
    if (settings.on_step) settings.on_step(k + 1);
  }
  log.x_final = plant.state();
  log.timing = timing_stats(log.solve_us);
  return log;
}

void write_csv(const SimulationLog& log, std::ostream& out, const std::vector<std::string>& state_names,
               const std::vector<std::string>& input_names) {
  const auto n = log.x_true.rows(), m = log.u.rows(), np = log.parameters.rows();
  const auto state = [&](Eigen::Index i) {
    return static_cast<Eigen::Index>(state_names.size()) == n ? state_names[static_cast<std::size_t>(i)]
                                                              : std::to_string(i);
  };
  const auto input = [&](Eigen::Index i) {
    return static_cast<Eigen::Index>(input_names.size()) == m ? input_names[static_cast<std::size_t>(i)]
                                                              : std::to_string(i);
  };
  out << "step,time";
  for (const char* prefix : {"x_", "xhat_", "ref_"})
    for (Eigen::Index i = 0; i < n; ++i) out << ',' << prefix << state(i);
  for (Eigen::Index i = 0; i < m; ++i) out << ",u_" << input(i);
  out << ",solve_us,iterations,status,source";
  for (Eigen::Index i = 0; i < np; ++i) {
    std::string name = log.parameter_names[static_cast<std::size_t>(i)];
    for (char& c : name)
      if (c == ',' || c == '"' || c == '\n' || c == '\r') c = '_';  // one plain CSV field
    out << ",p_" << name;
  }
  out << '\n';
  const auto old_precision = out.precision(10);
  for (int k = 0; k < log.steps; ++k) {
    out << k << ',' << k * log.period;
    for (const Eigen::MatrixXd* mat : {&log.x_true, &log.x_hat, &log.reference, &log.u})
      for (Eigen::Index i = 0; i < mat->rows(); ++i) out << ',' << (*mat)(i, k);
    out << ',' << log.solve_us[static_cast<std::size_t>(k)] << ',' << log.iterations[static_cast<std::size_t>(k)]
        << ',' << to_string(log.status[static_cast<std::size_t>(k)]) << ','
        << to_string(log.source[static_cast<std::size_t>(k)]);
    for (Eigen::Index i = 0; i < np; ++i) out << ',' << log.parameters(i, k);
    out << '\n';
  }
  out.precision(old_precision);
}

}  // namespace lbmpc
