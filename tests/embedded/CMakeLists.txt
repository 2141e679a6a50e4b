# Tests of the embeddable core (docs/embedded.md). They need only Eigen and a host Python 3 (for
# scripts/export_header.py), so they also build in cross builds (LBMPC_CORE_ONLY=ON), where CTest
# runs them through CMAKE_CROSSCOMPILING_EMULATOR (qemu-user, set by cmake/toolchains/*.cmake).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(_generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_headers)
foreach(_case hover left far)
  foreach(_N 5 30)
    set(_name ref_quad_${_case}_N${_N})
    set(_json ${PROJECT_SOURCE_DIR}/tests/data/${_name}.json)
    add_custom_command(OUTPUT ${_generated_dir}/${_name}.hpp
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/export_header.py ${_json}
              -o ${_generated_dir}/${_name}.hpp --namespace ${_name}
      DEPENDS ${_json} ${PROJECT_SOURCE_DIR}/scripts/export_header.py
      COMMENT "Exporting ${_name} as a header")
    list(APPEND _headers ${_generated_dir}/${_name}.hpp)
  endforeach()
endforeach()
add_custom_command(OUTPUT ${_generated_dir}/ref_quad_left_N5_float.hpp
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/export_header.py
          ${PROJECT_SOURCE_DIR}/tests/data/ref_quad_left_N5.json
          -o ${_generated_dir}/ref_quad_left_N5_float.hpp --namespace ref_quad_left_N5_float --scalar float
  DEPENDS ${PROJECT_SOURCE_DIR}/tests/data/ref_quad_left_N5.json ${PROJECT_SOURCE_DIR}/scripts/export_header.py
  COMMENT "Exporting ref_quad_left_N5 as a float header")
list(APPEND _headers ${_generated_dir}/ref_quad_left_N5_float.hpp)
add_custom_command(OUTPUT ${_generated_dir}/soft_quad_too_fast_N5.hpp
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/export_header.py
          ${PROJECT_SOURCE_DIR}/tests/data/soft_quad_too_fast_N5.json
          -o ${_generated_dir}/soft_quad_too_fast_N5.hpp --namespace soft_quad_too_fast_N5
  DEPENDS ${PROJECT_SOURCE_DIR}/tests/data/soft_quad_too_fast_N5.json ${PROJECT_SOURCE_DIR}/scripts/export_header.py
  COMMENT "Exporting soft_quad_too_fast_N5 as a header")
list(APPEND _headers ${_generated_dir}/soft_quad_too_fast_N5.hpp)
file(MAKE_DIRECTORY ${_generated_dir})

# The compile-time-sized cores of the tests, compiled once (a minute each) for the core tests and
# for the GoogleTest suite (tests/embedded/test_fixed_ipm_solver.cpp, test_no_allocation).
add_library(lbmpc_test_fixed_solvers OBJECT fixed_double.cpp fixed_float.cpp)
# Headers only (no library): the suite links them with lbmpc, the core tests with lbmpc_core.
target_link_libraries(lbmpc_test_fixed_solvers PUBLIC Eigen3::Eigen)
target_include_directories(lbmpc_test_fixed_solvers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include)
target_compile_options(lbmpc_test_fixed_solvers PRIVATE ${LBMPC_EMBEDDED_FLAGS} -Wall -Wextra)
target_compile_definitions(lbmpc_test_fixed_solvers PUBLIC EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=64)

if(LBMPC_SANITIZED)
  return()  # lbmpc_core is not built under the sanitizers (top-level CMakeLists.txt)
endif()
add_executable(lbmpc_core_tests core_tests.cpp ${_headers})
target_include_directories(lbmpc_core_tests PRIVATE ${_generated_dir})
target_link_libraries(lbmpc_core_tests PRIVATE lbmpc_core lbmpc_test_fixed_solvers)
target_compile_options(lbmpc_core_tests PRIVATE ${LBMPC_EMBEDDED_FLAGS} -Wall -Wextra)
add_test(NAME core_tests COMMAND lbmpc_core_tests)

# The core references no iostreams and throws nothing itself (compiled -fno-exceptions).
add_test(NAME core_symbols COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIBRARY=$<TARGET_FILE:lbmpc_core>
  -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_symbols.cmake)
