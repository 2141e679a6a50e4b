// The bare-metal test program (docs/embedded.md, "A bare-metal Cortex-M4F", "A Cortex-M7 with a
// double-precision FPU"): on QEMU's mps2-an386 (Cortex-M4F) or mps2-an500 (Cortex-M7) it flies the
// loops of loops.hpp with the compile-time-sized solvers (the automatic one, FixedAutoSolver, and
// the interior point alone, FixedIpmSolver) at N = 5, 15, 30, in the firmware's scalar
// (firmware_config.hpp: float, or double on the M7), and fails (exit status 1) on
//   - any solve that does not end Solved,
//   - any u0 further than kTolerance x max(1, |u0|) from the host's double solve of the same step
//     (reference_N*.hpp, written by reference.cpp; kTolerance is 1e-3 in float, 1e-8 in double),
//   - any heap use (syscalls.cpp traps malloc), or any fault.
// Under `qemu-system-arm -icount shift=0` it also reports instructions per solve (SysTick around
// solve(), 40 instructions a tick, checked at start), the solver's sizeof and the stack each of its
// calls (setup, update, solve) takes.
// Two arguments (QEMU's -append) prove that the checks can fail: `check-heap-trap` calls malloc
// (the program must end with "heap use"), `check-wrong-answer` moves one host answer by 1e-2 (it
// must end with FAILED); both fly only N = 5.
// The automatic solver's steps handed over to the interior point are counted ("handed over"), and
// it flies the steps loop once more with its active set off (max_riccati_changes = 0), so that the
// hand-over runs on the board, its answers are checked and its stack is gauged (it must hand at
// least one step over).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>

#include "board.hpp"
#include "firmware_solvers.hpp"
#include "harness.hpp"
#include "loops.hpp"
#include "quad_N15.hpp"
#include "quad_N30.hpp"
#include "quad_N5.hpp"
#include "quad_N5_soft.hpp"
#include "reference_N15.hpp"
#include "reference_N30.hpp"
#include "reference_N5.hpp"
#include "reference_N5_soft.hpp"
#include "semihosting.hpp"

