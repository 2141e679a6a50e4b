# libFuzzer targets for the file readers (docs/testing.md). A standalone project so the fuzz flags
# never reach the normal build:  CC=clang CXX=clang++ cmake -S tests/fuzz -B build-fuzz
# (scripts/fuzz.sh does this and runs them).
cmake_minimum_required(VERSION 3.25)
project(lbmpc_fuzz CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: configure with CXX=clang++ (found ${CMAKE_CXX_COMPILER_ID})")
endif()

# Optimised but with assertions on (no -DNDEBUG): Eigen's index and size asserts turn a silent
# out-of-bounds access into a crash the fuzzer reports. -O1 -g1 (line tables only): -O2 -g under
# ASan took over 7 minutes to build on the 2-core machine; the readers run fast enough at -O1.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1" CACHE STRING "" FORCE)

# The library and the targets share the sanitizers; the library gets only the coverage
# instrumentation (fuzzer-no-link), the fuzzer's main() is linked into the targets below.
# -fno-sanitize-recover: UB aborts, so libFuzzer records the input instead of printing on.
string(APPEND CMAKE_CXX_FLAGS
  " -fsanitize=address,undefined -fsanitize=fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer")

# Only what the targets link: the interior point, the readers and the dense active set
# (cmake/sources.cmake), not the whole library (auto and its Riccati paths, design, simulation),
# which took most of this stage's build time.
include(${CMAKE_CURRENT_SOURCE_DIR}/../../cmake/sources.cmake)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
add_library(lbmpc_readers STATIC ${LBMPC_IPM_SOURCES} ${LBMPC_READER_SOURCES})
target_include_directories(lbmpc_readers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/../../include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../src)
target_link_libraries(lbmpc_readers PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(lbmpc_readers PRIVATE EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=64)

foreach(target fuzz_problem_json fuzz_step_json fuzz_bin)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE lbmpc_readers)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endforeach()
