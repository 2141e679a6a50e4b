#!/usr/bin/env bash
# Cross-builds the bare-metal test program (firmware/) with Debian's gcc-arm-none-eabi and newlib
# and runs it under qemu-system-arm (semihosting, -icount shift=0) through ctest
# (docs/embedded.md). It flies the hover and steps loops with the compile-time-sized solvers at
# N = 5, 15, 30 (and, with the terminal rows soft, the gust loop at N = 5) and checks every u0
# against the host's double answers, every status, and that nothing uses the heap. It prints
# instructions per solve, memory and code size. On the M4F a second program flies a designed
# system (LBMPC_FIRMWARE_SYSTEM, default the mass chain of examples/systems) the same way.
#
#   scripts/firmware_test.sh [m4]   a Cortex-M4F (mps2-an386) in float, in build-firmware/
#   scripts/firmware_test.sh m7     a Cortex-M7 with a double-precision FPU (mps2-an500), the same
#                                   program in float and in double, in build-firmware-m7-float/
#                                   and build-firmware-m7-double/
#
# The host answers come from lbmpc_firmware_reference, a target of the host build in
# $LBMPC_HOST_BUILD (default build-tests, the suite's build; configured here if missing), or from
# the program $LBMPC_FIRMWARE_REFERENCE when that is set (a copy built from the same commit).
# Relative paths in both are from the repository's root.
set -euo pipefail
cd "$(dirname "$0")/.."

target="${1:-m4}"
case "$target" in
  m4) builds=("build-firmware float"); title="the bare-metal Cortex-M4F stage" ;;
  m7) builds=("build-firmware-m7-float float" "build-firmware-m7-double double")
      title="the bare-metal Cortex-M7 stage" ;;
  *) echo "usage: scripts/firmware_test.sh [m4|m7]" >&2; exit 2 ;;
esac

bash scripts/install-deps.sh
bash scripts/install-deps.sh gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib \
  qemu-system-arm

start=$SECONDS
reference="${LBMPC_FIRMWARE_REFERENCE:+$(readlink -f "$LBMPC_FIRMWARE_REFERENCE")}"
if [ -z "$reference" ]; then
  host="${LBMPC_HOST_BUILD:-build-tests}"
  if [ ! -f "$host/CMakeCache.txt" ]; then
    cmake -S . -B "$host" -DCMAKE_BUILD_TYPE=Release -DLBMPC_BUILD_TESTS=ON >/dev/null
  fi
  cmake --build "$host" -j2 --target lbmpc_firmware_reference
  case "$host" in /*) reference="$host" ;; *) reference="$PWD/$host" ;; esac
  reference="$reference/tests/lbmpc_firmware_reference"
fi

# Issue 37's limits for the example controller in float (the automatic solver without an interior
# point, N = 5): RAM (its sizeof plus the deepest stack of its calls, as the test program measured
# them) at most 32 KB, flash (the text of the example's ELF) at most 64 KB. Fails the stage above.
check_limits() {
  local dir="$1" ram flash
  ram=$(awk '/^memory: auto, no interior point N = 5:/ {
    gsub(/,/, ""); size = 0; deepest = 0
    for (i = 2; i <= NF; ++i) {
      if ($(i - 1) == "sizeof") size = $i + 0
      if ($(i - 1) ~ /^(setup|update|solve)$/ && $i + 0 > deepest) deepest = $i + 0
    }
    print size + deepest; exit }' "$dir/Testing/Temporary/LastTest.log")
  flash=$(arm-none-eabi-size "$dir/lbmpc_firmware_example.elf" | awk 'NR == 2 {print $1}')
  echo "== the example controller ($target): RAM ${ram:-?} bytes (limit 32768), text $flash bytes (limit 65536)"
  if [ -z "$ram" ] || [ "$ram" -gt 32768 ] || [ "$flash" -gt 65536 ]; then
    echo "FAILED: the example controller is over its RAM or flash limit" >&2
    exit 1
  fi
}

# One build of the test program: its directory and scalar, on the target's toolchain.
run_build() {
  local dir="$1" scalar="$2"
  echo "== $target, $scalar: $dir"
  # the designed system's program on the M4F only (its cores, N = 20 with 740 terminal rows, take
  # minutes to compile; the M7's float build would repeat the M4F's)
  local system=ON
  [ "$target" = m4 ] || system=OFF
  cmake -S firmware -B "$dir" -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchains/arm-none-eabi-cortex-$target.cmake" \
    -DCMAKE_BUILD_TYPE=Release -DLBMPC_FIRMWARE_SCALAR="$scalar" -DLBMPC_FIRMWARE_REFERENCE="$reference" \
    -DLBMPC_FIRMWARE_SYSTEM_PROGRAM="$system" >/dev/null
  cmake --build "$dir" -j2
  ctest --test-dir "$dir" --output-on-failure
  echo "== what the test program printed ($target, $scalar)"
  awk '/Testing: firmware$/ {on = 1} on && /^Test time/ {exit} on && /^(lbmpc on|\||clock:|memory:|passed:)/' \
    "$dir/Testing/Temporary/LastTest.log"
  echo "== code size (bytes; $target, $scalar): the test program, the example controller, each solver's core"
  echo "   (solver_N*: the interior point; auto_N*: the Riccati paths, which hand over to it)"
  arm-none-eabi-size "$dir/lbmpc_firmware_tests.elf" "$dir/lbmpc_firmware_example.elf" \
    "$dir/lbmpc_firmware_example_hand_over.elf" "$dir/lbmpc_firmware_example_soft.elf"
  find "$dir" -name 'solver_N*.cpp.obj' -o -name 'auto_N*.cpp.obj' | sort | xargs arm-none-eabi-size
  [ "$scalar" = float ] && check_limits "$dir"
  if [ "$system" = ON ]; then
    echo "== the designed system on board (firmware/system_main.cpp, LBMPC_FIRMWARE_SYSTEM)"
    awk '/Testing: firmware_system$/ {on = 1} on && /^Test time/ {exit} on && /^(\||clock:|memory:|passed:|lbmpc on)/' \
      "$dir/Testing/Temporary/LastTest.log"
    awk '/Testing: firmware_system_example$/ {on = 1} on && /^Test time/ {exit} on && /^example controller/' \
      "$dir/Testing/Temporary/LastTest.log"
    echo "== code size (bytes) of the designed system: its test program, its example controller, its two cores"
    arm-none-eabi-size "$dir/lbmpc_firmware_system.elf" "$dir/lbmpc_firmware_system_example.elf" \
      "$dir"/CMakeFiles/lbmpc_firmware_system_solvers.dir/system_*_instance.cpp.obj
  fi
}
for build in "${builds[@]}"; do
  # shellcheck disable=SC2086  # "directory scalar", split on purpose
  run_build $build
done
echo "== $title took $((SECONDS - start)) s"
