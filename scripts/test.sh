#!/usr/bin/env bash
# Builds lbmpc with its tests (Release) and runs the whole suite: GoogleTest via ctest and the
# pytest tests of the CLI.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build-tests -DCMAKE_BUILD_TYPE=Release -DLBMPC_BUILD_TESTS=ON >/dev/null
cmake --build build-tests -j2
ctest --test-dir build-tests --output-on-failure -j2
