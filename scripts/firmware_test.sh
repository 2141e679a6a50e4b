#!/usr/bin/env bash
# Cross-builds the bare-metal test program (firmware/) for a Cortex-M4F with Debian's
# gcc-arm-none-eabi and newlib, and runs it under qemu-system-arm (machine mps2-an386,
# semihosting, -icount shift=0) through ctest in build-firmware/ (docs/embedded.md). It flies the
# hover and steps loops in float with the compile-time-sized solvers at N = 5, 15, 30 (and, with
# the terminal rows soft, the gust loop at N = 5) and checks
# every u0 against the host's double answers, every status, and that nothing uses the heap. It
# prints instructions per solve, memory and code size. A second program flies a designed system
# (LBMPC_FIRMWARE_SYSTEM, default the mass chain of examples/systems) the same way.
# The host answers come from lbmpc_firmware_reference, a target of the host build in
# $LBMPC_HOST_BUILD (default build-tests, the suite's build; configured here if missing).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
bash scripts/install-deps.sh gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib \
  qemu-system-arm

host="${LBMPC_HOST_BUILD:-build-tests}"
start=$SECONDS
if [ ! -f "$host/CMakeCache.txt" ]; then
  cmake -S . -B "$host" -DCMAKE_BUILD_TYPE=Release -DLBMPC_BUILD_TESTS=ON >/dev/null
fi
cmake --build "$host" -j2 --target lbmpc_firmware_reference
cmake -S firmware -B build-firmware -DCMAKE_TOOLCHAIN_FILE="$PWD/cmake/toolchains/arm-none-eabi-cortex-m4.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DLBMPC_FIRMWARE_REFERENCE="$PWD/$host/tests/lbmpc_firmware_reference" >/dev/null
cmake --build build-firmware -j2
ctest --test-dir build-firmware --output-on-failure
echo "== what the test program printed"
awk '/Testing: firmware$/ {on = 1} on && /^Test time/ {exit} on && /^(\||clock:|memory:|passed:)/' \
  build-firmware/Testing/Temporary/LastTest.log
echo "== the designed system on board (firmware/system_main.cpp, LBMPC_FIRMWARE_SYSTEM)"
awk '/Testing: firmware_system$/ {on = 1} on && /^Test time/ {exit} on && /^(\||clock:|memory:|passed:|lbmpc on)/' \
  build-firmware/Testing/Temporary/LastTest.log
awk '/Testing: firmware_system_example$/ {on = 1} on && /^Test time/ {exit} on && /^example controller/' \
  build-firmware/Testing/Temporary/LastTest.log
echo "== code size (bytes): the test program, the example controller, each solver's core (solver_N*:"
echo "   the interior point; auto_N*: the Riccati paths, which hand over to it)"
arm-none-eabi-size build-firmware/lbmpc_firmware_tests.elf build-firmware/lbmpc_firmware_example.elf \
  build-firmware/lbmpc_firmware_example_soft.elf
find build-firmware -name 'solver_N*.cpp.obj' -o -name 'auto_N*.cpp.obj' | sort | xargs arm-none-eabi-size
echo "== code size (bytes) of the designed system: its test program, its example controller, its two cores"
arm-none-eabi-size build-firmware/lbmpc_firmware_system.elf build-firmware/lbmpc_firmware_system_example.elf \
  build-firmware/CMakeFiles/lbmpc_firmware_system_solvers.dir/system_*_instance.cpp.obj
echo "== the bare-metal stage took $((SECONDS - start)) s"
