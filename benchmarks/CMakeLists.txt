find_package(benchmark REQUIRED)
add_executable(bench_kernels bench_kernels.cpp bench_gravity.cpp)
target_link_libraries(bench_kernels PRIVATE rubble_solver benchmark::benchmark benchmark::benchmark_main)

# Our side of benchmarks/lammps_compare.sh: contacts-only steps on a packed configuration, timed.
add_executable(contacts_only_run contacts_only_run.cpp)
target_link_libraries(contacts_only_run PRIVATE rubble_solver CLI11::CLI11 fmt::fmt)

# The tree walk on a run's own particles (final.h5): cost, interactions and force error.
add_executable(tree_on_snapshot tree_on_snapshot.cpp)
target_link_libraries(tree_on_snapshot PRIVATE rubble_solver CLI11::CLI11 fmt::fmt)
