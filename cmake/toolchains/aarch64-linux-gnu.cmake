# Cross build for 64-bit ARM Linux (aarch64) with Debian's g++-aarch64-linux-gnu;
# scripts/cross_test.sh uses it and runs the tests under qemu-user (docs/embedded.md):
#   cmake -S . -B build-cross-aarch64 -DLBMPC_CORE_ONLY=ON -DLBMPC_BUILD_PYTHON=OFF \
#     -DLBMPC_BUILD_CLI=OFF -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake
# Eigen vectorises with NEON, which every aarch64 CPU has (Advanced SIMD is part of ARMv8-A).
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(_lbmpc_triplet aarch64-linux-gnu)
set(_lbmpc_qemu qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
