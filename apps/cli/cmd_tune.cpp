// lbmpc tune: benchmark every solver on the user's own problem and say which to use.
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "lbmpc/io.hpp"
#include "report.hpp"
#include "solver_flags.hpp"
#include "system_commands.hpp"

namespace lbmpc::cli {

Action add_tune(CLI::App& app) {
  struct Options {
    std::string problem, step, solvers = "all";
    int steps = 200;
    unsigned seed = 1;
    double deadline_us = 25000, disturbance = 0;
    bool json = false;
    SolverFlags flags;
    SystemOptions system;
  };
  auto o = std::make_shared<Options>();
  app.add_option("PROBLEM", o->problem, "problem file (JSON, docs/file-formats.md); or --system");
  CLI::Option* step_option = app.add_option("--step", o->step, "step file (JSON) with the start state, oracle and references (default: zeros)");
  app.add_option("--deadline-us", o->deadline_us, "solve-time budget per step, microseconds")->check(kFinite)->check(CLI::PositiveNumber);
  CLI::Option* steps = app.add_option("--steps", o->steps, "closed-loop steps (--system: default the file's)")
                           ->check(CLI::Range(1, 100000000));
  CLI::Option* disturbance = app.add_option("--disturbance", o->disturbance, "std. deviation of additive plant noise per state (excites the constraints)")
      ->check(kFinite)->check(CLI::Range(0.0, 1e3));
  CLI::Option* seed = app.add_option("--seed", o->seed, "seed of the plant noise (--system: default the file's)");
  app.add_option("--solvers", o->solvers, "comma-separated solvers (" + solver_names() + "), or all");
  app.add_flag("--json", o->json, "print the figures and the choice as one JSON object");
  add_solver_flags(app, o->flags);
  add_system_options(app, o->system);
  o->system.quadrotor_only = {step_option, disturbance};  // the problem-file loop's options
  return [o, steps, seed]() {
    std::vector<SolverOptions> solvers;
    for (SolverKind kind : parse_solver_list(o->solvers)) solvers.push_back(solver_options(kind, o->flags));
    std::vector<ScenarioResult> results;
    std::string label = o->problem;
    int N = 0, loop_steps = o->steps;
    if (o->system.given()) {
      if (!o->problem.empty()) throw InputError("PROBLEM: give a problem file or --system, not both");
      // Every solver on the file's own closed loop (its plant, learning and references).
      SystemSpec system = load_system(o->system);
      if (steps->count() > 0) system.steps = o->steps;
      if (seed->count() > 0) system.seed = o->seed;
      const Problem problem = system_problem(system);
      results = bench_system(system, problem, solvers).results;
      label = system.source;
      N = problem.dims.N;
      loop_steps = system.steps;
    } else {
      if (o->problem.empty()) throw InputError("PROBLEM: a problem file is needed (or --system FILE)");
      const Problem problem = read_problem_file(o->problem);
      const StepData step = o->step.empty() ? StepData::zeros(problem.dims) : read_step_file(o->step, problem.dims);
      ClosedLoopSettings loop;
      loop.steps = o->steps;
      loop.disturbance = o->disturbance;
      loop.seed = o->seed;
      results = run_closed_loop(problem, step, loop, solvers);
      N = problem.dims.N;
    }

    // Fastest at the median (among solvers without failures), and fastest at p99 among those
    // whose p99 meets the deadline.
    const ScenarioResult* best_median = nullptr;
    const ScenarioResult* best_p99 = nullptr;
    for (const auto& r : results) {
      if (r.failures > 0) continue;
      if (!best_median || r.median_us < best_median->median_us) best_median = &r;
      if (r.p99_us <= o->deadline_us && (!best_p99 || r.p99_us < best_p99->p99_us)) best_p99 = &r;
    }
    if (o->json) {
      nlohmann::ordered_json j;
      j[o->system.given() ? "system" : "problem"] = label;
      j["N"] = N;
      j["steps"] = loop_steps;
      j["deadline_us"] = o->deadline_us;
      j["results"] = nlohmann::ordered_json::array();
      for (const auto& r : results) {
        auto rj = result_json(r);
        rj["meets_deadline"] = r.failures == 0 && r.p99_us <= o->deadline_us;
        j["results"].push_back(rj);
      }
      j["fastest_median"] = best_median ? nlohmann::ordered_json(std::string(to_string(best_median->solver))) : nullptr;
      j["fastest_p99_within_deadline"] =
          best_p99 ? nlohmann::ordered_json(std::string(to_string(best_p99->solver))) : nullptr;
      j["build"] = build_json();
      j["machine"] = machine_json();
      std::cout << j.dump() << "\n";
      return kExitOk;
    }
    std::cout << "closed loop of " << loop_steps << " steps on " << label << " (N = " << N
              << "), deadline " << o->deadline_us << " us\n";
    std::cout << std::left << std::setw(18) << "solver" << std::right << std::setw(12) << "median us" << std::setw(12)
              << "p99 us" << std::setw(12) << "max us" << std::setw(10) << "mean it." << std::setw(10) << "failures"
              << std::setw(12) << "max |du0|" << "  deadline\n";
    for (const auto& r : results) {
      std::cout << std::left << std::setw(18) << to_string(r.solver) << std::right << std::fixed << std::setprecision(1)
                << std::setw(12) << r.median_us << std::setw(12) << r.p99_us << std::setw(12) << r.max_us
                << std::setprecision(2) << std::setw(10) << r.mean_iterations << std::setw(10) << r.failures
                << std::scientific << std::setprecision(1) << std::setw(12) << r.max_u0_difference << std::fixed
                << "  " << (r.failures == 0 && r.p99_us <= o->deadline_us ? "met" : "missed") << "\n";
    }
    std::cout << std::setprecision(1);
    if (best_median)
      std::cout << "fastest at the median: " << to_string(best_median->solver) << " (" << best_median->median_us << " us)\n";
    else
      std::cout << "fastest at the median: none (every solver failed at least once)\n";
    if (best_p99)
      std::cout << "fastest at p99 within the deadline: " << to_string(best_p99->solver) << " (" << best_p99->p99_us
                << " us)\n";
    else
      std::cout << "fastest at p99 within the deadline: none meets " << o->deadline_us << " us without failures\n";
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
