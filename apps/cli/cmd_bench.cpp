// lbmpc bench: the paper's comparison (Tables I/II, Fig. 2) for any solvers and horizons, and
// `--replay`: the same reports for the steps of a recorded loop (`--record`) solved by every solver.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "lbmpc/io.hpp"
#include "lbmpc/quadrotor.hpp"
#include "report.hpp"
#include "solver_flags.hpp"
#include "system_commands.hpp"

namespace lbmpc::cli {

namespace {

struct BenchOptions {
  std::string scenario = "steps", oracle = "constant", solvers = "all", horizons = "5,10,15,30,60,120,240", out;
  std::string replay, problem;
  int steps = 1000, hold = 40, N = 0;
  unsigned seed = 1;
  double disturbance = 0.5;
  double skip_above_us = 50000, deadline_us = 25000;
  bool no_plot = false, quiet = false, soft = false;
  SolverFlags flags;
  SystemOptions system;
  CLI::Option* horizons_option = nullptr;
  CLI::Option* steps_option = nullptr;
};

// Created once the input is known to be good, so a bad option leaves nothing behind.
void make_out_dir(const std::string& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw InputError("--out: cannot create " + out + ": " + ec.message());
}

std::vector<SolverOptions> solver_list(const std::vector<SolverKind>& kinds, const SolverFlags& flags) {
  std::vector<SolverOptions> solvers;
  for (SolverKind kind : kinds) solvers.push_back(solver_options(kind, flags));
  return solvers;
}

// "\rLABEL [####      ] done/total" on stderr, redrawn about 50 times over the run.
std::function<void(int)> progress_bar(const BenchOptions& o, std::string label, int total) {
  if (o.quiet) return {};
  const int stride = std::max(1, total / 50);
  return [label = std::move(label), total, stride](int done) {
    if (done % stride != 0 && done != total) return;
    const int width = 30, filled = static_cast<int>(static_cast<long long>(width) * done / total);
    std::cerr << "\r" << label << " [" << std::string(filled, '#') << std::string(width - filled, ' ') << "] "
              << done << "/" << total << std::flush;
  };
}

void print_summary_line(const ScenarioResult& r) {
  std::cout << std::left << std::setw(18) << to_string(r.solver) << " N = " << std::setw(4) << r.N << std::right
            << std::fixed << std::setprecision(1) << " median " << std::setw(9) << r.median_us << " us, p99 "
            << std::setw(9) << r.p99_us << " us, mean it. " << std::setprecision(2) << r.mean_iterations
            << ", failures " << r.failures << ", max |du0| " << std::scientific << std::setprecision(1)
            << r.max_u0_difference << std::fixed;
  if (r.softened_steps > 0) std::cout << ", softened " << r.softened_steps;
  if (r.mean_polish_attempts > 0) std::cout << ", polishes " << std::setprecision(2) << r.mean_polish_attempts;
  std::cout << "\n";
}

// results.json, solves.csv, table.md, the u0 agreement line and the plots: the same for a scenario
// bench and a replay.
int write_reports(const BenchOptions& o, const BenchMeta& meta, const std::vector<ScenarioResult>& results,
                  const std::vector<Skipped>& skipped, const std::vector<int>& step_numbers = {}) {
  const std::string& dir = o.out;
  write_results_json(dir + "/results.json", meta, results, skipped);
  write_solves_csv(dir + "/solves.csv", results, step_numbers);
  {
    std::ofstream md(dir + "/table.md");
    if (!md) throw InputError(dir + "/table.md: cannot write");
    md << markdown_tables(meta, results, skipped);
  }
  double largest = 0;
  for (const auto& r : results) largest = std::max(largest, r.max_u0_difference);
  std::cout << "largest |u0 - u0 of " << to_string(results.front().solver) << "| over all steps: " << std::scientific
            << std::setprecision(2) << largest << "\n";
  std::cout << "wrote " << dir << "/results.json, solves.csv, table.md" << std::endl;
  if (!o.no_plot) {
    const int rc = run_plot_script(dir, o.deadline_us);
    if (rc == 0)
      std::cout << "wrote " << dir << "/time_vs_N.png, solve_time_histogram.png\n";
    else
      std::cerr << "lbmpc bench: warning: plots not made (" << (rc < 0 ? "plot script or python3 not found" : "plot script failed")
                << "); the other files are complete\n";
  }
  return kExitOk;
}

// Runs `at_N(N, solvers, progress label)` at each horizon in increasing order, prints each result,
// leaves a solver out of the longer horizons once its median exceeds --skip-above-us, and writes
// the reports.
using RunAtHorizon = std::function<std::vector<ScenarioResult>(int N, const std::vector<SolverOptions>&, const std::string&)>;
int bench_horizons(const BenchOptions& o, const BenchMeta& meta, const std::vector<int>& horizons,
                   const std::vector<SolverKind>& kinds, const RunAtHorizon& at_N) {
  std::vector<ScenarioResult> results;
  std::vector<Skipped> skipped;
  std::vector<SolverKind> running = kinds;
  for (std::size_t h = 0; h < horizons.size() && !running.empty(); ++h) {
    std::ostringstream label;
    label << "N = " << std::setw(4) << horizons[h] << " (" << h + 1 << "/" << horizons.size() << ")";
    const std::vector<ScenarioResult> found = at_N(horizons[h], solver_list(running, o.flags), label.str());
    if (!o.quiet) std::cerr << "\n";
    std::vector<SolverKind> still;
    for (const ScenarioResult& r : found) {
      results.push_back(r);
      print_summary_line(r);
      if (r.median_us <= o.skip_above_us) {
        still.push_back(r.solver);
      } else {
        std::ostringstream why;
        why << "median " << std::fixed << std::setprecision(0) << r.median_us << " us above " << o.skip_above_us
            << " us at N = " << horizons[h];
        for (std::size_t later = h + 1; later < horizons.size(); ++later) skipped.push_back({r.solver, horizons[later], why.str()});
      }
    }
    running = still;
  }
  return write_reports(o, meta, results, skipped);
}

// --horizons, increasing, each once.
std::vector<int> parse_horizons(const BenchOptions& o) {
  std::vector<int> horizons = parse_positive_list(o.horizons, "--horizons");
  for (int N : horizons)
    if (N > 100000) throw InputError("--horizons: " + std::to_string(N) + " is above 100000");
  std::sort(horizons.begin(), horizons.end());
  horizons.erase(std::unique(horizons.begin(), horizons.end()), horizons.end());
  return horizons;
}

int run_scenario_bench(const BenchOptions& o, const std::vector<SolverKind>& kinds) {
  const std::vector<int> horizons = parse_horizons(o);
  make_out_dir(o.out);

  BenchMeta meta{o.scenario, o.oracle, o.steps, o.deadline_us, {}};
  return bench_horizons(o, meta, horizons, kinds, [&](int N, const std::vector<SolverOptions>& solvers, const std::string& label) {
    ScenarioSettings s;
    s.scenario = *scenario_from_string(o.scenario);
    s.oracle = *oracle_mode_from_string(o.oracle);
    s.N = N;
    s.steps = o.steps;
    s.seed = o.seed;
    s.hold_steps = o.hold;
    s.disturbance_fraction = o.disturbance;
    s.soft = o.soft;
    s.on_step = progress_bar(o, label, o.steps);
    return run_scenario_with(s, solvers);
  });
}

// bench --system: at each horizon, the file's closed loop flown once by the first solver and its
// recorded steps solved by every solver (bench_system), so all see the same QPs.
int run_system_bench(const BenchOptions& o, const std::vector<SolverKind>& kinds) {
  SystemSpec system = load_system(o.system);
  if (o.steps_option->count() > 0) system.steps = o.steps;
  system.soft = system.soft || o.soft;
  // Designed before anything is written: a bad file leaves nothing.
  std::vector<int> horizons;
  std::vector<Problem> problems;
  if (o.horizons_option->count() > 0) {
    horizons = parse_horizons(o);
    for (int N : horizons) {
      system.N = N;
      problems.push_back(system_problem(system));
    }
  } else {
    problems.push_back(system_problem(system));  // at the file's horizon
    horizons = {problems.front().dims.N};
  }
  make_out_dir(o.out);
  BenchMeta meta{"system " + (system.name.empty() ? o.system.file : system.name), std::string(to_string(system.oracle)),
                 system.steps, o.deadline_us, {}};
  std::size_t h = 0;
  return bench_horizons(o, meta, horizons, kinds, [&](int N, const std::vector<SolverOptions>& solvers, const std::string& label) {
    while (horizons[h] != N) ++h;
    system.N = N;
    SystemBench bench = bench_system(system, problems[h], solvers, progress_bar(o, label, system.steps));
    for (ScenarioResult& r : bench.results) r.tracking_cost = bench.flight.metrics.tracking_cost;  // of the loop all solved
    return bench.results;
  });
}

// The problem a record is replayed on: --problem's file, else the built-in quadrotor at --N or at
// the recorded horizon. Both given must agree on N.
Problem replay_problem(const BenchOptions& o) {
  if (!o.problem.empty()) {
    Problem p = read_problem_file(o.problem);
    if (o.N > 0 && o.N != p.dims.N)
      throw InputError("--N: " + std::to_string(o.N) + " disagrees with the N = " + std::to_string(p.dims.N) +
                       " of --problem " + o.problem);
    return p;
  }
  const int N = o.N > 0 ? o.N : recorded_horizon(o.replay);
  return o.soft ? quadrotor::soft_problem(N) : quadrotor::problem(N);
}

// The recorded step of each solver's slowest solve: where to look first when a step was slow.
void print_slowest_steps(const std::vector<ScenarioResult>& results, const std::vector<int>& k) {
  for (const ScenarioResult& r : results) {
    const auto slowest = static_cast<std::size_t>(
        std::max_element(r.solve_us.begin(), r.solve_us.end()) - r.solve_us.begin());
    std::cout << std::left << std::setw(18) << to_string(r.solver) << std::right << " slowest: step k = " << k[slowest]
              << ", " << std::fixed << std::setprecision(1)
              << r.solve_us[slowest] << " us, " << r.iterations[slowest] << " iterations, "
              << to_string(r.status[slowest]) << "\n";
  }
}

int run_replay(const BenchOptions& o, const std::vector<SolverKind>& kinds) {
  const Problem problem = replay_problem(o);
  std::vector<int> k;
  const std::vector<StepData> steps = read_step_records(o.replay, problem.dims, &k);
  const int count = static_cast<int>(steps.size());
  make_out_dir(o.out);
  const std::vector<ScenarioResult> results = replay_steps(
      problem, steps, solver_list(kinds, o.flags), {}, progress_bar(o, "replay N = " + std::to_string(problem.dims.N), count));
  if (!o.quiet) std::cerr << "\n";
  std::cout << "replay of " << o.replay << ": " << count << " steps, N = " << problem.dims.N << "\n";
  for (const ScenarioResult& r : results) print_summary_line(r);
  print_slowest_steps(results, k);
  BenchMeta meta{"replay", "recorded", count, o.deadline_us, std::filesystem::path(o.replay).filename().string()};
  return write_reports(o, meta, results, {}, k);
}

}  // namespace

Action add_bench(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  app.add_option("--scenario", o->scenario, "hover, steps or disturbed (lbmpc-qp.md); ignored with --replay")
      ->check(CLI::IsMember({"hover", "steps", "disturbed"}));
  app.add_option("--oracle", o->oracle, "constant or varying; ignored with --replay")
      ->check(CLI::IsMember({"constant", "varying"}));
  app.add_option("--solvers", o->solvers, "comma-separated solvers (" + solver_names() + "), or all");
  o->horizons_option = app.add_option("--horizons", o->horizons,
                                      "comma-separated horizons N; ignored with --replay (--system: default the file's N)");
  o->steps_option = app.add_option("--steps", o->steps,
                                   "closed-loop steps per horizon; ignored with --replay (--system: default the file's)")
                        ->check(CLI::Range(1, 100000000));
  app.add_option("--out", o->out, "output directory (created)")->required();
  app.add_option("--replay", o->replay,
                 "instead of a scenario, solve the steps of this record (lbmpc scenario|soak|simulate --record) "
                 "with every solver; --scenario, --oracle, --horizons, --steps, --seed, --hold, --disturbance "
                 "and --skip-above-us are then ignored");
  app.add_option("--problem", o->problem,
                 "--replay: the problem the record was flown on (its N must be the record's); default: the "
                 "built-in quadrotor");
  app.add_option("--N", o->N, "--replay: horizon of the built-in quadrotor (default: the record's)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--skip-above-us", o->skip_above_us,
                 "a solver whose median exceeds this at one horizon is not run at longer ones")
      ->check(kFinite)->check(CLI::PositiveNumber);
  app.add_option("--deadline-us", o->deadline_us, "deadline drawn in the plots (the paper's 25 ms)")
      ->check(kFinite)->check(CLI::PositiveNumber);
  app.add_flag("--soft", o->soft,
               "the quadrotor's soft variant (soft state and terminal rows, docs/problem.md); with --replay and "
               "--problem the file's own rows count");
  app.add_flag("--no-plot", o->no_plot, "skip the PNG plots");
  app.add_flag("--quiet", o->quiet, "no progress bar");
  add_disturbed_flags(app, o->seed, o->hold, o->disturbance);
  add_solver_flags(app, o->flags);
  add_system_options(app, o->system);
  for (const char* name : {"--scenario", "--oracle", "--replay", "--problem", "--N", "--seed", "--hold", "--disturbance"})
    o->system.quadrotor_only.push_back(app.get_option(name));
  return [o]() {
    const std::vector<SolverKind> kinds = parse_solver_list(o->solvers);
    if (o->system.given()) return run_system_bench(*o, kinds);
    if (o->replay.empty() && !o->problem.empty())
      throw InputError("--problem: only with --replay (scenario benches fly the built-in quadrotor)");
    if (o->replay.empty() && o->N > 0) throw InputError("--N: only with --replay (scenario benches use --horizons)");
    return o->replay.empty() ? run_scenario_bench(*o, kinds) : run_replay(*o, kinds);
  };
}

}  // namespace lbmpc::cli
