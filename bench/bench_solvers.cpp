// One solve per solver and horizon on the quadrotor, set-up outside the timed loop. Each timed
// iteration updates to a step whose oracle differs from the previous one (two oracles alternate)
// and solves cold, so no solver can reuse a factorisation or a working set: the cost of one
// control step of real LBMPC, where the oracle is re-estimated every step. Cases: hover start
// (2 m, nothing active) and the "left" step (roll saturated, about ten active rows).
#include <benchmark/benchmark.h>

#include <memory>

#include "lbmpc/quadrotor.hpp"
#include "lbmpc/solver.hpp"

namespace {

void solve_quadrotor(benchmark::State& state, lbmpc::SolverKind kind, bool left) {
  const int N = static_cast<int>(state.range(0));
  const lbmpc::Problem p = lbmpc::quadrotor::problem(N);
  lbmpc::StepData steps[2] = {lbmpc::StepData::zeros(p.dims), lbmpc::StepData::zeros(p.dims)};
  Eigen::VectorXd ref = lbmpc::quadrotor::hover_state(-1.0);
  if (left) ref(4) = -1.0;
  for (int i = 0; i < 2; ++i) {
    lbmpc::quadrotor::set_constant_oracle(steps[i], i == 0 ? 1.0 : 1.1);
    steps[i].x_hat = lbmpc::quadrotor::hover_state(left ? -1.0 : -2.0);
    steps[i].set_constant_reference(ref);
  }
  lbmpc::SolverOptions options;
  options.kind = kind;
  options.ipm.warm_start = lbmpc::WarmStart::Cold;
  options.active_set.warm_start = lbmpc::ActiveSetWarmStart::Cold;
  std::unique_ptr<lbmpc::QpSolver> solver;
  if (!lbmpc::make_solver(p, options, solver).ok()) {
    state.SkipWithError("setup failed");
    return;
  }
  int k = 0;
  for (auto _ : state) {
    if (!solver->update(steps[k++ % 2]).ok()) state.SkipWithError("update failed");
    benchmark::DoNotOptimize(solver->solve());
  }
  state.counters["iterations"] = solver->info().iterations;
  if (solver->info().status != lbmpc::SolveStatus::Solved) state.SkipWithError("not solved");
}

using lbmpc::SolverKind;
void BM_SparseIpm_Hover(benchmark::State& s) { solve_quadrotor(s, SolverKind::SparseIpm, false); }
void BM_SparseIpm_Left(benchmark::State& s) { solve_quadrotor(s, SolverKind::SparseIpm, true); }
void BM_DenseActiveSet_Hover(benchmark::State& s) { solve_quadrotor(s, SolverKind::DenseActiveSet, false); }
void BM_DenseActiveSet_Left(benchmark::State& s) { solve_quadrotor(s, SolverKind::DenseActiveSet, true); }

// The paper's horizons.
void horizons(benchmark::internal::Benchmark* b) {
  for (int N : {5, 10, 15, 30, 60, 120, 240}) b->Arg(N);
  b->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_SparseIpm_Hover)->Apply(horizons);
BENCHMARK(BM_SparseIpm_Left)->Apply(horizons);
BENCHMARK(BM_DenseActiveSet_Hover)->Apply(horizons);
BENCHMARK(BM_DenseActiveSet_Left)->Apply(horizons);

}  // namespace
