#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ with clang in build-fuzz/ and runs each for
# LBMPC_FUZZ_SECONDS (default 30; all three at once) from a copy of the seed corpus
# (docs/testing.md). Exits non-zero if any fuzzer finds a crash, hang, leak, sanitizer report or
# excessive allocation; the input is saved in build-fuzz/artifacts/ (copy it to
# tests/fuzz/regressions/ once understood).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${LBMPC_FUZZ_SECONDS:-30}"

# clang and its libFuzzer runtime, only if missing. Debian's default-version packages: clang ->
# clang-14, libclang-rt-dev -> libclang-rt-14-dev (libclang_rt.fuzzer-x86_64.a) on bookworm.
bash scripts/install-deps.sh  # the library's own build dependencies
bash scripts/install-deps.sh clang libclang-rt-dev

CC=clang CXX=clang++ cmake -S tests/fuzz -B build-fuzz >/dev/null
cmake --build build-fuzz -j2

mkdir -p build-fuzz/artifacts
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# The three run side by side (each one process, single-threaded; the machine has 2 cores): the
# stage takes LBMPC_FUZZ_SECONDS once instead of three times, each fuzzer with about 2/3 of a core.
kinds=(problem step bin)
targets=()
pids=()
for kind in "${kinds[@]}"; do
  target="fuzz_${kind}"
  [ "$kind" = bin ] || target="fuzz_${kind}_json"
  targets+=("$target")
  # The fuzzer adds inputs to its corpus directory: work on a copy, never on the seeds.
  cp -r "tests/fuzz/corpus/$kind" "$work/$kind"
  echo "== $target for ${seconds}s"
  "build-fuzz/$target" "$work/$kind" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -max_len=8192 -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/${kind}-" \
    >"build-fuzz/$target.log" 2>&1 &
  pids+=($!)
done
failed=()
for i in "${!targets[@]}"; do
  target="${targets[$i]}"
  if ! wait "${pids[$i]}"; then
    failed+=("$target")
    grep -E "ERROR|SUMMARY|Test unit written" "build-fuzz/$target.log" || tail -20 "build-fuzz/$target.log"
  fi
  echo "== $target"
  grep -E "^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)" "build-fuzz/$target.log" || true
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzzers that found a problem: ${failed[*]} (logs build-fuzz/*.log, inputs build-fuzz/artifacts/)" >&2
  exit 1
fi
echo "no findings"
