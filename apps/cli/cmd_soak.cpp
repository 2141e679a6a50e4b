// lbmpc soak: the long randomised closed loop of the reliability checks (scenario.hpp, run_soak).
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include "commands.hpp"
#include "record.hpp"
#include "report.hpp"
#include "solver_flags.hpp"
#include "system_commands.hpp"

namespace lbmpc::cli {

Action add_soak(CLI::App& app) {
  struct Options {
    std::string solver = "auto", fallback = "shifted-plan", record;
    int N = 30, steps = 100000, hold = 80;
    unsigned seed = 1;
    double disturbance = 0.5;
    bool json = false, quiet = false, soft = false;
    SolverFlags flags;
    SystemOptions system;
  };
  auto o = std::make_shared<Options>();
  CLI::Option* horizon = app.add_option("--N", o->N, "horizon (--system: default the file's)")->check(CLI::Range(1, 100000));
  app.add_option("--steps", o->steps, "closed-loop steps")->check(CLI::Range(1, 100000000));
  app.add_option("--solver", o->solver, solver_names() + " (default auto)");
  app.add_option("--fallback", o->fallback, "shifted-plan or nominal-feedback")
      ->check(CLI::IsMember({"shifted-plan", "nominal-feedback"}));
  CLI::Option* disturbance = app.add_option("--disturbance", o->disturbance, "plant noise bound as a fraction of the box W of quadrotor.md")
      ->check(kFinite)->check(CLI::Range(0.0, 1.0));
  CLI::Option* hold = app.add_option("--hold", o->hold, "steps between random reference jumps")->check(CLI::Range(1, 100000000));
  CLI::Option* seed = app.add_option("--seed", o->seed, "seed of references and noise (--system: of the noise; default the file's)");
  app.add_flag("--soft", o->soft, "fly the quadrotor's soft variant (soft state and terminal rows, docs/problem.md)");
  app.add_flag("--json", o->json, "print the figures as one JSON object");
  app.add_flag("--quiet", o->quiet, "no progress on stderr");
  add_solver_flags(app, o->flags);
  add_record_option(app, o->record);
  add_system_options(app, o->system);
  o->system.quadrotor_only = {disturbance, hold};
  return [o, horizon, seed]() {
    std::function<void(int)> progress;
    if (!o->quiet) {
      const int stride = std::max(1, o->steps / 100);
      progress = [o, stride](int done) {
        if (done % stride == 0 || done == o->steps)
          std::cerr << "\rsoak " << done << "/" << o->steps << (done == o->steps ? "\n" : "") << std::flush;
      };
    }
    const SolverOptions solver = solver_options(parse_solver(o->solver), o->flags);
    const FallbackPolicy policy = *fallback_policy_from_string(o->fallback);
    unsigned flown_seed = o->seed;
    ScenarioResult r;
    const auto recorder = open_recorder(o->record);
    if (o->system.given()) {
      // The file's whole loop (true plant, learning, references), run long.
      SystemSpec system = load_system(o->system);
      if (horizon->count() > 0) system.N = o->N;
      if (seed->count() > 0) system.seed = o->seed;
      system.steps = o->steps;
      system.soft = system.soft || o->soft;
      system.safety.policy = policy;
      flown_seed = system.seed;
      SystemFlightSettings settings;
      settings.solver = solver;
      settings.on_step = progress;
      settings.on_step_data = record_hook(recorder);
      r = scenario_result(fly_system(system, settings));
    } else {
      SoakSettings s;
      s.N = o->N;
      s.soft = o->soft;
      s.steps = o->steps;
      s.solver = solver;
      s.safety.policy = policy;
      s.disturbance_fraction = o->disturbance;
      s.hold_steps = o->hold;
      s.seed = o->seed;
      s.on_step = progress;
      s.on_step_data = record_hook(recorder);
      r = run_soak(s);
    }
    finish_recording(recorder);
    std::map<std::string, int> statuses;
    for (SolveStatus st : r.status) ++statuses[std::string(to_string(st))];
    if (o->json) {
      nlohmann::ordered_json j = result_json(r);
      if (o->system.given()) j["system"] = o->system.file;
      j["fallback"] = o->fallback;
      j["soft"] = o->soft;
      if (!o->system.given()) j["disturbance"] = o->disturbance;  // a system's noise is its file's
      j["seed"] = flown_seed;
      j["projections"] = r.projections;
      j["statuses"] = statuses;
      j["build"] = build_json();
      j["machine"] = machine_json();
      std::cout << j.dump() << "\n";
      return kExitOk;
    }
    std::cout << std::fixed << std::setprecision(1) << "soak: " << r.steps << " steps, solver " << o->solver
              << ", N = " << r.N << ", fallback " << o->fallback;
    if (o->system.given())
      std::cout << ", system " << o->system.file << " (its plant, learning and references)\n";
    else
      std::cout << ", disturbance " << o->disturbance << " W\n";
    std::cout
              << "failed solves " << r.failures << ", fallback inputs " << r.fallbacks << ", projected inputs "
              << r.projections << ", input-constraint violations " << r.input_violations << "\n"
              << soft_text(r)
              << "solve time (us): median " << r.median_us << ", p99 " << r.p99_us << " (" << std::setprecision(2)
              << r.p99_us / r.median_us << "x median), max " << std::setprecision(1) << r.max_us << " ("
              << std::setprecision(2) << r.max_us / r.median_us << "x median)\n";
    if (r.solver == SolverKind::Auto)
      std::cout << auto_paths_text(r.unconstrained_steps, r.riccati_active_set_steps, r.handed_over_steps, r.steps);
    std::cout << "statuses:";
    for (const auto& [name, count] : statuses) std::cout << " " << name << " " << count;
    std::cout << "\n";
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
