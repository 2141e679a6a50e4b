# Shared part of the Debian cross toolchains (aarch64-linux-gnu.cmake, arm-linux-gnueabihf.cmake):
# they set CMAKE_SYSTEM_PROCESSOR, _lbmpc_triplet and _lbmpc_qemu, then include this file.
set(CMAKE_SYSTEM_NAME Linux)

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
# it at the target's dynamic loader and libstdc++ (Debian's libc6-<arch>-cross etc.).
set(CMAKE_CROSSCOMPILING_EMULATOR ${_lbmpc_qemu};-L;/usr/${_lbmpc_triplet})
