find_package(benchmark REQUIRED)
add_executable(bench_kernels bench_kernels.cpp bench_gravity.cpp)
target_link_libraries(bench_kernels PRIVATE rubble_solver benchmark::benchmark benchmark::benchmark_main)
