find_package(benchmark REQUIRED)
add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE lbmpc benchmark::benchmark_main)

# Instructions per solve and static memory of the compile-time-sized solver (docs/embedded.md;
# scripts/embedded_cost.sh). Its cores are built like lbmpc_core: -fno-exceptions -fno-rtti.
add_library(lbmpc_embedded_cost_cores OBJECT embedded_cost_double.cpp embedded_cost_float.cpp)
target_link_libraries(lbmpc_embedded_cost_cores PUBLIC Eigen3::Eigen)
target_include_directories(lbmpc_embedded_cost_cores PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_options(lbmpc_embedded_cost_cores PRIVATE ${LBMPC_EMBEDDED_FLAGS})
target_compile_definitions(lbmpc_embedded_cost_cores PUBLIC EIGEN_GEMM_TO_COEFFBASED_THRESHOLD=64)
add_executable(lbmpc_embedded_cost embedded_cost.cpp)
target_link_libraries(lbmpc_embedded_cost PRIVATE lbmpc lbmpc_embedded_cost_cores)
# the closed loops of the bare-metal test (firmware/loops.hpp), flown on the host too
target_include_directories(lbmpc_embedded_cost PRIVATE ${PROJECT_SOURCE_DIR}/firmware)
