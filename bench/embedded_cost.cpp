// Machine-independent cost of the compile-time-sized solvers (docs/embedded.md): solves one
// quadrotor QP `--solves` times from a cold start (same data, so every solve takes the same path)
// so that `valgrind --tool=callgrind --toggle-collect=...IpmCore*solve*` counts the instructions of
// solve() alone; also prints the iterations and the object sizes (static memory) per horizon.
// `loop` flies a closed loop of the bare-metal test (firmware/loops.hpp) with the automatic or the
// interior-point solver, for callgrind over a loop's solves (`--toggle-collect='*measured_solve*'`).
// `timing` times the automatic solver of the core (FixedAutoSolver, double) against AutoSolver on
// those loops, the two interleaved step by step, and prints medians and p99 per solve.
// scripts/embedded_cost.sh runs it for the tables.
//
//   lbmpc_embedded_cost N {double|float} {hover|left} SOLVES
//   lbmpc_embedded_cost loop {auto|ipm} {double|float} {hover|steps|hover-varying} N
//   lbmpc_embedded_cost timing N ROUNDS
//   lbmpc_embedded_cost sizes
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "embedded_cost_solvers.hpp"
#include "lbmpc/auto_solver.hpp"
#include "lbmpc/quadrotor.hpp"
#include "loops.hpp"

