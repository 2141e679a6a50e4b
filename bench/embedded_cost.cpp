// Machine-independent cost of the compile-time-sized solver (docs/embedded.md): solves one
// quadrotor QP `--solves` times from a cold start (same data, so every solve takes the same path)
// so that `valgrind --tool=callgrind --toggle-collect=...IpmCore*solve*` counts the instructions of
// solve() alone; also prints the iterations and the object sizes (static memory) per horizon.
// scripts/embedded_cost.sh runs it for the table.
//
//   lbmpc_embedded_cost N {double|float} {hover|left} SOLVES
//   lbmpc_embedded_cost sizes
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "embedded_cost_solvers.hpp"
#include "lbmpc/quadrotor.hpp"

namespace {

template <class Solver>
int run(int N, const lbmpc::IpmSettings& settings, bool left, int solves) {
  static Solver solver;  // hundreds of kilobytes: static, as on a board
  const lbmpc::Problem problem = lbmpc::quadrotor::problem(N);
  lbmpc::StepData step = lbmpc::StepData::zeros(problem.dims);
  lbmpc::quadrotor::set_constant_oracle(step);
  if (left) {  // from hover at 1 m, 1 m to the left: roll saturates (the steps scenario)
    step.x_hat = lbmpc::quadrotor::hover_state(-1.0);
    Eigen::VectorXd target = step.x_hat;
    target(4) = -1.0;
    step.set_constant_reference(target);
  } else {  // 2 m -> 1 m (the hover scenario): no constraint active
    step.x_hat = lbmpc::quadrotor::hover_state(-2.0);
    step.set_constant_reference(lbmpc::quadrotor::hover_state(-1.0));
  }
  if (!solver.setup(problem, settings).ok() || !solver.update(step).ok()) {
    std::fprintf(stderr, "setup failed\n");
    return 1;
  }
  int iterations = 0;
  for (int k = 0; k < solves; ++k) {
    if (solver.solve() != lbmpc::SolveStatus::Solved) {
      std::fprintf(stderr, "solve %d: not solved\n", k);
      return 1;
    }
    iterations = solver.info().iterations;
  }
  std::printf("N=%d iterations=%d u0=%.6f %.6f %.6f\n", N, iterations, solver.solution().u(0, 0),
              solver.solution().u(1, 0), solver.solution().u(2, 0));
  return 0;
}

template <int N>
void print_sizes() {
  std::printf("N=%d double_bytes=%zu float_bytes=%zu\n", N,
              sizeof(lbmpc::embedded::FixedIpmSolver<double, 10, 3, N, 20, 6, 36>),
              sizeof(lbmpc::embedded::FixedIpmSolver<float, 10, 3, N, 20, 6, 36>));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "sizes") == 0) {
    print_sizes<1>();
    print_sizes<5>();
    print_sizes<15>();
    print_sizes<30>();
    print_sizes<60>();
    return 0;
  }
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s N {double|float} {hover|left} SOLVES | %s sizes\n", argv[0], argv[0]);
    return 2;
  }
  const int N = std::atoi(argv[1]);
  const bool single = std::strcmp(argv[2], "float") == 0;
  const bool left = std::strcmp(argv[3], "left") == 0;
  const int solves = std::atoi(argv[4]);
  if (N < 1 || N > lbmpc::bench::kMaxHorizon || solves < 1) {
    std::fprintf(stderr, "N must be in 1..%d, SOLVES >= 1\n", lbmpc::bench::kMaxHorizon);
    return 2;
  }
  return single ? run<lbmpc::bench::FixedFloat>(N, lbmpc::IpmSettings::single_precision(), left, solves)
                : run<lbmpc::bench::FixedDouble>(N, lbmpc::IpmSettings{}, left, solves);
}
