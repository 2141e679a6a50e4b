// lbmpc bench: the paper's comparison (Tables I/II, Fig. 2) for any solvers and horizons.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "report.hpp"
#include "solver_flags.hpp"

namespace lbmpc::cli {

Action add_bench(CLI::App& app) {
  struct Options {
    std::string scenario = "steps", oracle = "constant", solvers = "all", horizons = "5,10,15,30,60,120,240", out;
    int steps = 1000, hold = 40;
    unsigned seed = 1;
    double disturbance = 0.5;
    double skip_above_us = 50000, deadline_us = 25000;
    bool no_plot = false, quiet = false;
    SolverFlags flags;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--scenario", o->scenario, "hover, steps or disturbed (lbmpc-qp.md)")
      ->check(CLI::IsMember({"hover", "steps", "disturbed"}));
  app.add_option("--oracle", o->oracle, "constant or varying")->check(CLI::IsMember({"constant", "varying"}));
  app.add_option("--solvers", o->solvers, "comma-separated solvers (" + solver_names() + "), or all");
  app.add_option("--horizons", o->horizons, "comma-separated horizons N");
  app.add_option("--steps", o->steps, "closed-loop steps per horizon")->check(CLI::Range(1, 100000000));
  app.add_option("--out", o->out, "output directory (created)")->required();
  app.add_option("--skip-above-us", o->skip_above_us,
                 "a solver whose median exceeds this at one horizon is not run at longer ones")
      ->check(kFinite)->check(CLI::PositiveNumber);
  app.add_option("--deadline-us", o->deadline_us, "deadline drawn in the plots (the paper's 25 ms)")
      ->check(kFinite)->check(CLI::PositiveNumber);
  app.add_flag("--no-plot", o->no_plot, "skip the PNG plots");
  app.add_flag("--quiet", o->quiet, "no progress bar");
  add_disturbed_flags(app, o->seed, o->hold, o->disturbance);
  add_solver_flags(app, o->flags);
  return [o]() {
    const std::vector<SolverKind> kinds = parse_solver_list(o->solvers);
    std::vector<int> horizons = parse_positive_list(o->horizons, "--horizons");
    for (int N : horizons)
      if (N > 100000) throw InputError("--horizons: " + std::to_string(N) + " is above 100000");
    std::sort(horizons.begin(), horizons.end());
    horizons.erase(std::unique(horizons.begin(), horizons.end()), horizons.end());
    std::error_code ec;
    std::filesystem::create_directories(o->out, ec);
    if (ec) throw InputError("--out: cannot create " + o->out + ": " + ec.message());

    BenchMeta meta{o->scenario, o->oracle, o->steps, o->deadline_us};
    std::vector<ScenarioResult> results;
    std::vector<Skipped> skipped;
    std::vector<SolverKind> running = kinds;
    for (std::size_t h = 0; h < horizons.size(); ++h) {
      const int N = horizons[h];
      if (running.empty()) break;
      std::vector<SolverOptions> solvers;
      for (SolverKind kind : running) solvers.push_back(solver_options(kind, o->flags));
      ScenarioSettings s;
      s.scenario = *scenario_from_string(o->scenario);
      s.oracle = *oracle_mode_from_string(o->oracle);
      s.N = N;
      s.steps = o->steps;
      s.seed = o->seed;
      s.hold_steps = o->hold;
      s.disturbance_fraction = o->disturbance;
      if (!o->quiet) {
        const int stride = std::max(1, o->steps / 50);
        s.on_step = [&, N, h, stride](int done) {
          if (done % stride != 0 && done != o->steps) return;
          const int width = 30, filled = width * done / o->steps;
          std::cerr << "\rN = " << std::setw(4) << N << " (" << h + 1 << "/" << horizons.size() << ") ["
                    << std::string(filled, '#') << std::string(width - filled, ' ') << "] " << done << "/"
                    << o->steps << std::flush;
        };
      }
      const std::vector<ScenarioResult> at_N = run_scenario_with(s, solvers);
      if (!o->quiet) std::cerr << "\n";
      std::vector<SolverKind> still;
      for (const ScenarioResult& r : at_N) {
        results.push_back(r);
        std::cout << std::left << std::setw(18) << to_string(r.solver) << " N = " << std::setw(4) << N << std::right
                  << std::fixed << std::setprecision(1) << " median " << std::setw(9) << r.median_us << " us, p99 "
                  << std::setw(9) << r.p99_us << " us, mean it. " << std::setprecision(2) << r.mean_iterations
                  << ", failures " << r.failures << ", max |du0| " << std::scientific << std::setprecision(1)
                  << r.max_u0_difference << std::fixed << "\n";
        if (r.median_us <= o->skip_above_us) {
          still.push_back(r.solver);
        } else {
          std::ostringstream why;
          why << "median " << std::fixed << std::setprecision(0) << r.median_us << " us above " << o->skip_above_us
              << " us at N = " << N;
          for (std::size_t later = h + 1; later < horizons.size(); ++later)
            skipped.push_back({r.solver, horizons[later], why.str()});
        }
      }
      running = still;
    }
    const std::string dir = o->out;
    write_results_json(dir + "/results.json", meta, results, skipped);
    write_solves_csv(dir + "/solves.csv", results);
    {
      std::ofstream md(dir + "/table.md");
      if (!md) throw InputError(dir + "/table.md: cannot write");
      md << markdown_tables(meta, results, skipped);
    }
    double largest = 0;
    for (const auto& r : results) largest = std::max(largest, r.max_u0_difference);
    std::cout << "largest |u0 - u0 of " << to_string(kinds.front()) << "| over all steps: " << std::scientific
              << std::setprecision(2) << largest << "\n";
    std::cout << "wrote " << dir << "/results.json, solves.csv, table.md" << std::endl;
    if (!o->no_plot) {
      const int rc = run_plot_script(dir, o->deadline_us);
      if (rc == 0)
        std::cout << "wrote " << dir << "/time_vs_N.png, solve_time_histogram.png\n";
      else
        std::cerr << "lbmpc bench: warning: plots not made (" << (rc < 0 ? "plot script or python3 not found" : "plot script failed")
                  << "); the other files are complete\n";
    }
    return kExitOk;
  };
}

}  // namespace lbmpc::cli