namespace {

template <class Solver>
int run(int N, lbmpc::IpmSettings settings, bool left, int solves) {
  settings.warm_start = lbmpc::WarmStart::Cold;  // each solve of the same QP from scratch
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

// One step of a firmware loop: the step data of step k at state x.
struct LoopStep {
  using Quad = firmware::QuadrotorLoop<double>;
  lbmpc::StepData step;
  explicit LoopStep(const lbmpc::Problem& p) : step(lbmpc::StepData::zeros(p.dims)) {}
  void set(firmware::Loop loop, int k, const Eigen::VectorXd& x) {
    Quad::oracle(Quad::oracle_factor(loop, k), step.L.data(), step.M.data(), step.t.data());
    Eigen::VectorXd target(Quad::n);
    Quad::target(loop, k, target.data());
    step.set_constant_reference(target);
    step.x_hat = x;
  }
};

bool parse_loop(const char* name, firmware::Loop& loop) {
  for (firmware::Loop l : firmware::kLoops)
    if (std::strcmp(name, firmware::loop_name(l)) == 0) {
      loop = l;
      return true;
    }
  return false;
}

// solve() of a fixed solver as a function of its own, so that callgrind can collect exactly it
// (`--toggle-collect='*measured_solve*'`): the solvers' solve() is inline.
template <class Solver>
__attribute__((noinline)) lbmpc::SolveStatus measured_solve(Solver& solver) {
  return solver.solve();
}

// Flies `loop` once with the fixed solver (its own answers drive the plant).
template <class Solver, class Settings>
int fly(int N, firmware::Loop loop, const Settings& settings) {
  static Solver solver;
  const lbmpc::Problem problem = lbmpc::quadrotor::problem(N);
  LoopStep data(problem);
  Eigen::VectorXd x(10);
  LoopStep::Quad::initial_state(loop, x.data());
  if (!solver.setup(problem, settings).ok()) return std::fprintf(stderr, "setup failed\n"), 1;
  int handed_over = 0;
  const int steps = firmware::loop_steps(loop);
  for (int k = 0; k < steps; ++k) {
    data.set(loop, k, x);
    if (!solver.update(data.step).ok() || measured_solve(solver) != lbmpc::SolveStatus::Solved)
      return std::fprintf(stderr, "step %d: not solved\n", k), 1;
    if constexpr (requires { solver.last_path(); })
      handed_over += solver.last_path() == lbmpc::embedded::FixedAutoPath::InteriorPoint;
    const Eigen::Vector3d u = solver.solution().u.col(0).template cast<double>();
    x = problem.A * x + problem.B * u + problem.s;
  }
  std::printf("N=%d loop=%s solves=%d handed_over=%d\n", N, firmware::loop_name(loop), steps, handed_over);
  return 0;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// AutoSolver and the core's FixedAutoSolver in double on each loop, `rounds` times: each step is
// solved by both (the host's answer drives the plant), each solve timed on its own.
int timing(int N, int rounds) {
  static lbmpc::bench::FixedAutoDouble fixed;
  const lbmpc::Problem problem = lbmpc::quadrotor::problem(N);
  lbmpc::SolverOptions options;
  options.kind = lbmpc::SolverKind::Auto;
  std::printf("| N | loop | solves | AutoSolver median ns | p99 ns | FixedAutoSolver<double> median ns | p99 ns | "
              "median ratio | largest u0 difference |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (firmware::Loop loop : firmware::kLoops) {
    std::vector<double> host_ns, fixed_ns;
    double largest = 0;
    for (int round = 0; round < rounds; ++round) {
      lbmpc::AutoSolver host;
      if (!host.setup(problem, options).ok() || !fixed.setup(problem).ok()) return 1;
      LoopStep data(problem);
      Eigen::VectorXd x(10);
      LoopStep::Quad::initial_state(loop, x.data());
      for (int k = 0; k < firmware::loop_steps(loop); ++k) {
        data.set(loop, k, x);
        if (!host.update(data.step).ok() || !fixed.update(data.step).ok()) return 1;
        // alternate which runs first, so that neither always finds the caches warm
        for (int which = 0; which < 2; ++which) {
          const bool run_host = (which == 0) == (k % 2 == 0);
          const auto start = std::chrono::steady_clock::now();
          const lbmpc::SolveStatus status = run_host ? host.solve() : fixed.solve();
          const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
          if (status != lbmpc::SolveStatus::Solved) return std::fprintf(stderr, "step %d: not solved\n", k), 1;
          (run_host ? host_ns : fixed_ns).push_back(ns);
        }
        const Eigen::Vector3d u = host.solution().u.col(0);
        const double difference = (fixed.solution().u.col(0) - u).cwiseAbs().maxCoeff();
        largest = std::max(largest, difference / std::max(1.0, u.cwiseAbs().maxCoeff()));
        x = problem.A * x + problem.B * u + problem.s;
      }
    }
    const double hm = percentile(host_ns, 0.5), fm = percentile(fixed_ns, 0.5);
    std::printf("| %d | %s | %zu | %.0f | %.0f | %.0f | %.0f | %.3f | %.1e |\n", N, firmware::loop_name(loop),
                host_ns.size(), hm, percentile(host_ns, 0.99), fm, percentile(fixed_ns, 0.99), fm / hm, largest);
  }
  return 0;
}

template <int N>
void print_sizes() {
  std::size_t auto_double = 0, auto_float = 0;  // 0: not measured (see kMaxAutoHorizon)
  if constexpr (N <= lbmpc::bench::kMaxAutoHorizon) {
    auto_double = sizeof(lbmpc::embedded::FixedAutoSolver<double, 10, 3, N, 20, 6, 36>);
    auto_float = sizeof(lbmpc::embedded::FixedAutoSolver<float, 10, 3, N, 20, 6, 36>);
  }
  std::printf("N=%d double_bytes=%zu float_bytes=%zu auto_double_bytes=%zu auto_float_bytes=%zu\n", N,
              sizeof(lbmpc::embedded::FixedIpmSolver<double, 10, 3, N, 20, 6, 36>),
              sizeof(lbmpc::embedded::FixedIpmSolver<float, 10, 3, N, 20, 6, 36>), auto_double, auto_float);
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
  if (argc == 4 && std::strcmp(argv[1], "timing") == 0) {
    const int N = std::atoi(argv[2]), rounds = std::atoi(argv[3]);
    if (N < 1 || N > lbmpc::bench::kMaxAutoHorizon || rounds < 1)
      return std::fprintf(stderr, "N in 1..30, ROUNDS >= 1\n"), 2;
    return timing(N, rounds);
  }
  if (argc == 6 && std::strcmp(argv[1], "loop") == 0) {
    firmware::Loop loop{};
    const int N = std::atoi(argv[5]);
    const bool automatic = std::strcmp(argv[2], "auto") == 0, single = std::strcmp(argv[3], "float") == 0;
    if (!parse_loop(argv[4], loop) || N < 1 || N > lbmpc::bench::kMaxAutoHorizon)
      return std::fprintf(stderr, "loop: unknown loop or N out of 1..30\n"), 2;
    using lbmpc::embedded::FixedAutoSettings;
    if (automatic)
      return single ? fly<lbmpc::bench::FixedAutoFloat>(N, loop, FixedAutoSettings::single_precision())
                    : fly<lbmpc::bench::FixedAutoDouble>(N, loop, FixedAutoSettings{});
    return single ? fly<lbmpc::bench::FixedFloat>(N, loop, lbmpc::IpmSettings::single_precision())
                  : fly<lbmpc::bench::FixedDouble>(N, loop, lbmpc::IpmSettings{});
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
