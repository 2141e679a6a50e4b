# The bare-metal test program for a Cortex-M4F or a Cortex-M7 (docs/embedded.md, "A bare-metal
# Cortex-M4F", "A Cortex-M7 with a double-precision FPU"): a project of its own, configured with
# cmake/toolchains/arm-none-eabi-cortex-m4.cmake or -m7.cmake; see scripts/firmware_test.sh. It
# needs the host program lbmpc_firmware_reference (built by the main build with LBMPC_BUILD_TESTS,
# from firmware/reference.cpp) as LBMPC_FIRMWARE_REFERENCE: that program writes the quadrotor
# problems and the host's double answers the firmware checks.
cmake_minimum_required(VERSION 3.20)
project(lbmpc_firmware CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic" OR NOT DEFINED LBMPC_FIRMWARE_MACHINE)
  message(FATAL_ERROR "firmware/: configure with -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/arm-none-eabi-cortex-m4.cmake "
                      "(or arm-none-eabi-cortex-m7.cmake)")
endif()
# The solvers' and the loops' arithmetic. float by default (what a Cortex-M4F's FPU does); double
# only where the FPU does double precision (the Cortex-M7's FPv5-D16): on the M4F every double
# operation would be a libgcc call, and the instruction counts would measure those.
set(LBMPC_FIRMWARE_SCALAR "float" CACHE STRING "arithmetic of the firmware's solvers and loops: float or double")
set_property(CACHE LBMPC_FIRMWARE_SCALAR PROPERTY STRINGS float double)
if(NOT LBMPC_FIRMWARE_SCALAR MATCHES "^(float|double)$")
  message(FATAL_ERROR "LBMPC_FIRMWARE_SCALAR: must be float or double, got '${LBMPC_FIRMWARE_SCALAR}'")
endif()
if(LBMPC_FIRMWARE_SCALAR STREQUAL "double" AND NOT LBMPC_FIRMWARE_DOUBLE_FPU)
  message(FATAL_ERROR "LBMPC_FIRMWARE_SCALAR=double: the ${LBMPC_FIRMWARE_CPU}'s FPU is single precision; build "
                      "double with cmake/toolchains/arm-none-eabi-cortex-m7.cmake (or set LBMPC_FIRMWARE_SCALAR=float)")
endif()
set(LBMPC_FIRMWARE_REFERENCE "" CACHE FILEPATH "host program lbmpc_firmware_reference (main build, tests on)")
if(NOT EXISTS "${LBMPC_FIRMWARE_REFERENCE}")
  message(FATAL_ERROR "LBMPC_FIRMWARE_REFERENCE: not found: '${LBMPC_FIRMWARE_REFERENCE}' (build the target "
                      "lbmpc_firmware_reference of the main build and pass its path)")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Optimisation levels (docs/embedded.md, "Flash and speed"): the solvers' objects (the Riccati
# paths, which run every period, and the interior point they hand over to; generated/*_N*.cpp) at
# LBMPC_FIRMWARE_SOLVER_OPT, everything else (setup-time checks, the programs, the board support)
# at LBMPC_FIRMWARE_OPT. Measured at N = 5: all at -O3, the example controller's text is 171.5 KB;
# -O2 for the solvers and -Os for the rest keep it under 128 KB at about the instruction counts
# of -O2. LBMPC_FIRMWARE_OPT replaces the build type's -O; the solvers' level comes after it.
set(LBMPC_FIRMWARE_OPT "-Os" CACHE STRING "optimisation level of the firmware outside the solvers")
set(LBMPC_FIRMWARE_SOLVER_OPT "-O2" CACHE STRING "optimisation level of the solvers' objects")
set(CMAKE_CXX_FLAGS_RELEASE "${LBMPC_FIRMWARE_OPT} -DNDEBUG")
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(_root ${CMAKE_CURRENT_SOURCE_DIR}/..)

# What the compile-time-sized solver needs besides its headers: the settings' checks
# (src/settings.cpp) and the status names (src/status.cpp), both sources of lbmpc_core.
add_library(lbmpc_fixed_support STATIC ${_root}/src/settings.cpp ${_root}/src/status.cpp)
target_include_directories(lbmpc_fixed_support PUBLIC ${_root}/include PRIVATE ${_root}/src)
target_link_libraries(lbmpc_fixed_support PUBLIC Eigen3::Eigen)
target_compile_definitions(lbmpc_fixed_support PUBLIC EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=64)
target_compile_options(lbmpc_fixed_support PRIVATE -Wall -Wextra)
# The whole embeddable core (cmake/sources.cmake: also the heap-using SparseIpmSolver, in double
# and float) for the board, on request only: `cmake --build build-firmware --target lbmpc_core`.
# The ARM stage builds the same sources for 32-bit ARM Linux on every CI run; compiling them here
# too would add minutes to CI for nothing the firmware runs.
include(${_root}/cmake/sources.cmake)
add_library(lbmpc_core STATIC EXCLUDE_FROM_ALL ${LBMPC_CORE_SOURCES})
target_include_directories(lbmpc_core PUBLIC ${_root}/include PRIVATE ${_root}/src)
target_link_libraries(lbmpc_core PUBLIC Eigen3::Eigen)
target_compile_definitions(lbmpc_core PUBLIC EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=64)
target_compile_options(lbmpc_core PRIVATE -Wall -Wextra)

# Problems (headers in LBMPC_FIRMWARE_SCALAR) and host answers for each horizon.
set(_generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${_generated})
# The board and the scalar, for the sources (firmware_solvers.hpp includes it).
configure_file(firmware_config.hpp.in ${_generated}/firmware_config.hpp @ONLY)
set(_headers)
set(_SOFT "")
set(_SOFT_NOTE "")
set(_OWN "")
foreach(_N 5 15 30)
  add_custom_command(OUTPUT ${_generated}/quad_N${_N}.json ${_generated}/reference_N${_N}.hpp
    COMMAND ${LBMPC_FIRMWARE_REFERENCE} ${_N} ${_generated}/quad_N${_N}.json ${_generated}/reference_N${_N}.hpp
    DEPENDS ${LBMPC_FIRMWARE_REFERENCE} ${CMAKE_CURRENT_SOURCE_DIR}/loops.hpp
    COMMENT "Host answers in double at N = ${_N}")
  add_custom_command(OUTPUT ${_generated}/quad_N${_N}.hpp
    COMMAND ${Python3_EXECUTABLE} ${_root}/scripts/export_header.py ${_generated}/quad_N${_N}.json
            -o ${_generated}/quad_N${_N}.hpp --namespace quad_N${_N} --scalar ${LBMPC_FIRMWARE_SCALAR}
    DEPENDS ${_generated}/quad_N${_N}.json ${_root}/scripts/export_header.py
    COMMENT "Exporting the quadrotor at N = ${_N} as a ${LBMPC_FIRMWARE_SCALAR} header")
  list(APPEND _headers ${_generated}/quad_N${_N}.hpp ${_generated}/reference_N${_N}.hpp)
  # one compile-time-sized solver per file: its text size is the solver's flash
  configure_file(solver_instance.cpp.in ${_generated}/solver_N${_N}.cpp @ONLY)
  configure_file(auto_instance.cpp.in ${_generated}/auto_N${_N}.cpp @ONLY)
  list(APPEND _solvers ${_generated}/solver_N${_N}.cpp ${_generated}/auto_N${_N}.cpp)
endforeach()
# With soft rows at N = 5 (the terminal rows soft, firmware_solvers.hpp): the problem, the host's
# answers of the loops with the gust, and the cores with room for 30 soft rows.
add_custom_command(OUTPUT ${_generated}/quad_N5_soft.json ${_generated}/reference_N5_soft.hpp
  COMMAND ${LBMPC_FIRMWARE_REFERENCE} 5 ${_generated}/quad_N5_soft.json ${_generated}/reference_N5_soft.hpp soft
  DEPENDS ${LBMPC_FIRMWARE_REFERENCE} ${CMAKE_CURRENT_SOURCE_DIR}/loops.hpp
  COMMENT "Host answers in double at N = 5, terminal rows soft")
add_custom_command(OUTPUT ${_generated}/quad_N5_soft.hpp
  COMMAND ${Python3_EXECUTABLE} ${_root}/scripts/export_header.py ${_generated}/quad_N5_soft.json
          -o ${_generated}/quad_N5_soft.hpp --namespace quad_N5_soft --scalar ${LBMPC_FIRMWARE_SCALAR}
  DEPENDS ${_generated}/quad_N5_soft.json ${_root}/scripts/export_header.py
  COMMENT "Exporting the soft quadrotor at N = 5 as a ${LBMPC_FIRMWARE_SCALAR} header")
list(APPEND _headers ${_generated}/quad_N5_soft.hpp ${_generated}/reference_N5_soft.hpp)
set(_N 5)
set(_SOFT ", 30")
set(_SOFT_NOTE " with room for 30 soft rows")
configure_file(solver_instance.cpp.in ${_generated}/solver_N5_soft.cpp @ONLY)
configure_file(auto_instance.cpp.in ${_generated}/auto_N5_soft.cpp @ONLY)
list(APPEND _solvers ${_generated}/solver_N5_soft.cpp ${_generated}/auto_N5_soft.cpp)
# Without the interior point (HandOver::None, the example controller's): the Riccati paths with
# their own copy of the problem.
set(_SOFT "")
set(_SOFT_NOTE " without an interior point, with its own copy of the problem")
set(_OWN ", true")
configure_file(auto_instance.cpp.in ${_generated}/auto_N5_lean.cpp @ONLY)
list(APPEND _solvers ${_generated}/auto_N5_lean.cpp)

# One target owns the generated files (two executables listing them would run the commands twice).
add_custom_target(lbmpc_firmware_data DEPENDS ${_headers})
# The solvers, one object each: a program links only the sizes it uses.
add_library(lbmpc_firmware_solvers STATIC ${_solvers})
target_include_directories(lbmpc_firmware_solvers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${_generated})
target_link_libraries(lbmpc_firmware_solvers PUBLIC lbmpc_fixed_support)
# after the build type's flags on the command line, so this level is the one that holds
target_compile_options(lbmpc_firmware_solvers PRIVATE ${LBMPC_FIRMWARE_SOLVER_OPT})
# The board support: start-up (the vector table), semihosting, system hooks.
add_library(lbmpc_firmware_board OBJECT startup.cpp semihosting.cpp syscalls.cpp)
target_compile_options(lbmpc_firmware_board PRIVATE -Wall -Wextra)

function(lbmpc_firmware_program name source)
  add_executable(${name} ${source} $<TARGET_OBJECTS:lbmpc_firmware_board>)
  add_dependencies(${name} lbmpc_firmware_data)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
  target_link_libraries(${name} PRIVATE lbmpc_firmware_solvers)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_link_options(${name} PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
endfunction()
lbmpc_firmware_program(lbmpc_firmware_tests main.cpp)
# The smallest firmware with the solver (docs/embedded.md): its size is what the solver costs
# (the automatic solver without an interior point), and the same with the interior point.
lbmpc_firmware_program(lbmpc_firmware_example example_controller.cpp)
lbmpc_firmware_program(lbmpc_firmware_example_hand_over example_controller.cpp)
target_compile_definitions(lbmpc_firmware_example_hand_over PRIVATE LBMPC_FIRMWARE_HAND_OVER=1)
# The same controller with the soft variant (the terminal rows soft): what soft rows cost in flash.
lbmpc_firmware_program(lbmpc_firmware_example_soft example_controller.cpp)
target_compile_definitions(lbmpc_firmware_example_soft PRIVATE LBMPC_FIRMWARE_SOFT=1)

enable_testing()
add_test(NAME firmware_example COMMAND lbmpc_firmware_example)
set_tests_properties(firmware_example PROPERTIES TIMEOUT 120)
add_test(NAME firmware_example_hand_over COMMAND lbmpc_firmware_example_hand_over)
set_tests_properties(firmware_example_hand_over PROPERTIES TIMEOUT 120)
add_test(NAME firmware_example_soft COMMAND lbmpc_firmware_example_soft)
set_tests_properties(firmware_example_soft PROPERTIES TIMEOUT 120)
# CMAKE_CROSSCOMPILING_EMULATOR (the toolchain file) runs it under qemu-system-arm. The timeout
# guards against a program that hangs (a fault handler that does not exit, say).
add_test(NAME firmware COMMAND lbmpc_firmware_tests)
set_tests_properties(firmware PROPERTIES TIMEOUT 600)
# The checks can fail: malloc ends the program, and a wrong host answer is reported (N = 5 only).
add_test(NAME firmware_heap_trap COMMAND lbmpc_firmware_tests -append check-heap-trap)
set_tests_properties(firmware_heap_trap PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "heap use: malloc was called")
add_test(NAME firmware_wrong_answer COMMAND lbmpc_firmware_tests -append check-wrong-answer)
set_tests_properties(firmware_wrong_answer PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "FAILED: [1-9]")

# Any designed system on board (docs/embedded.md, "Any designed system on board"): the host program
# designs LBMPC_FIRMWARE_SYSTEM's problem (as `lbmpc design` and every --system run do) and writes
# it with the loops of system_loops.hpp and the host's double answers to them; export_header.py
# (byte for byte `lbmpc export`) turns the problem into the float header that sizes the solvers
# (system_solvers.hpp). The default, the 4-mass chain: n = 8, m = 3, N = 20, 740 terminal rows.
option(LBMPC_FIRMWARE_SYSTEM_PROGRAM "build and test lbmpc_firmware_system (the designed system on board)" ON)
if(LBMPC_FIRMWARE_SYSTEM_PROGRAM)
set(LBMPC_FIRMWARE_SYSTEM "${_root}/examples/systems/mass_chain.system.json" CACHE FILEPATH
    "system file (docs/systems.md) flown by lbmpc_firmware_system")
set(LBMPC_FIRMWARE_SYSTEM_STEPS 300 CACHE STRING "steps of each loop of the system")
# The mass chain's own targets never make a row active on the nominal model (inputs up to 0.98 N
# of 1 N); 1.5 times as far from the initial state, its input rows are active at 43 of 300 steps
# (steady inputs up to 0.9 N, still inside the limits).
set(LBMPC_FIRMWARE_SYSTEM_REACH 1.5 CACHE STRING "distance of the system's targets from its initial state, times")
set(_system_dir ${_generated}/system)
file(MAKE_DIRECTORY ${_system_dir})
# the files a system file names (its design spec or problem) sit beside it
get_filename_component(_system_base ${LBMPC_FIRMWARE_SYSTEM} DIRECTORY)
file(GLOB _system_inputs ${_system_base}/*.json)
add_custom_command(OUTPUT ${_system_dir}/system_problem.json ${_system_dir}/system_reference.hpp
  COMMAND ${LBMPC_FIRMWARE_REFERENCE} system ${LBMPC_FIRMWARE_SYSTEM} ${_system_dir}/system_problem.json
          ${_system_dir}/system_reference.hpp ${LBMPC_FIRMWARE_SYSTEM_STEPS} ${LBMPC_FIRMWARE_SYSTEM_REACH}
  DEPENDS ${LBMPC_FIRMWARE_REFERENCE} ${_system_inputs} ${CMAKE_CURRENT_SOURCE_DIR}/system_loops.hpp
  COMMENT "Designing ${LBMPC_FIRMWARE_SYSTEM}; host answers in double")
add_custom_command(OUTPUT ${_system_dir}/system_problem.hpp
  COMMAND ${Python3_EXECUTABLE} ${_root}/scripts/export_header.py ${_system_dir}/system_problem.json
          -o ${_system_dir}/system_problem.hpp --namespace system_problem --scalar float
  DEPENDS ${_system_dir}/system_problem.json ${_root}/scripts/export_header.py
  COMMENT "Exporting the system's problem as a float header")
add_custom_target(lbmpc_firmware_system_data DEPENDS ${_system_dir}/system_problem.hpp ${_system_dir}/system_reference.hpp)
# its two cores, one object each, at the solvers' level
add_library(lbmpc_firmware_system_solvers STATIC system_ipm_instance.cpp system_auto_instance.cpp)
add_dependencies(lbmpc_firmware_system_solvers lbmpc_firmware_system_data)
target_include_directories(lbmpc_firmware_system_solvers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${_system_dir})
target_link_libraries(lbmpc_firmware_system_solvers PUBLIC lbmpc_fixed_support)
target_compile_options(lbmpc_firmware_system_solvers PRIVATE ${LBMPC_FIRMWARE_SOLVER_OPT})
lbmpc_firmware_program(lbmpc_firmware_system system_main.cpp)
target_link_libraries(lbmpc_firmware_system PRIVATE lbmpc_firmware_system_solvers)
# the smallest firmware that flies the system: its size is what the solver costs for it
lbmpc_firmware_program(lbmpc_firmware_system_example system_example.cpp)
target_link_libraries(lbmpc_firmware_system_example PRIVATE lbmpc_firmware_system_solvers)
add_test(NAME firmware_system COMMAND lbmpc_firmware_system)
set_tests_properties(firmware_system PROPERTIES TIMEOUT 900)
add_test(NAME firmware_system_wrong_answer COMMAND lbmpc_firmware_system -append check-wrong-answer)
set_tests_properties(firmware_system_wrong_answer PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "FAILED: [1-9]")
add_test(NAME firmware_system_example COMMAND lbmpc_firmware_system_example)
set_tests_properties(firmware_system_example PROPERTIES TIMEOUT 300)
endif()
