#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace lbmpc::cli {

Action add_solve(CLI::App& app) {
  struct Options {
    std::string problem, step;
    int max_iterations = IpmSettings{}.max_iterations;
    double eps = -1;
  };
  auto o = std::make_shared<Options>();
  app.add_option("PROBLEM", o->problem, "problem file (JSON, docs/file-formats.md)")->required();
  app.add_option("STEP", o->step, "step file (JSON): x_hat, oracle, references")->required();
  app.add_option("--max-iterations", o->max_iterations, "iteration cap")->check(CLI::PositiveNumber);
  app.add_option("--eps", o->eps, "sets eps_primal, eps_dual and eps_mu (default: the solver's)");
  return [o]() {
    const Problem problem = read_problem_file(o->problem);
    const StepData step = read_step_file(o->step, problem.dims);
    IpmSettings settings;
    settings.max_iterations = o->max_iterations;
    if (o->eps > 0) settings.eps_primal = settings.eps_dual = settings.eps_mu = o->eps;
    SparseIpmSolver solver;
    throw_if_error(solver.setup(problem, settings));
    throw_if_error(solver.update(step));
    solver.solve();
    std::cout << solution_to_json(solver.solution(), solver.info());
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
