#!/usr/bin/env bash
# Cross-builds the embeddable core (LBMPC_CORE_ONLY=ON: lbmpc_core and its tests, docs/embedded.md)
# for 64-bit ARM (aarch64) and 32-bit ARM (armhf) with Debian's cross compilers, in
# build-cross-<target>/, and runs its ctest suite (core_tests under qemu-user, core_symbols with the
# cross nm). An optional argument (aarch64 or armhf) selects one target. qemu-user checks that the
# ARM builds compute the same results; it says nothing about their speed on real hardware.
set -euo pipefail
cd "$(dirname "$0")/.."

# `file` shows the binaries really are ARM; the cross g++ packages bring the cross binutils and
# the target's libc and libstdc++ (which qemu-user loads from /usr/<triplet>).
bash scripts/install-deps.sh build-essential cmake libeigen3-dev python3 file qemu-user \
  g++-aarch64-linux-gnu g++-arm-linux-gnueabihf

targets=(aarch64 armhf)
if [ $# -gt 0 ]; then
  case "$1" in
    aarch64|armhf) targets=("$1") ;;
    *) echo "usage: $0 [aarch64|armhf]" >&2; exit 2 ;;
  esac
fi

for target in "${targets[@]}"; do
  case "$target" in
    aarch64) triplet=aarch64-linux-gnu ;;
    armhf) triplet=arm-linux-gnueabihf ;;
  esac
  build="build-cross-$target"
  echo "== $target ($triplet): configure, build and test in $build"
  start=$SECONDS
  cmake -S . -B "$build" -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchains/$triplet.cmake" \
    -DCMAKE_BUILD_TYPE=Release -DLBMPC_CORE_ONLY=ON -DLBMPC_BUILD_PYTHON=OFF -DLBMPC_BUILD_CLI=OFF \
    >/dev/null
  cmake --build "$build" -j2
  ctest --test-dir "$build" --output-on-failure
  # ctest shows a passing test's output only in its log: the line with the number of checks.
  grep -h "checks passed" "$build/Testing/Temporary/LastTest.log" || true
  echo "== $target: the test binary"
  file "$build/tests/embedded/lbmpc_core_tests"
  echo "== $target: text size of liblbmpc_core.a (bytes)"
  "$triplet-size" -t "$build/liblbmpc_core.a" | tail -1
  echo "== $target: configure + build + test took $((SECONDS - start)) s"
done
