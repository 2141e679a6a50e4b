#!/usr/bin/env bash
# Builds lbmpc with its tests (Release) and runs the whole suite: GoogleTest and pytest via ctest
# (C++, CLI, Python, examples, packaging), then the same suite under AddressSanitizer and
# UndefinedBehaviorSanitizer (scripts/sanitize.sh), then the libFuzzer targets for
# LBMPC_FUZZ_SECONDS (default 30) each (scripts/fuzz.sh). LBMPC_SKIP_SANITIZERS=1 and
# LBMPC_SKIP_FUZZ=1 leave those stages out (docs/testing.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build-tests -DCMAKE_BUILD_TYPE=Release -DLBMPC_BUILD_TESTS=ON >/dev/null
cmake --build build-tests -j2
ctest --test-dir build-tests --output-on-failure -j2
if [ "${LBMPC_SKIP_SANITIZERS:-0}" != 1 ]; then
  echo "== the suite under AddressSanitizer + UndefinedBehaviorSanitizer"
  bash scripts/sanitize.sh
fi
if [ "${LBMPC_SKIP_FUZZ:-0}" != 1 ]; then
  echo "== fuzzing the file readers"
  bash scripts/fuzz.sh
fi
