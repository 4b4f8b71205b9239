# Benchmarks (bench/README.md). Built with the project when Google Benchmark
# (libbenchmark-dev) is found; never run by ctest. One command runs them all:
# bench/run_all.sh.
add_executable(roasweep_micro micro.cpp)
target_link_libraries(roasweep_micro PRIVATE roasweep_sweeps benchmark::benchmark)

add_executable(roasweep_equal_work equal_work.cpp)
target_link_libraries(roasweep_equal_work PRIVATE roasweep_sweeps)

add_executable(roasweep_sweep_scaling sweep_scaling.cpp)
target_link_libraries(roasweep_sweep_scaling PRIVATE roasweep_sweeps OpenMP::OpenMP_CXX)

add_executable(roasweep_figure figure_driver.cpp)
target_link_libraries(roasweep_figure PRIVATE roasweep_sweeps OpenMP::OpenMP_CXX)
