#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/solver.hpp"
#include "solver_flags.hpp"

namespace lbmpc::cli {

Action add_solve(CLI::App& app) {
  struct Options {
    std::string problem, step, solver = "auto", precision = "double", auto_constrained = "calibrate";
    bool no_unconstrained_first = false;
    int max_iterations = 0;
    double eps = 0, time_limit_us = 0;
  };
  auto o = std::make_shared<Options>();
  app.add_option("PROBLEM", o->problem, "problem file (JSON, docs/file-formats.md)")->required();
  app.add_option("STEP", o->step, "step file (JSON): x_hat, oracle, references")->required();
  app.add_option("--solver", o->solver, solver_names() + " (default auto)");
  app.add_option("--max-iterations", o->max_iterations, "iteration cap (default: the solver's)")
      ->check(kFinite)->check(CLI::PositiveNumber);
  app.add_option("--eps", o->eps, "sets eps_primal, eps_dual (and eps_mu) (default: the solver's)")
      ->check(kFinite)->check(CLI::PositiveNumber);
  app.add_option("--time-limit-us", o->time_limit_us, "wall-clock budget of the solve in microseconds (default: none)")
      ->check(kFinite)->check(CLI::NonNegativeNumber);
  app.add_option("--precision", o->precision,
                 "arithmetic of sparse-ipm (and of auto's interior-point hand-over): double, or float with float tolerances (default: double)")
      ->check(CLI::IsMember({"double", "float"}));
  app.add_option("--auto-constrained", o->auto_constrained,
                 "auto: calibrate, sparse-ipm or dense-active-set for steps with active rows (default: calibrate)")
      ->check(CLI::IsMember({"calibrate", "sparse-ipm", "dense-active-set"}));
  app.add_flag("--no-unconstrained-first", o->no_unconstrained_first, "auto: skip the unconstrained Riccati pass");
  return [o]() {
    const Problem problem = read_problem_file(o->problem);
    const StepData step = read_step_file(o->step, problem.dims);
    SolverFlags flags;
    flags.max_iterations = o->max_iterations;
    flags.eps = o->eps;
    flags.time_limit_us = o->time_limit_us;
    flags.precision = o->precision;
    flags.auto_constrained = o->auto_constrained;
    flags.no_unconstrained_first = o->no_unconstrained_first;
    std::unique_ptr<QpSolver> solver;
    throw_if_error(make_solver(problem, solver_options(parse_solver(o->solver), flags), solver));
    throw_if_error(solver->update(step));
    solver->solve();
    std::cout << solution_to_json(solver->solution(), solver->info());
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
