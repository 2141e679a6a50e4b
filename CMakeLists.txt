cmake_minimum_required(VERSION 3.25)
project(lbmpc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LBMPC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LBMPC_BUILD_CLI "Build the lbmpc command-line tool" ON)
option(LBMPC_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" OFF)
option(LBMPC_BUILD_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
# AUTO: when Debian's mkoctfile (octave + liboctave-dev) is there; ON: required; OFF: never.
set(LBMPC_BUILD_OCTAVE AUTO CACHE STRING "Build the MATLAB/Octave interface (AUTO, ON, OFF)")
set_property(CACHE LBMPC_BUILD_OCTAVE PROPERTY STRINGS AUTO ON OFF)
option(LBMPC_NATIVE "Compile with -march=native (faster, not portable)" OFF)
option(LBMPC_CORE_ONLY "Build only the embeddable solver core and its tests (needs only Eigen; cross builds)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# ---- the embeddable core (docs/embedded.md): the sparse interior-point solver with its problem,
# step and settings types, built with -fno-exceptions -fno-rtti and without iostreams. The full
# library below compiles the same sources again with exceptions (its readers and CLI need them).
include(cmake/sources.cmake)  # LBMPC_CORE_SOURCES, LBMPC_READER_SOURCES, LBMPC_TOOL_SOURCES
set(LBMPC_EMBEDDED_FLAGS -fno-exceptions -fno-rtti)
# An AddressSanitizer build (scripts/sanitize.sh) leaves out what cannot or need not run there.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  set(LBMPC_SANITIZED ON)
else()
  set(LBMPC_SANITIZED OFF)
endif()
add_library(lbmpc_core STATIC ${LBMPC_CORE_SOURCES})
if(LBMPC_SANITIZED)
  # The core's sources are the full library's, which the sanitized suite runs; compiling them a
  # second time without exceptions (and core_tests) took 4 of that stage's minutes. The core's own
  # build is tested in Release and under qemu for aarch64 and armhf (docs/testing.md).
  set_target_properties(lbmpc_core PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
add_library(lbmpc::core ALIAS lbmpc_core)
set_target_properties(lbmpc_core PROPERTIES EXPORT_NAME core)  # installed as lbmpc::core too
target_include_directories(lbmpc_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lbmpc_core PUBLIC Eigen3::Eigen)
target_compile_options(lbmpc_core PRIVATE ${LBMPC_EMBEDDED_FLAGS} -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
# Small products coefficient-wise (see the same definition on lbmpc below).
target_compile_definitions(lbmpc_core PRIVATE EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=64)
if(LBMPC_NATIVE)
  target_compile_options(lbmpc_core PUBLIC -march=native)
endif()
if(LBMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/embedded)
endif()
if(LBMPC_CORE_ONLY)
  return()
endif()

find_package(nlohmann_json 3.10 REQUIRED)
# GLPK (Debian's libglpk-dev) solves the LPs of the design tools; it ships no CMake config.
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(GLPK REQUIRED)


# The compile flags are recorded in the binary so benchmark output can say how it was built.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _lbmpc_bt)
set(LBMPC_BUILD_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_lbmpc_bt}}")
if(LBMPC_NATIVE)
  string(APPEND LBMPC_BUILD_FLAGS " -march=native")
endif()

include(cmake/embed_bin.cmake)
embed_bin(${CMAKE_CURRENT_SOURCE_DIR}/data/quad_N5.bin ${CMAKE_CURRENT_BINARY_DIR}/generated/quad_n5_bin.cpp kQuadN5Bin)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/quad_N5.bin)

add_library(lbmpc
  ${LBMPC_CORE_SOURCES}
  ${LBMPC_READER_SOURCES}
  ${LBMPC_TOOL_SOURCES}
  ${CMAKE_CURRENT_BINARY_DIR}/generated/quad_n5_bin.cpp)
add_library(lbmpc::lbmpc ALIAS lbmpc)
target_include_directories(lbmpc PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lbmpc PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json GLPK::GLPK)
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329)
target_compile_options(lbmpc PRIVATE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(LBMPC_NATIVE)
  # PUBLIC: Eigen's alignment must be the same in every translation unit that shares its objects,
  # or memory allocated in one is freed wrongly in another.
  target_compile_options(lbmpc PUBLIC -march=native)
endif()
# Small products (the stage blocks) are much faster coefficient-wise than through Eigen's GEMM
# kernels, whose packing overhead dominates below ~20 x 20. Either path gives the same results.
target_compile_definitions(lbmpc PRIVATE LBMPC_BUILD_FLAGS="${LBMPC_BUILD_FLAGS}"
  LBMPC_BUILD_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  LBMPC_BUILD_TYPE="${CMAKE_BUILD_TYPE}" LBMPC_VERSION="${PROJECT_VERSION}"
  EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=64)
set_target_properties(lbmpc PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(LBMPC_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(lbmpc_cli
    apps/cli/main.cpp
    apps/cli/cmd_solve.cpp
    apps/cli/cmd_convert.cpp
    apps/cli/cmd_scenario.cpp
    apps/cli/cmd_bench.cpp
    apps/cli/cmd_tune.cpp
    apps/cli/cmd_soak.cpp
    apps/cli/cmd_simulate.cpp
    apps/cli/system_commands.cpp
    apps/cli/cmd_design.cpp
    apps/cli/cmd_export.cpp
    apps/cli/cmd_campaign.cpp
    apps/cli/solver_flags.cpp
    apps/cli/report.cpp)
  target_include_directories(lbmpc_cli PRIVATE apps/cli)
  set_target_properties(lbmpc_cli PROPERTIES OUTPUT_NAME lbmpc)
  target_link_libraries(lbmpc_cli PRIVATE lbmpc CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_options(lbmpc_cli PRIVATE -Wall -Wextra)
  # `lbmpc bench` runs the plot script: installed copy first, else the source tree's.
  include(GNUInstallDirs)
  target_compile_definitions(lbmpc_cli PRIVATE
    LBMPC_SCRIPT_DIR_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/lbmpc"
    LBMPC_SCRIPT_DIR_SOURCE="${PROJECT_SOURCE_DIR}/scripts")
endif()

if(LBMPC_BUILD_TESTS)
  enable_testing()  # before any add_test, the Python module's included
endif()
if(LBMPC_BUILD_PYTHON)
  add_subdirectory(python)
  if(LBMPC_BUILD_CLI)
    # `lbmpc campaign` runs the Python package lbmpc.campaign: the build tree's from the build
    # tree's executable, else the installed one (cmd_campaign.cpp).
    target_compile_definitions(lbmpc_cli PRIVATE
      LBMPC_BINARY_DIR="${CMAKE_BINARY_DIR}"
      LBMPC_PYTHON_DIR_BUILD="${CMAKE_BINARY_DIR}/python"
      LBMPC_PYTHON_DIR_INSTALLED="${CMAKE_INSTALL_PREFIX}/${LBMPC_PYTHON_INSTALL_DIR}")
  endif()
endif()
if(NOT LBMPC_BUILD_OCTAVE STREQUAL "OFF")
  add_subdirectory(matlab)
endif()
if(LBMPC_BUILD_TESTS)
  add_subdirectory(tests)
  add_subdirectory(tests/packaging)  # find_package(lbmpc) from an installed tree
  add_subdirectory(examples)         # every example is also a test
endif()

if(LBMPC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# ---- install / export: find_package(lbmpc) gives lbmpc::lbmpc ----
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS lbmpc lbmpc_core EXPORT lbmpcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(LBMPC_BUILD_CLI)
  install(TARGETS lbmpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES scripts/plot_bench.py scripts/plot_sim.py DESTINATION ${CMAKE_INSTALL_DATADIR}/lbmpc)
endif()
install(DIRECTORY include/lbmpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT lbmpcTargets NAMESPACE lbmpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lbmpc)
configure_package_config_file(cmake/lbmpcConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lbmpcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lbmpc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lbmpcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lbmpcConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/lbmpcConfigVersion.cmake
  cmake/FindGLPK.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lbmpc)
