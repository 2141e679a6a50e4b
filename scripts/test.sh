#!/usr/bin/env bash
# Builds lbmpc with its tests (Release) and runs the whole suite via ctest: GoogleTest and pytest
# (C++, CLI, CLI bad input, Python module, campaigns on Dask, Octave interface, examples, packaging,
# fuzz regressions).
# LBMPC_SANITIZERS=1 also runs the suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (scripts/sanitize.sh); LBMPC_FUZZ=1 also runs the libFuzzer targets for LBMPC_FUZZ_SECONDS
# (default 30) each (scripts/fuzz.sh); LBMPC_CROSS=1 also cross-builds the embeddable core for
# aarch64 and armhf and runs its tests under qemu-user (scripts/cross_test.sh); LBMPC_FIRMWARE=1 also
# cross-builds the bare-metal test program for a Cortex-M4F and runs it under qemu-system-arm
# (scripts/firmware_test.sh); LBMPC_FIRMWARE_M7=1 builds the same program for a Cortex-M7 with a
# double-precision FPU, in float and in double, and runs it likewise (scripts/firmware_test.sh m7).
# See docs/testing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# The MATLAB/Octave interface and its tests (docs/matlab.md): Octave, its MEX headers, and
# gnuplot (with a font) for the example's plot without a display.
LBMPC_NO_RECOMMENDS=1 bash scripts/install-deps.sh octave liboctave-dev gnuplot-nox fonts-freefont-otf
# Campaigns on Dask (docs/campaigns.md): Dask's distributed scheduler and workers, pandas.
LBMPC_NO_RECOMMENDS=1 bash scripts/install-deps.sh python3-distributed python3-pandas
cmake -S . -B build-tests -DCMAKE_BUILD_TYPE=Release -DLBMPC_BUILD_TESTS=ON -DLBMPC_BUILD_OCTAVE=ON >/dev/null
cmake --build build-tests -j2
ctest --test-dir build-tests --output-on-failure -j2
if [ "${LBMPC_SANITIZERS:-0}" = 1 ]; then
  echo "== the suite under AddressSanitizer + UndefinedBehaviorSanitizer"
  bash scripts/sanitize.sh
fi
if [ "${LBMPC_CROSS:-0}" = 1 ]; then
  echo "== the embeddable core cross-built for ARM, under qemu-user"
  bash scripts/cross_test.sh
fi
if [ "${LBMPC_FIRMWARE:-0}" = 1 ]; then
  echo "== the bare-metal Cortex-M4F program under qemu-system-arm"
  bash scripts/firmware_test.sh
fi
if [ "${LBMPC_FIRMWARE_M7:-0}" = 1 ]; then
  echo "== the bare-metal Cortex-M7 program, float and double, under qemu-system-arm"
  bash scripts/firmware_test.sh m7
fi
if [ "${LBMPC_FUZZ:-0}" = 1 ]; then
  echo "== fuzzing the file readers"
  bash scripts/fuzz.sh
fi
