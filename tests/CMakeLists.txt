find_package(GTest REQUIRED)
include(GoogleTest)

add_library(lbmpc_test_support STATIC support/reference_cases.cpp support/crafted_problems.cpp)
target_link_libraries(lbmpc_test_support PUBLIC lbmpc GTest::gtest GTest::gmock nlohmann_json::nlohmann_json)
target_include_directories(lbmpc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(lbmpc_test_support PUBLIC
  LBMPC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  LBMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

function(lbmpc_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lbmpc_test_support GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# pytest on the CLI as users run it, with Debian's python3-pytest and numpy: LBMPC_CLI is the
# binary, LBMPC_TEST_DATA the reference files, LBMPC_SOURCE_DIR the checkout (examples, data).
# LBMPC_SANITIZED=1 tells a test that the CLI it runs is the sanitized build (scripts/sanitize.sh),
# where a case may be left out that only repeats, 25 times slower, code paths others run there.
function(lbmpc_add_cli_pytest name file)
  add_test(NAME ${name} COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${file})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "LBMPC_CLI=$<TARGET_FILE:lbmpc_cli>;LBMPC_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data;LBMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;LBMPC_SANITIZED=$<BOOL:${LBMPC_SANITIZED}>")
endfunction()

lbmpc_add_test(test_problem core/test_problem.cpp core/test_settings.cpp)
lbmpc_add_test(test_sparse_ipm solvers/test_sparse_ipm.cpp)
lbmpc_add_test(test_sparse_ipm_references solvers/test_sparse_ipm_references.cpp)
lbmpc_add_test(test_sparse_ipm_hard_steps solvers/test_sparse_ipm_hard_steps.cpp)
# Soft state and terminal rows in every solver (issue 35).
lbmpc_add_test(test_soft_constraints solvers/test_soft_constraints.cpp solvers/test_soft_quadrotor.cpp)
lbmpc_add_test(test_sparse_product solvers/test_sparse_product.cpp)
lbmpc_add_test(test_dense_active_set solvers/test_dense_active_set.cpp)
lbmpc_add_test(test_auto_solver solvers/test_auto_solver.cpp)
lbmpc_add_test(test_condensed_qp dense/test_condensed_qp.cpp)
lbmpc_add_test(test_reliability solvers/test_reliability.cpp)
lbmpc_add_test(test_safe_controller core/test_safe_controller.cpp)
# The counting allocator replaces malloc for the whole process: only this executable links it
# (it cannot coexist with AddressSanitizer's own allocator).
lbmpc_add_test(test_no_allocation solvers/test_no_allocation.cpp support/alloc_counter.cpp)
target_link_libraries(test_no_allocation PRIVATE lbmpc_test_fixed_solvers)
# Single precision and the compile-time-sized solver against the double, dynamic one (issue 9).
lbmpc_add_test(test_single_precision solvers/test_single_precision.cpp)
lbmpc_add_test(test_fixed_ipm_solver embedded/test_fixed_ipm_solver.cpp)
target_link_libraries(test_fixed_ipm_solver PRIVATE lbmpc_test_fixed_solvers)
lbmpc_add_test(test_fixed_auto_solver embedded/test_fixed_auto_solver.cpp)
target_link_libraries(test_fixed_auto_solver PRIVATE lbmpc_test_fixed_solvers)
target_include_directories(test_fixed_auto_solver PRIVATE ${PROJECT_SOURCE_DIR}/firmware)  # loops.hpp: the gust
lbmpc_add_test(test_scenario core/test_scenario.cpp)
lbmpc_add_test(test_io io/test_json_io.cpp io/test_bin_io.cpp)

# The benchmark plot script (needs Debian's python3-matplotlib).
add_test(NAME plot_bench COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
set_tests_properties(plot_bench PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")

if(LBMPC_BUILD_CLI)
  # The CLI as users run it (needs Debian's python3-pytest and python3-numpy).
  lbmpc_add_cli_pytest(cli cli/test_cli.py)
endif()

# The fuzz seeds and every input the fuzzers found, replayed through the readers (docs/testing.md).
lbmpc_add_test(test_fuzz_regressions io/test_fuzz_regressions.cpp)

if(LBMPC_BUILD_CLI)
  # Malformed options and files: exit code 1 and one line on stderr naming the option or field.
  lbmpc_add_cli_pytest(cli_bad_input cli/test_cli_bad_input.py)
endif()

# Under AddressSanitizer (scripts/sanitize.sh) the counting allocator replaces malloc beside
# ASan's: test_no_allocation crashes, already in its post-build test discovery. Leave it out of
# the build; ctest then lists it as test_no_allocation_NOT_BUILT, which sanitize.sh excludes.
if(LBMPC_SANITIZED)
  set_target_properties(test_no_allocation PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

# Online learning and the closed-loop simulation (docs/simulation.md).
lbmpc_add_test(test_oracles learning/test_oracles.cpp)
lbmpc_add_test(test_simulation sim/test_simulation.cpp)
lbmpc_add_test(test_system sim/test_system.cpp)
if(LBMPC_BUILD_CLI)
  lbmpc_add_cli_pytest(cli_simulate cli/test_cli_simulate.py)
  # --system FILE on every command (docs/systems.md).
  lbmpc_add_cli_pytest(cli_system cli/test_cli_system.py)
endif()

# Recorded loops (--record, step records) replayed through every solver (issue 16).
lbmpc_add_test(test_replay sim/test_replay.cpp)
if(LBMPC_BUILD_CLI)
  lbmpc_add_cli_pytest(cli_replay cli/test_cli_replay.py)
endif()

# The design toolchain (issue 5): LQR, polytopes, terminal sets, spec -> problem, and the CLI.
lbmpc_add_test(test_design design/test_lqr.cpp design/test_polytope.cpp design/test_design.cpp design/test_spec.cpp
               design/test_guarantee.cpp design/test_row_lp.cpp)
if(LBMPC_BUILD_CLI)
  lbmpc_add_cli_pytest(cli_design cli/test_cli_design.py)
  # `lbmpc export`: the firmware header, byte for byte scripts/export_header.py's
  lbmpc_add_cli_pytest(cli_export cli/test_cli_export.py)
endif()

# The host half of the bare-metal test (firmware/, scripts/firmware_test.sh): it writes the
# quadrotor problems and the double answers the Cortex-M4F program checks. A test here runs it, so
# the suite catches a loops.hpp that drifts from the library's scenarios.
add_executable(lbmpc_firmware_reference ${PROJECT_SOURCE_DIR}/firmware/reference.cpp
               ${PROJECT_SOURCE_DIR}/firmware/system_reference.cpp)
target_link_libraries(lbmpc_firmware_reference PRIVATE lbmpc)
target_include_directories(lbmpc_firmware_reference PRIVATE ${PROJECT_SOURCE_DIR}/firmware)
add_test(NAME firmware_reference
  COMMAND ${CMAKE_COMMAND} -E chdir ${CMAKE_CURRENT_BINARY_DIR}
          $<TARGET_FILE:lbmpc_firmware_reference> 5 firmware_quad_N5.json firmware_reference_N5.hpp)
# the soft variant: its soft answers are the hard ones on the three loops, the gust makes the
# hard problem infeasible (the program fails otherwise)
add_test(NAME firmware_reference_soft
  COMMAND ${CMAKE_COMMAND} -E chdir ${CMAKE_CURRENT_BINARY_DIR}
          $<TARGET_FILE:lbmpc_firmware_reference> 5 firmware_quad_N5_soft.json firmware_reference_N5_soft.hpp soft)
# any designed system (the mass chain of examples/systems, its targets 1.5 times as far, as
# firmware/ flies it): its loops equal lbmpc::fly_system's and make a row active (the program
# fails otherwise)
add_test(NAME firmware_reference_system
  COMMAND ${CMAKE_COMMAND} -E chdir ${CMAKE_CURRENT_BINARY_DIR}
          $<TARGET_FILE:lbmpc_firmware_reference> system ${PROJECT_SOURCE_DIR}/examples/systems/mass_chain.system.json
          firmware_mass_chain.json firmware_reference_mass_chain.hpp 300 1.5)
