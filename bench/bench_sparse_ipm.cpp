// One solve of the sparse interior-point solver on the quadrotor per horizon, set-up outside the
// timed loop. Hover start (2 m, nothing active) and the "left" step (roll saturated).
#include <benchmark/benchmark.h>

#include "lbmpc/quadrotor.hpp"
#include "lbmpc/sparse_ipm.hpp"

namespace {

void solve_quadrotor(benchmark::State& state, bool left) {
  const int N = static_cast<int>(state.range(0));
  const lbmpc::Problem p = lbmpc::quadrotor::problem(N);
  lbmpc::StepData step = lbmpc::StepData::zeros(p.dims);
  lbmpc::quadrotor::set_constant_oracle(step);
  step.x_hat = lbmpc::quadrotor::hover_state(left ? -1.0 : -2.0);
  Eigen::VectorXd ref = lbmpc::quadrotor::hover_state(-1.0);
  if (left) ref(4) = -1.0;
  step.set_constant_reference(ref);
  lbmpc::SparseIpmSolver solver;
  if (!solver.setup(p).ok() || !solver.update(step).ok()) state.SkipWithError("setup failed");
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve());
  state.counters["iterations"] = solver.info().iterations;
  if (solver.info().status != lbmpc::SolveStatus::Solved) state.SkipWithError("not solved");
}

void BM_SparseIpm_Hover(benchmark::State& s) { solve_quadrotor(s, false); }
void BM_SparseIpm_Left(benchmark::State& s) { solve_quadrotor(s, true); }

BENCHMARK(BM_SparseIpm_Hover)->Arg(5)->Arg(10)->Arg(15)->Arg(30)->Arg(60)->Arg(120)->Arg(240)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SparseIpm_Left)->Arg(5)->Arg(10)->Arg(15)->Arg(30)->Arg(60)->Arg(120)->Arg(240)->Unit(benchmark::kMicrosecond);

}  // namespace
