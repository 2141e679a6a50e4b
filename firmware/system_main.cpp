// The bare-metal test of a designed system (docs/embedded.md, "Any designed system on board"): on
// QEMU's mps2-an386 it flies the loops of system_loops.hpp on the system's problem
// (generated/system_problem.hpp, exported from the problem lbmpc_firmware_reference system
// designed from LBMPC_FIRMWARE_SYSTEM, by default the 4-mass chain of examples/systems) with the
// compile-time-sized float solvers at the system's horizon (FixedAutoSolver and FixedIpmSolver,
// system_solvers.hpp), and fails (exit status 1) on
//   - any solve that does not end Solved,
//   - any u0 further than 1e-3 x max(1, |u0|) from the host's double solve of the same step
//     (generated/system_reference.hpp),
//   - any heap use (syscalls.cpp traps malloc), or any fault.
// It reports instructions per solve (median, max), the solvers' sizeof and the stack each of
// their calls takes (harness.hpp), as main.cpp does for the quadrotor. The automatic solver also
// flies the targets loop with its active set off, so that the hand-over runs and is checked (it
// must hand at least one step over). `check-wrong-answer` (QEMU's -append) moves one host answer
// by 1e-2 and flies the first loop only: the program must end with FAILED.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>

#include "harness.hpp"
#include "system_reference.hpp"
#include "system_solvers.hpp"

namespace {

using firmware::Line;
using firmware::SystemLoop;
namespace sys = system_problem;
constexpr int n = sys::n, m = sys::m;

constexpr double kTolerance = 1e-3;  // on |u0 - u0 of the host| / max(1, |u0 of the host|)
static_assert(system_reference::loop.n == n && system_reference::loop.m == m,
              "system_reference.hpp and system_problem.hpp are of different systems");

// check-wrong-answer: added to the host's first u0 of the first loop
double g_reference_offset = 0;

struct LoopFigures {
  int steps = 0;
  int handed_over = 0;                // steps the automatic solver handed to the interior point
  std::uint32_t median = 0, max = 0;  // instructions per solve
  double largest_difference = 0;      // of u0 against the host, relative to max(1, |u0|)
  int failures = 0;                   // solves not Solved, or u0 beyond tolerance
  firmware::StackUse stack;
};

std::uint32_t g_instructions[system_reference::loop.steps];

// Flies `loop` with `solver` (set up again first: no warm start carries over between loops).
template <class Solver>
LoopFigures fly(Solver& solver, SystemLoop loop, bool hand_over_all = false) {
  const firmware::SystemLoopData& d = system_reference::loop;
  const double* reference = system_reference::u0[static_cast<int>(loop)];
  LoopFigures figures;
  if (const lbmpc::embedded::Check c = firmware::gauge_stack(
          figures.stack.setup, [&] { return solver.setup(sys::problem, firmware::float_settings<Solver>(hand_over_all)); });
      !c.ok()) {
    Line line;
    line << "setup failed: " << c.field << ": " << c.reason;
    line.end();
    figures.failures = 1;
    return figures;
  }
  static float x[n], L[n * n], M[n * m], t[n], xstar[n * sys::N];
  for (int i = 0; i < n; ++i) x[i] = float(d.x0[i]);
  figures.steps = d.steps;
  for (int k = 0; k < d.steps; ++k) {
    firmware::system_oracle(d, loop, k, L, M, t);
    const double* target = firmware::system_target(d, k);
    for (int i = 0; i < sys::N; ++i)
      for (int r = 0; r < n; ++r) xstar[r + n * i] = float(target[r]);
    const lbmpc::embedded::StepView<float> step{x, L, M, t, xstar, nullptr};
    if (const lbmpc::embedded::Check c =
            firmware::gauge_stack(figures.stack.update, [&] { return solver.update(step); });
        !c.ok()) {
      ++figures.failures;
      Line line;
      line << "  step " << k << ": update failed: " << c.field << ": " << c.reason;
      line.end();
      figures.steps = k;
      break;
    }
    const lbmpc::SolveStatus status = firmware::gauge_stack(figures.stack.solve, [&] {
      const std::uint64_t start = firmware::ticks();
      const lbmpc::SolveStatus solved = solver.solve();
      g_instructions[k] = static_cast<std::uint32_t>((firmware::ticks() - start) * firmware::kInstructionsPerTick);
      return solved;
    });
    figures.handed_over += firmware::handed_over(solver);
    float u[m];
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
    firmware::system_advance(n, m, sys::A, sys::B, sys::s, u, x);
  }
  if (figures.steps > 0) {
    std::sort(g_instructions, g_instructions + figures.steps);
    figures.median = g_instructions[figures.steps / 2];
    figures.max = g_instructions[figures.steps - 1];
  }
  return figures;
}

// Flies the loops (only the first with `first_only`) with a solver of type Solver, built in static
// storage (no destructor runs: a board's controller lives as long as the program).
template <class Solver>
int run(const char* name, bool first_only) {
  alignas(Solver) static unsigned char storage[sizeof(Solver)];
  Solver& solver = *new (storage) Solver;
  int failures = 0;
  firmware::StackUse stack;
  const auto print = [&](const char* label, SystemLoop loop, const LoopFigures& f) {
    Line line;
    line << "| " << system_reference::name << " | " << label << " | " << sys::N << " | "
         << firmware::system_loop_name(loop) << " | " << f.steps << " | " << f.median << " | " << f.max << " | ";
    line.number(f.largest_difference, 2);
    line << " | " << f.handed_over << " | " << f.failures << " |";
    line.end();
  };
  for (SystemLoop loop : firmware::kSystemLoops) {
    const LoopFigures f = fly(solver, loop);
    failures += f.failures;
    stack.widen(f.stack);
    print(name, loop, f);
    if (first_only) return failures;
  }
  if constexpr (firmware::kAutomatic<Solver>) {
    // The loops above may never hand over; the hand-over runs here, so that its answers are
    // checked and its stack (the interior point's solve inside the automatic solver's) is gauged.
    const LoopFigures f = fly(solver, SystemLoop::Targets, true);
    failures += f.failures + (f.handed_over == 0);
    stack.widen(f.stack);
    print("auto, hand-over forced", SystemLoop::Targets, f);
  }
  Line line;
  line << "memory: " << system_reference::name << " " << name << " N = " << sys::N << ": sizeof " << sizeof(Solver)
       << " bytes; stack below the caller: setup " << stack.setup << ", update " << stack.update << ", solve "
       << stack.solve << " bytes (of " << firmware::stack_size() << ")";
  line.end();
  return failures;
}

}  // namespace

