#pragma once
// Benchmark reports: results.json, solves.csv, table.md and the plots (scripts/plot_bench.py).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lbmpc/scenario.hpp"

namespace lbmpc::cli {

/// A solver not run at a horizon, and why.
struct Skipped {
  SolverKind solver;
  int N;
  std::string reason;
};

/// What the benchmark ran, for the report headers.
struct BenchMeta {
  std::string scenario, oracle;  ///< "replay", "recorded" for a replay
  int steps = 0;                 ///< steps per horizon (a replay: the records)
  double deadline_us = 25000;    ///< drawn in the plots
  std::string replay;            ///< the record file's name of `bench --replay`; empty otherwise
};

/// {"compiler", "flags", "build_type", "version"} of the library build.
nlohmann::ordered_json build_json();
/// {"cpu", "logical_cores", "os"} of this machine.
nlohmann::ordered_json machine_json();
/// The statistics of one run (no per-step data).
nlohmann::ordered_json result_json(const ScenarioResult& r);

/// "auto paths: unconstrained U, Riccati active set A, handed over H (of S steps)\n" for the
/// text reports of a loop flown by auto.
std::string auto_paths_text(int unconstrained, int riccati_active_set, int handed_over, int steps);
/// "fallbacks F, softened S (largest slack X), state violations V (worst W), tracking cost T": what
/// the controller applied and what the loop gave up (soft rows: docs/problem.md).
std::string soft_text(const ScenarioResult& result);

void write_results_json(const std::string& path, const BenchMeta& meta, const std::vector<ScenarioResult>& results,
                        const std::vector<Skipped>& skipped);
/// One row per solve; `step_numbers`, when not empty, gives the step column (a replay's recorded
/// k), else it is the index of the solve.
void write_solves_csv(const std::string& path, const std::vector<ScenarioResult>& results,
                      const std::vector<int>& step_numbers = {});
/// Markdown tables shaped like the paper's Tables I and II: rows N, one column per solver.
std::string markdown_tables(const BenchMeta& meta, const std::vector<ScenarioResult>& results,
                            const std::vector<Skipped>& skipped);
/// Runs the Python script `name` (from $`env_override`, the install's share/lbmpc, or the source
/// tree's scripts/) with Debian's python3; returns its exit status (-1: no script or python3).
int run_script(const std::string& name, const char* env_override, const std::vector<std::string>& args);
/// Runs the plot script on `dir`; returns its exit status (-1 when no script or python3 was found).
int run_plot_script(const std::string& dir, double deadline_us);

}  // namespace lbmpc::cli
