#!/usr/bin/env bash
# Builds lbmpc (Release) and runs the main job: the paper's hover closed loop (2 m -> 1 m) on the
# built-in quadrotor, N = 30, 1000 steps. Extra arguments go to `lbmpc scenario hover`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DLBMPC_BUILD_TESTS=OFF >/dev/null
cmake --build build -j2 --target lbmpc_cli  # the CLI and the library it needs (not the core, Python or tests)
./build/lbmpc scenario hover --N 30 --steps 1000 "$@"
