#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/scenario.hpp"
#include "record.hpp"
#include "report.hpp"
#include "solver_flags.hpp"
#include "system_commands.hpp"

namespace lbmpc::cli {

Action add_scenario(CLI::App& app) {
  struct Options {
    std::string scenario = "hover", oracle = "constant", solver = "auto", problem, record;
    SolverFlags flags;
    int N = 30, steps = 1000, hold = 40;
    unsigned seed = 1;
    double disturbance = 0.5;
    bool json = false, soft = false;
    SystemOptions system;
  };
  auto o = std::make_shared<Options>();
  CLI::Option* scenario = app.add_option("SCENARIO", o->scenario,
                 "hover (2 m -> 1 m), steps (1 m left/right) or disturbed (random targets, noise, varying oracle); "
                 "not with --system")
      ->check(CLI::IsMember({"hover", "steps", "disturbed"}));
  CLI::Option* horizon = app.add_option("--N", o->N, "horizon")->check(CLI::Range(1, 100000));
  CLI::Option* problem = app.add_option("--problem", o->problem,
                 "fly this problem file (n = 10, m = 3, e.g. from lbmpc design) instead of the built-in one; "
                 "--N then re-sizes its horizon");
  CLI::Option* steps = app.add_option("--steps", o->steps, "closed-loop steps (--system: default the file's)")
                           ->check(CLI::Range(1, 100000000));
  app.add_flag("--soft", o->soft,
               "soft state and terminal rows (the quadrotor's soft variant; a --problem without soft rows is "
               "softened with its weights; docs/problem.md)");
  CLI::Option* oracle = app.add_option("--oracle", o->oracle, "constant or varying (each entry x (1 + 0.2 sin(2 pi k/100)))")
                           ->check(CLI::IsMember({"constant", "varying"}));
  app.add_option("--solver", o->solver, solver_names() + " (default auto)");
  add_disturbed_flags(app, o->seed, o->hold, o->disturbance);
  add_solver_flags(app, o->flags);
  add_record_option(app, o->record);
  app.add_flag("--json", o->json, "print the statistics as one JSON object");
  add_system_options(app, o->system);
  o->system.quadrotor_only = {scenario, problem, oracle};
  for (const char* name : {"--seed", "--hold", "--disturbance"}) o->system.quadrotor_only.push_back(app.get_option(name));
  return [o, horizon, steps]() {
    if (o->system.given()) {
      // The system's reference loop: its references on the nominal model, the oracle at its priors.
      SystemSpec system = load_system(o->system);
      make_reference_loop(system);
      if (horizon->count() > 0) system.N = o->N;
      if (steps->count() > 0) system.steps = o->steps;
      if (o->soft) system.soft = true;
      SystemFlightSettings settings;
      settings.solver = solver_options(parse_solver(o->solver), o->flags);
      const auto recorder = open_recorder(o->record);
      settings.on_step_data = record_hook(recorder);
      const ScenarioResult r = scenario_result(fly_system(system, settings));
      finish_recording(recorder);
      if (o->json) {
        nlohmann::ordered_json j = {{"system", system.name}, {"file", system.source}, {"plant", "nominal"}};
        j.update(result_json(r));
        std::cout << j.dump() << "\n";
        return kExitOk;
      }
      std::cout << std::fixed << std::setprecision(1) << "system " << (system.name.empty() ? system.source : system.name)
                << " on its nominal model, solver " << o->solver << ", N = " << r.N << ", " << r.steps << " steps\n"
                << "solve time (us): median " << r.median_us << ", mean " << r.mean_us << ", p99 " << r.p99_us
                << ", max " << r.max_us << "\n"
                << std::setprecision(2) << "mean iterations " << r.mean_iterations << ", failures " << r.failures << "\n";
      std::cout << soft_text(r);
      if (r.solver == SolverKind::Auto)
        std::cout << auto_paths_text(r.unconstrained_steps, r.riccati_active_set_steps, r.handed_over_steps, r.steps);
      return kExitOk;
    }
    ScenarioSettings s;
    s.scenario = *scenario_from_string(o->scenario);
    s.oracle = *oracle_mode_from_string(o->oracle);
    s.N = o->N;
    if (!o->problem.empty()) {
      Problem p = read_problem_file(o->problem);
      s.problem = horizon->count() > 0 ? p.with_horizon(o->N) : std::move(p);
    }
    s.steps = o->steps;
    s.soft = o->soft;
    s.seed = o->seed;
    s.hold_steps = o->hold;
    s.disturbance_fraction = o->disturbance;
    s.solver = solver_options(parse_solver(o->solver), o->flags);
    const auto recorder = open_recorder(o->record);
    s.on_step_data = record_hook(recorder);
    const ScenarioResult r = run_scenario(s);
    finish_recording(recorder);
    // disturbed flies the varying oracle whatever --oracle says; report what was flown
    const std::string oracle = s.scenario == Scenario::Disturbed ? "varying" : o->oracle;
    if (o->json) {
      nlohmann::ordered_json j = {{"scenario", o->scenario}, {"oracle", oracle}};
      j.update(result_json(r));
      j["final_z"] = r.final_z;
      std::cout << j.dump() << "\n";
      return kExitOk;
    }
    std::cout << std::fixed << std::setprecision(1);
    std::cout << "scenario " << o->scenario << ", oracle " << oracle << ", solver " << o->solver << ", N = " << r.N
              << ", " << r.steps << " steps\n"
              << "solve time (us): median " << r.median_us << ", mean " << r.mean_us << ", p99 " << r.p99_us
              << ", max " << r.max_us << "\n"
              << std::setprecision(2) << "mean iterations " << r.mean_iterations << ", failures " << r.failures
              << std::setprecision(4) << ", final altitude z = " << r.final_z << " m\n";
    std::cout << soft_text(r);
    if (r.solver == SolverKind::Auto)
      std::cout << auto_paths_text(r.unconstrained_steps, r.riccati_active_set_steps, r.handed_over_steps, r.steps);
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
