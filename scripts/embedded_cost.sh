#!/usr/bin/env bash
# Machine-independent cost of the embeddable solver (docs/embedded.md): instructions per solve()
# counted by callgrind for the quadrotor at N = 5, 15, 30, 60 in double and float (hover: no
# constraint active; left: the 1 m step of the steps scenario, roll saturated), the static memory
# of the compile-time-sized solver per horizon, and the code size. Prints markdown tables.
# Builds in build-embedded-cost/ (Release, -O3, no -march=native).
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
echo "## Static memory of FixedIpmSolver<S, 10, 3, N, 20, 6, 36> (bytes, sizeof)"
echo
echo "| capacity N | double | float |"
echo "|---|---|---|"
"$program" sizes | sed -n 's/N=\([0-9]*\) double_bytes=\([0-9]*\) float_bytes=\([0-9]*\)/| \1 | \2 | \3 |/p'

echo
echo "## Code size (text bytes, size -t)"
echo
objects="$build/bench/CMakeFiles/lbmpc_embedded_cost_cores.dir"
for s in double float; do
  text=$(size -t "$objects/embedded_cost_$s.cpp.o" | tail -1 | awk '{print $1}')
  echo "- one compile-time-sized core in $s (solve, Riccati, setup/update; \`embedded_cost_$s.cpp.o\`): $text"
done
echo "- liblbmpc_core.a (SparseIpmSolver: double and float, 10 x 3 and dynamic sizes, with validation): $(size -t "$build/liblbmpc_core.a" | tail -1 | awk '{print $1}')"
echo
echo "Compiler: $(c++ --version | head -1); flags: -O3 -DNDEBUG (CMake Release), -fno-exceptions -fno-rtti."
