#pragma once
// What a bare-metal test program needs around a solver (main.cpp, system_main.cpp): the check that
// the clock counts instructions, the stack gauge of a call, and (system_main.cpp's, in float) the
// settings and hand-over of either fixed-size solver.
#include <algorithm>
#include <cstdint>

#include "board.hpp"
#include "lbmpc/embedded/fixed_auto_solver.hpp"
#include "semihosting.hpp"

namespace firmware {

// A loop of 2 instructions per round, 2 million instructions: its ticks prove the clock counts
// instructions (QEMU run without -icount shift=0 gives some other ratio).
inline bool clock_counts_instructions() {
  const std::uint64_t start = ticks();
  int rounds = 1000000;
  asm volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(rounds));
  const std::uint64_t end = ticks();
  const std::uint64_t instructions = (end - start) * kInstructionsPerTick;
  Line line;
  line << "clock: 2000000 instructions counted as " << instructions << " (ticks " << start << " to " << end << ")";
  line.end();
  return instructions > 1990000 && instructions < 2010000;
}

// The stack that each of the solver's calls takes below its caller's frame (bytes, largest over
// the calls made): the solver's RAM is its sizeof plus the largest of the three.
struct StackUse {
  std::uint32_t setup = 0, update = 0, solve = 0;
  void widen(const StackUse& other) {
    setup = std::max(setup, other.setup);
    update = std::max(update, other.update);
    solve = std::max(solve, other.solve);
  }
};

// Makes `call` on a freshly painted stack and widens `worst` to what it used below the stack
// pointer of the call site (the lowest word that lost the paint).
template <class Call>
auto gauge_stack(std::uint32_t& worst, Call&& call) {
  paint_stack();
  const std::uint32_t depth = stack_depth();
  const auto result = call();
  worst = std::max(worst, stack_used() - depth);
  return result;
}

template <class Solver>
constexpr bool kAutomatic = requires(const Solver& s) { s.last_path(); };

// The float settings of each solver. With `hand_over_all`, the automatic solver's active set is
// off (max_riccati_changes = 0): every step that has an active row goes to its interior point.
template <class Solver>
auto float_settings(bool hand_over_all) {
  if constexpr (kAutomatic<Solver>) {
    lbmpc::embedded::FixedAutoSettings settings = lbmpc::embedded::FixedAutoSettings::single_precision();
    if (hand_over_all) settings.max_riccati_changes = 0;
    return settings;
  } else {
    return lbmpc::IpmSettings::single_precision();
  }
}
// Whether the last solve was handed over to the interior point.
template <class Solver>
bool handed_over(const Solver& solver) {
  if constexpr (kAutomatic<Solver>)
    return solver.last_path() == lbmpc::embedded::FixedAutoPath::InteriorPoint;
  else
    return false;
}

}  // namespace firmware
