find_package(benchmark REQUIRED)
add_executable(bench_sparse_ipm bench_sparse_ipm.cpp)
target_link_libraries(bench_sparse_ipm PRIVATE lbmpc benchmark::benchmark_main)