namespace {

using firmware::kInstructionsPerTick;
using firmware::Line;
using firmware::Loop;
using firmware::Scalar;
using Quad = firmware::QuadrotorLoop<Scalar>;

// On |u0 - u0 of the host| / max(1, |u0 of the host|). In float, 1e-3: 7 significant digits, the
// single-precision tolerances (1e-5 on the residuals) and a closed loop on the board's own float
// state. In double the board solves the host's problems in the host's arithmetic with the host's
// tolerances, so it must agree with the host's interior point to that solver's own accuracy,
// about 1e-8 relative on the quadrotor (IpmSettings): 1e-8, about 12 times the largest
// difference measured on the Cortex-M7 (8.6e-10, docs/embedded.md), and 10 times below the
// closest a float solve came (1.1e-7), so that a double build that lost digits somewhere fails.
constexpr double kTolerance = std::is_same_v<Scalar, float> ? 1e-3 : 1e-8;
constexpr int kMaxHorizon = 30;      // the longest horizon flown

// check-wrong-answer: added to the host's first u0 of the first loop
double g_reference_offset = 0;

using firmware::clock_counts_instructions;
using firmware::gauge_stack;
using firmware::handed_over;
using firmware::kAutomatic;
using firmware::StackUse;

struct LoopFigures {
  int steps = 0;
  int handed_over = 0;                // steps the automatic solver handed to the interior point
  // instructions per solve: the median, the largest after the first solve and the first (which
  // pays the factorisation of the loop's oracle and the first jump to its reference: setup's
  // work on a vehicle, done before the first period)
  std::uint32_t median = 0, max = 0, first = 0;
  double largest_difference = 0;      // of u0 against the host, relative to max(1, |u0|)
  int failures = 0;                   // solves not Solved, or u0 beyond tolerance
  StackUse stack;
};

std::uint32_t g_instructions[firmware::kMaxLoopSteps];

// An automatic solver with an interior point to hand steps over to.
template <class Solver>
constexpr bool kHandsOver = [] {
  if constexpr (kAutomatic<Solver>) return Solver::hand_over == lbmpc::embedded::HandOver::InteriorPoint;
  return false;
}();

// The settings of each solver in the firmware's scalar (firmware_solvers.hpp; whether a solve was
// handed over: harness.hpp). With `hand_over_all`, the automatic solver's active set is off
// (max_riccati_changes = 0): every step that has an active row goes to its interior point.
template <class Solver>
auto board_settings(const Solver*, bool hand_over_all) {
  if constexpr (kAutomatic<Solver>) {
    lbmpc::embedded::FixedAutoSettings settings = firmware::auto_settings();
    if (hand_over_all) settings.max_riccati_changes = 0;
    return settings;
  } else {
    return firmware::ipm_settings();
  }
}

// Flies `loop` with `solver` (set up again first: no warm start carries over between loops).
template <class Solver>
LoopFigures fly(Solver& solver, const lbmpc::embedded::ProblemView<Scalar>& problem, Loop loop, const double* reference,
                bool hand_over_all = false) {
  constexpr int n = Quad::n, m = Quad::m;
  LoopFigures figures;
  static_assert(Solver::max_horizon <= kMaxHorizon, "fly: xstar is too short for this horizon");
  const auto settings = board_settings(&solver, hand_over_all);
  if (const lbmpc::embedded::Check c =
          gauge_stack(figures.stack.setup, [&] { return solver.setup(problem, settings); });
      !c.ok()) {
    Line line;
    line << "setup failed: " << c.field << ": " << c.reason;
    line.end();
    figures.failures = 1;
    return figures;
  }
  static Scalar x[n], L[n * n], M[n * m], t[n], target[n], xstar[n * kMaxHorizon];
  Quad::initial_state(loop, x);
  figures.steps = firmware::loop_steps(loop);
  for (int k = 0; k < figures.steps; ++k) {
    Quad::disturb(loop, k, x);
    Quad::oracle(Quad::oracle_factor(loop, k), L, M, t);
    Quad::target(loop, k, target);
    for (int i = 0; i < problem.N; ++i)
      for (int r = 0; r < n; ++r) xstar[r + n * i] = target[r];
    const lbmpc::embedded::StepView<Scalar> step{x, L, M, t, xstar, nullptr};
    if (const lbmpc::embedded::Check c = gauge_stack(figures.stack.update, [&] { return solver.update(step); });
        !c.ok()) {
      ++figures.failures;
      Line line;
      line << "  step " << k << ": update failed: " << c.field << ": " << c.reason;
      line.end();
      figures.steps = k;
      break;
    }
    const lbmpc::SolveStatus status = gauge_stack(figures.stack.solve, [&] {
      const std::uint64_t start = firmware::ticks();
      const lbmpc::SolveStatus solved = solver.solve();
      g_instructions[k] = static_cast<std::uint32_t>((firmware::ticks() - start) * kInstructionsPerTick);
      return solved;
    });
    figures.handed_over += handed_over(solver);
    Scalar u[m];
    for (int i = 0; i < m; ++i) {
      u[i] = solver.solution().u(i, 0);
      const double expected = reference[m * k + i] + (k == 0 && i == 0 ? g_reference_offset : 0.0);
      const double difference = std::fabs(u[i] - expected) / std::max(1.0, std::fabs(expected));
      figures.largest_difference = std::max(figures.largest_difference, difference);
      if (!(difference <= kTolerance)) {
        ++figures.failures;
        Line line;
        line << "  step " << k << ": u0(" << i << ") = ";
        line.number(u[i]);
        line << ", host ";
        line.number(expected);
        line.end();
      }
    }
    if (status != lbmpc::SolveStatus::Solved) {
      ++figures.failures;
      Line line;
      line << "  step " << k << ": status " << static_cast<int>(status);
      line.end();
    }
    Quad::advance(problem.A, problem.B, problem.s, u, x);
  }
  if (figures.steps > 1) {
    figures.first = g_instructions[0];
    std::sort(g_instructions + 1, g_instructions + figures.steps);
    figures.max = g_instructions[figures.steps - 1];
    std::sort(g_instructions, g_instructions + figures.steps);
    figures.median = g_instructions[figures.steps / 2];
  }
  return figures;
}

// Runs the loops (kLoops, or kSoftLoops for a solver with soft rows) with a solver of type
// Solver, built in static storage (no destructor runs: a board's controller lives as long as the
// program).
template <class Solver>
int run(const char* name, const lbmpc::embedded::ProblemView<Scalar>& problem, const double* const* reference,
        bool soft = false) {
  alignas(Solver) static unsigned char storage[sizeof(Solver)];
  Solver& solver = *new (storage) Solver;
  int failures = 0;
  StackUse stack;
  const auto print = [&](const char* label, Loop loop, const LoopFigures& f) {
    Line line;
    line << "| " << label << " | " << problem.N << " | " << firmware::loop_name(loop) << " | " << f.steps << " | "
         << f.median << " | " << f.max << " | " << f.first << " | ";
    line.number(f.largest_difference, 2);
    line << " | " << f.handed_over << " | " << f.failures << " |";
    line.end();
  };
  const Loop* loops = soft ? firmware::kSoftLoops : firmware::kLoops;
  const int count = soft ? firmware::kSoftLoopCount : firmware::kLoopCount;
  for (int l = 0; l < count; ++l) {
    const Loop loop = loops[l];
    const LoopFigures f = fly(solver, problem, loop, reference[static_cast<int>(loop)]);
    failures += f.failures;
    stack.widen(f.stack);
    print(name, loop, f);
  }
  if (kHandsOver<Solver> && !soft) {
    // The loops above never hand over; the hand-over runs here, so that its answers are checked
    // and its stack (the interior point's solve inside the automatic solver's) is gauged.
    const LoopFigures f = fly(solver, problem, Loop::Steps, reference[static_cast<int>(Loop::Steps)], true);
    failures += f.failures + (f.handed_over == 0);
    stack.widen(f.stack);
    print("auto, every constrained step handed over", Loop::Steps, f);
  }
  Line line;
  line << "memory: " << name << " N = " << problem.N << ": sizeof " << sizeof(Solver)
       << " bytes; stack below the caller: setup " << stack.setup << ", update " << stack.update << ", solve "
       << stack.solve << " bytes (of " << firmware::stack_size() << ")";
  line.end();
  return failures;
}

}  // namespace

