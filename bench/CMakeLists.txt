# Benchmarks (bench/README.md). Built with the project when Google Benchmark
# (libbenchmark-dev) is found; never run by ctest. One command runs them all:
# bench/run_all.sh.
# Boost.Math (header-only, libboost-math-dev): the library candidates that micro.cpp times
# against the engine's own code (bench/alternatives.h).
find_package(Boost 1.74 REQUIRED CONFIG)
add_executable(roasweep_micro micro.cpp)
target_link_libraries(roasweep_micro PRIVATE roasweep_sweeps benchmark::benchmark Boost::headers)

add_executable(roasweep_equal_work equal_work.cpp)
target_link_libraries(roasweep_equal_work PRIVATE roasweep_sweeps)

add_executable(roasweep_sweep_scaling sweep_scaling.cpp)
target_link_libraries(roasweep_sweep_scaling PRIVATE roasweep_sweeps OpenMP::OpenMP_CXX)

# A 64-ray (x, v_x) slice of the vacuum loop on 1 and 2 threads (engine/region.h).
add_executable(roasweep_region_slice region_slice.cpp)
target_link_libraries(roasweep_region_slice PRIVATE roasweep_sweeps OpenMP::OpenMP_CXX)
# The study of docs/paper_readings.md: markdown tables of ROA' under each reading.
add_executable(roasweep_paper_readings paper_readings.cpp)
target_link_libraries(roasweep_paper_readings PRIVATE roasweep_sweeps OpenMP::OpenMP_CXX)
add_executable(roasweep_certified_table certified_table.cpp)
target_link_libraries(roasweep_certified_table PRIVATE roasweep_sweeps)
add_executable(roasweep_figure figure_driver.cpp)
target_link_libraries(roasweep_figure PRIVATE roasweep_sweeps OpenMP::OpenMP_CXX)
# Certified share of ROA' on the points of Figs. 5–7 and the model sweeps (docs/certificates.md).
add_executable(roasweep_certified_share certified_share.cpp em_segment_probe.cpp em_split_probe.cpp ce152_segment_probe.cpp stiff_probe.cpp)
target_link_libraries(roasweep_certified_share PRIVATE roasweep_sweeps)
# Controller design, requirements and the one-query cost (docs/design.md).
add_executable(roasweep_design_bench design_bench.cpp)
target_link_libraries(roasweep_design_bench PRIVATE roasweep_sweeps OpenMP::OpenMP_CXX)
# The compass design against NLopt's derivative-free algorithms (docs/design.md), when
# NLopt's C++ package (libnlopt-cxx-dev) is installed.
find_package(NLopt CONFIG QUIET)
if(NLopt_FOUND)
  add_executable(roasweep_design_nlopt design_nlopt.cpp)
  target_link_libraries(roasweep_design_nlopt PRIVATE roasweep_sweeps ${NLOPT_LIBRARIES})
endif()
# Saturated arcs of seed 000's recoveries along the ROA' line (docs/certificates.md).
add_executable(roasweep_saturated_arcs saturated_arcs.cpp corner_model.cpp)
target_link_libraries(roasweep_saturated_arcs PRIVATE roasweep_sweeps)
