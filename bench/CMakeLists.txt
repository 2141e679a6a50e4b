find_package(benchmark REQUIRED)
add_executable(bench_solvers bench_solvers.cpp)
target_link_libraries(bench_solvers PRIVATE lbmpc benchmark::benchmark_main)