int main() {
  {
    Line line;
    line << "lbmpc on a bare-metal Cortex-M4F (QEMU mps2-an386), float solvers, system " << system_reference::name
         << ": n = " << n << ", m = " << m << ", N = " << sys::N << ", " << sys::max_lx << " + " << sys::max_lu
         << " rows per stage, " << sys::lt << " terminal rows, " << sys::soft_rows << " soft";
    line.end();
  }
  static char arguments[256];
  if (!firmware::command_line(arguments, sizeof arguments)) arguments[0] = '\0';
  const bool check_wrong_answer = std::strstr(arguments, "check-wrong-answer") != nullptr;
  if (check_wrong_answer) g_reference_offset = 1e-2;
  if (!firmware::clock_counts_instructions()) {
    firmware::write("the clock does not count instructions: run QEMU with -icount shift=0\n");
    return 1;
  }
  firmware::write(
      "| system | solver | N | loop | steps | median instructions | max instructions | largest u0 difference | "
      "handed over | failures |\n");
  firmware::write("|---|---|---|---|---|---|---|---|---|---|\n");
  int failures = run<firmware::SystemAuto>("auto", check_wrong_answer);
  if (!check_wrong_answer) failures += run<firmware::SystemIpm>("ipm", false);
  Line line;
  line << (failures ? "FAILED: " : "passed: ") << failures << " failures";
  line.end();
  return failures ? 1 : 0;
}