int main() {
  {
    Line line;
    line << "lbmpc on a bare-metal " << firmware::kCpu << " (QEMU " << firmware::kMachine << "), "
         << firmware::kScalarName << " solvers, loops of firmware/loops.hpp";
    line.end();
  }
  static char arguments[256];
  if (!firmware::command_line(arguments, sizeof arguments)) arguments[0] = '\0';
  const bool check_heap_trap = std::strstr(arguments, "check-heap-trap") != nullptr;
  const bool check_wrong_answer = std::strstr(arguments, "check-wrong-answer") != nullptr;
  if (check_heap_trap) {
    void* volatile memory = std::malloc(64);  // must not return
    firmware::write(memory ? "malloc returned memory: the heap trap did not fire\n" : "malloc returned null\n");
    return 1;
  }
  if (check_wrong_answer) g_reference_offset = 1e-2;
  if (!clock_counts_instructions()) {
    firmware::write("the clock does not count instructions: run QEMU with -icount shift=0\n");
    return 1;
  }
  firmware::write(
      "| solver | N | loop | steps | median instructions | max instructions after the first solve | first solve | "
      "largest u0 difference | handed over | failures |\n");
  firmware::write("|---|---|---|---|---|---|---|---|---|---|\n");
  int failures = 0;
  failures += run<firmware::AutoN5>("auto", quad_N5::problem, reference_N5::u0);
  failures += run<firmware::AutoLeanN5>("auto, no interior point", quad_N5::problem, reference_N5::u0);
  failures += run<firmware::IpmN5>("ipm", quad_N5::problem, reference_N5::u0);
  if (!check_wrong_answer) {
    failures += run<firmware::AutoN15>("auto", quad_N15::problem, reference_N15::u0);
    failures += run<firmware::IpmN15>("ipm", quad_N15::problem, reference_N15::u0);
    failures += run<firmware::AutoN30>("auto", quad_N30::problem, reference_N30::u0);
    failures += run<firmware::IpmN30>("ipm", quad_N30::problem, reference_N30::u0);
    // soft rows: the terminal rows soft, the loops with the gust (the hard problem turns infeasible)
    failures += run<firmware::AutoSoftN5>("auto, soft", quad_N5_soft::problem, reference_N5_soft::u0, true);
    failures += run<firmware::IpmSoftN5>("ipm, soft", quad_N5_soft::problem, reference_N5_soft::u0, true);
  }
  Line line;
  line << (failures ? "FAILED: " : "passed: ") << failures << " failures";
  line.end();
  return failures ? 1 : 0;
}
