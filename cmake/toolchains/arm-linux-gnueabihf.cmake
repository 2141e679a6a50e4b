# Cross build for 32-bit ARM Linux, hard-float (armhf) with Debian's g++-arm-linux-gnueabihf;
# scripts/cross_test.sh uses it and runs the tests under qemu-user (docs/embedded.md):
#   cmake -S . -B build-cross-armhf -DLBMPC_CORE_ONLY=ON -DLBMPC_BUILD_PYTHON=OFF \
#     -DLBMPC_BUILD_CLI=OFF -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-linux-gnueabihf.cmake
# No NEON: Debian's armhf baseline (the compiler's default, -march=armv7-a+fp, i.e. VFPv3-D16,
# hard-float ABI) has no NEON, so Eigen compiles its scalar paths here. That is deliberate: the
# binaries run on every armhf board. For a Cortex-A with NEON, add e.g.
# -DCMAKE_CXX_FLAGS="-mfpu=neon-vfpv4" (Eigen then vectorises float; double stays scalar on ARMv7).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(_lbmpc_triplet arm-linux-gnueabihf)

set(CMAKE_C_COMPILER ${_lbmpc_triplet}-gcc)
set(CMAKE_CXX_COMPILER ${_lbmpc_triplet}-g++)
# The core_symbols test runs ${CMAKE_NM} on the (ARM) library: the host nm may not read it.
set(CMAKE_NM /usr/bin/${_lbmpc_triplet}-nm CACHE FILEPATH "nm for the target")

# Target libraries and headers only from the Debian multiarch cross root; programs (the host
# python3 that runs scripts/export_header.py) from the host.
set(CMAKE_FIND_ROOT_PATH /usr/${_lbmpc_triplet})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# Eigen is header-only and architecture-independent: Debian's libeigen3-dev puts it in
# /usr/include/eigen3 with its CMake config in /usr/share/eigen3/cmake, outside the cross root.
# <Package>_DIR is used as given (not re-rooted), so find_package(Eigen3) finds the host copy.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3 CMake config (header-only, host copy)")

# try_run and CTest (add_test with a target name) run target binaries through qemu-user; -L points
# it at the target's dynamic loader and libstdc++ (Debian's libc6-armhf-cross etc.).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm;-L;/usr/${_lbmpc_triplet})
