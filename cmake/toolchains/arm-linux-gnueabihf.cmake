# Cross build for 32-bit ARM Linux, hard-float (armhf) with Debian's g++-arm-linux-gnueabihf;
# scripts/cross_test.sh uses it and runs the tests under qemu-user (docs/embedded.md):
#   cmake -S . -B build-cross-armhf -DLBMPC_CORE_ONLY=ON -DLBMPC_BUILD_PYTHON=OFF \
#     -DLBMPC_BUILD_CLI=OFF -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-linux-gnueabihf.cmake
# No NEON: Debian's armhf baseline (the compiler's default, -march=armv7-a+fp, i.e. VFPv3-D16,
# hard-float ABI) has no NEON, so Eigen compiles its scalar paths here. That is deliberate: the
# binaries run on every armhf board. For a Cortex-A with NEON, add e.g.
# -DCMAKE_CXX_FLAGS="-mfpu=neon-vfpv4" (Eigen then vectorises float; double stays scalar on ARMv7).
set(CMAKE_SYSTEM_PROCESSOR arm)
set(_lbmpc_triplet arm-linux-gnueabihf)
set(_lbmpc_qemu qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/debian-cross.cmake)
