#!/usr/bin/env bash
# Machine-independent cost of the embeddable solvers (docs/embedded.md): instructions per solve()
# counted by callgrind for the quadrotor at N = 5, 15, 30, 60 in double and float (hover: no
# constraint active; left: the 1 m step of the steps scenario, roll saturated); instructions per
# solve over the closed loops of the bare-metal test (firmware/loops.hpp) for the automatic and
# the interior-point solvers; the core's automatic solver against AutoSolver in wall-clock time
# (pinned to CPU 1 when taskset is there); the static memory per horizon, and the code size.
# Prints markdown tables. Builds in build-embedded-cost/ (Release, -O3, no -march=native).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/install-deps.sh valgrind
build=build-embedded-cost
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DLBMPC_BUILD_BENCHMARKS=ON -DLBMPC_BUILD_TESTS=OFF \
  -DLBMPC_BUILD_PYTHON=OFF -DLBMPC_BUILD_CLI=OFF >/dev/null
cmake --build "$build" -j2 --target lbmpc_embedded_cost lbmpc_core
program="$build/bench/lbmpc_embedded_cost"
solves=10
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "## Instructions per solve (callgrind, $solves cold solves of the same QP each)"
echo
echo "| N | precision | hover: iterations | hover: instructions/solve | left: iterations | left: instructions/solve | left: instructions/iteration |"
echo "|---|---|---|---|---|---|---|"
for N in 5 15 30 60; do
  for precision in double float; do
    row="| $N | $precision"
    for case in hover left; do
      out="$work/callgrind.$N.$precision.$case"
      iterations=$(valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='*IpmCore*::solve()' \
        "$program" "$N" "$precision" "$case" "$solves" 2>/dev/null | sed -n 's/.*iterations=\([0-9]*\).*/\1/p')
      total=$(callgrind_annotate "$out" 2>/dev/null | sed -n 's/^ *\([0-9,]*\) .*PROGRAM TOTALS.*/\1/p' | tr -d ,)
      per_solve=$((total / solves))
      row="$row | $iterations | $per_solve"
      [ "$case" = left ] && row="$row | $((per_solve / iterations))"
    done
    echo "$row |"
  done
done

echo
echo "## Instructions per solve over the closed loops (callgrind, mean over the loop's solves)"
echo
echo "| N | precision | loop | solves | auto: instructions/solve | auto: handed over | ipm: instructions/solve |"
echo "|---|---|---|---|---|---|---|"
for N in 5 15 30; do
  for precision in double float; do
    for loop in hover steps hover-varying; do
      row="| $N | $precision | $loop"
      for solver in auto ipm; do
        out="$work/callgrind.loop.$N.$precision.$loop.$solver"
        summary=$(valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='*measured_solve*' \
          "$program" loop "$solver" "$precision" "$loop" "$N" 2>/dev/null)
        solves=$(echo "$summary" | sed -n 's/.*solves=\([0-9]*\).*/\1/p')
        total=$(callgrind_annotate "$out" 2>/dev/null | sed -n 's/^ *\([0-9,]*\) .*PROGRAM TOTALS.*/\1/p' | tr -d ,)
        if [ "$solver" = auto ]; then
          row="$row | $solves | $((total / solves)) | $(echo "$summary" | sed -n 's/.*handed_over=\([0-9]*\).*/\1/p')"
        else
          row="$row | $((total / solves))"
        fi
      done
      echo "$row |"
    done
  done
done

echo
echo "## The core's automatic solver (FixedAutoSolver, double) against AutoSolver, wall clock"
echo
pin=()
command -v taskset >/dev/null && pin=(taskset -c 1)
for N in 5 15 30; do
  "${pin[@]}" "$program" timing "$N" 20 | { [ "$N" = 5 ] && cat || tail -n +3; }
done
echo
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); ${pin[*]:-not pinned}."

echo
echo "## Static memory of the compile-time-sized solvers <S, 10, 3, N, 20, 6, 36> (bytes, sizeof)"
echo
echo "(FixedAutoSolver measured up to N = 30: at 60 its default working set's factor exceeds Eigen's 128 KB"
echo "limit for a matrix inside an object.)"
echo
echo "| capacity N | FixedIpmSolver double | float | FixedAutoSolver double | float |"
echo "|---|---|---|---|---|"
"$program" sizes | sed -n 's/N=\([0-9]*\) double_bytes=\([0-9]*\) float_bytes=\([0-9]*\) auto_double_bytes=\([0-9]*\) auto_float_bytes=\([0-9]*\)/| \1 | \2 | \3 | \4 | \5 |/p' | sed 's/| 0 | 0 |$/| - | - |/'

echo
echo "## Code size (text bytes, size -t)"
echo
objects="$build/bench/CMakeFiles/lbmpc_embedded_cost_cores.dir"
for s in double float; do
  text=$(size -t "$objects/embedded_cost_$s.cpp.o" | tail -1 | awk '{print $1}')
  echo "- the compile-time-sized interior point and Riccati paths in $s (solve, Riccati, active set, setup/update; \`embedded_cost_$s.cpp.o\`): $text"
done
echo "- liblbmpc_core.a (SparseIpmSolver: double and float, 10 x 3 and dynamic sizes, with validation; AutoSolver's Riccati paths in double): $(size -t "$build/liblbmpc_core.a" | tail -1 | awk '{print $1}')"
echo
echo "Compiler: $(c++ --version | head -1); flags: -O3 -DNDEBUG (CMake Release), -fno-exceptions -fno-rtti."
