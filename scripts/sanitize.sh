#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer + UndefinedBehaviorSanitizer (gcc) in build-asan/ and
# runs it (docs/testing.md). Any sanitizer report fails the test that triggered it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# No Python module and no MEX file: an ASan-instrumented extension cannot load into the
# uninstrumented python3 or octave.
# -O1 without debug info: RelWithDebInfo (-O2 -g) took over 3 GB and minutes per translation unit
# under ASan on the 2-core machine; -O1 keeps the build to a few minutes and still catches UB.
# UBSan's `null` check is off: ASan already stops at any access through a null pointer, and the
# check, one test a member access, made the heavy template files take a third longer to compile
# (tests/embedded/fixed_double.cpp: 161 s with it, 110 s without; docs/testing.md).
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=None -DLBMPC_BUILD_TESTS=ON -DLBMPC_BUILD_PYTHON=OFF -DLBMPC_BUILD_OCTAVE=OFF \
  -DCMAKE_CXX_FLAGS="-O1 -fsanitize=address,undefined -fno-sanitize=null -fno-sanitize-recover=undefined -fno-omit-frame-pointer" >/dev/null
cmake --build build-asan -j2
# The NoAllocation tests replace malloc with a counting allocator, which cannot coexist with
# ASan's; tests/CMakeLists.txt does not build them here, so ctest sees test_no_allocation_NOT_BUILT
# instead. The pytest tests (cli, cli_bad_input, plot_bench) run the sanitized lbmpc binary.
# ASan's own exit code is 1, the same as the CLI's "bad input", so the CLI tests would not notice
# a report on an error path; exitcode=86 makes every report a distinct, failing exit code.
export ASAN_OPTIONS="detect_leaks=1:exitcode=86"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=86"
# packaging builds an uninstrumented consumer against the installed (instrumented) library.
# MaximalSet.QuadrotorWithThePapersDisturbanceBoxIsEmpty iterates the design's LPs on the
# quadrotor until the set is empty: 80 s here (3 s in Release) for the code paths the Guarantee and
# the other MaximalSet tests already run under the sanitizers. The Release suite runs it. Its CLI
# twin (the empty maximal set in tests/cli/test_cli_design.py, 100-130 s here) skips itself when
# ctest sets LBMPC_SANITIZED=1, as it does in this build.
ctest --test-dir build-asan --output-on-failure -j2 \
  -E "NoAllocation|test_no_allocation_NOT_BUILT|packaging|MaximalSet.QuadrotorWithThePapersDisturbanceBoxIsEmpty"
