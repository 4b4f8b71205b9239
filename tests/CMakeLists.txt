# The GoogleTest suite: every test file states the source of its expected values.
#
# A new test file is ONE line in roasweep_test_sources (kept sorted): all of them are linked
# into the one executable roasweep_tests (one link instead of one per file, which is what
# costs under the sanitizers). ctest still lists every test by its name (Suite.Test).
# Only a file that cannot share a process image gets an executable of its own (below: the
# files that replace the global operator new) or goes into roasweep_long_test_sources.
# The presets build unity (CMAKE_UNITY_BUILD, CMakePresets.json): the files of an executable
# are compiled in batches of 8, several files to one translation unit, so the file-local
# helpers of two test files (in their anonymous namespaces) must not share a name.
include(GoogleTest)

# roasweep_suite: every program ctest runs (the test executables, the roasweep CLI and, with
# ROASWEEP_PYTHON, the Python module), without the benchmarks; scripts/test.sh builds this.
add_custom_target(roasweep_suite)
add_dependencies(roasweep_suite roasweep)

set(roasweep_test_sources
  test_analysis.cpp
  test_analysis_slice.cpp
  test_bad_data.cpp
  test_care.cpp
  test_cell_sweep.cpp
  test_ce152.cpp
  test_ce152_certificate.cpp
  test_ce152_segment.cpp
  test_certified_ce152.cpp
  test_certified_em.cpp
  test_em_converged_cover.cpp
  test_certified_pm.cpp
  test_certified_saturated.cpp
  test_branch_jacobian.cpp
  test_corner_flow.cpp
  test_em_segment.cpp
  test_em_extend_line.cpp
  test_corner_split.cpp
  test_corner_stiff.cpp
  test_cli_roa.cpp
  test_config.cpp
  test_design_models.cpp
  test_design_objectives.cpp
  test_design_search.cpp
  test_design_sweeps.cpp
  test_dopri5.cpp
  test_em1d.cpp
  test_em2d.cpp
  test_em_lead.cpp
  test_engine.cpp
  test_hostile.cpp
  test_integrator_events.cpp
  test_interval.cpp
  test_journal.cpp
  test_line_search.cpp
  test_models_cli.cpp
  test_options.cpp
  test_pm_cell.cpp
  test_pm_cell_magnet.cpp
  test_pm_cell_corner.cpp
  test_pm_model.cpp
  test_region_basin.cpp
  test_region_file.cpp
  test_region_inputs.cpp
  test_region_min_displacement.cpp
  test_region_slices.cpp
  test_regress.cpp
  test_require.cpp
  test_results_format.cpp
  test_scheduler.cpp
  test_saturated_lmi.cpp
  test_schema.cpp
  test_schema_cli.cpp
  test_schema_results.cpp
  test_shard.cpp
  test_simulate_cli.cpp
  test_sweep_runs.cpp
  test_trust_evidence.cpp
  test_trust_pm.cpp
  test_tuning_search.cpp
  test_validated_cover.cpp
)

# The end-to-end reliability tests: many CLI runs (kill/resume rounds, output faults) and a
# 2,400-config corpus; ~1.5 min in Release, a few minutes under the sanitizers. They run in
# both passes of scripts/test.sh; label "long" so that a pass can skip them (ctest -LE long).
set(roasweep_long_test_sources
  test_config_corpus.cpp
  test_fuzz_readers.cpp
  test_reliability_output.cpp
  test_reliability_resume.cpp
  test_reliability_solver.cpp
)

# Headers every test file parses, precompiled once for all test executables
# (target_precompile_headers of roasweep_test_pch, below; the executables reuse it):
# GoogleTest, Eigen, nlohmann/json and the standard library. Project headers stay out of it,
# so a test file still has to include what it uses.
set(roasweep_test_pch
  <gtest/gtest.h> <Eigen/Dense> <nlohmann/json.hpp>
  <algorithm> <cmath> <filesystem> <fstream> <functional> <map> <memory> <sstream> <string>
  <vector>)

# roasweep_test_flags(TARGET): the compile flags of the test files (and of the target that
# owns their precompiled header, which must be compiled with the same flags).
function(roasweep_test_flags name)
  if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT name MATCHES "^test_(alloc|fast_paths)$")
    # Test code is compiled at -O1: it calls the -O3 libraries, and its own arithmetic is
    # IEEE-identical at -O1 (no -ffast-math), so results are the same and the test files
    # compile in about half the time. The allocation-counting and fast-path programs keep the
    # build type's -O3: they measure what the optimiser does.
    target_compile_options(${name} PRIVATE -O1)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      # At -O1 GCC 12 inlines std::string operator+ from the precompiled header differently
      # and reports false -Warray-bounds positives in it (GCC bug 105651).
      target_compile_options(${name} PRIVATE -Wno-array-bounds)
    endif()
  endif()
  if(ROASWEEP_SANITIZE)
    # The test files get AddressSanitizer only: UndefinedBehaviorSanitizer costs up to twice their
    # compile time and would check the tests' own arithmetic. The libraries and the roasweep CLI the
    # tests run keep both (top-level CMakeLists.txt).
    target_compile_options(${name} PRIVATE -fno-sanitize=undefined)
    if(NOT name MATCHES "^test_(alloc|fast_paths)$")
      # and -Og instead of the pass's -O1: what runs long is the instrumented library code
      # they call; their own compile time falls by a fifth (tests/test_pm_model.cpp without
      # the precompiled header: 11.9 against 9.5 CPU seconds). The allocation-counting and fast-path programs keep -O1.
      target_compile_options(${name} PRIVATE -Og)
    endif()
  endif()
  target_link_libraries(${name} PRIVATE roasweep_sweeps GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROASWEEP_BINARY="$<TARGET_FILE:roasweep>"
    ROASWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# The precompiled header belongs to an object library of one empty file that nothing links:
# the test executables reuse it (same flags: one .gch). Reusing it from roasweep_tests instead
# made the other test executables' files wait until roasweep_tests was linked (REUSE_FROM
# orders after the whole target), a chain in which one core idled. With the LINK_DEPENDS
# below, replaying the per-step times of -j2 builds: Release roasweep_suite 294.2 -> 287.4 s,
# a sanitizer build on a loaded machine 2622.8 -> 2569.9 s (idle core-seconds 18.3 -> 4.6 and
# 115.0 -> 3.8).
if(ROASWEEP_PCH)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp CONTENT "")
  add_library(roasweep_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp)
  roasweep_test_flags(roasweep_test_pch)
  target_precompile_headers(roasweep_test_pch PRIVATE ${roasweep_test_pch})
  if(CMAKE_POSITION_INDEPENDENT_CODE)  # the executables' -fPIE, not a library's -fPIC
    set_target_properties(roasweep_test_pch PROPERTIES POSITION_INDEPENDENT_CODE OFF)
    target_compile_options(roasweep_test_pch PRIVATE ${CMAKE_CXX_COMPILE_OPTIONS_PIE})
  endif()
endif()

# roasweep_test_executable(NAME SOURCES f.cpp... [TIMEOUT s] [LABELS l...])
function(roasweep_test_executable name)
  cmake_parse_arguments(arg "" "TIMEOUT;COST" "SOURCES;LABELS" ${ARGN})
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 600)
  endif()
  add_executable(${name} ${arg_SOURCES})
  roasweep_test_flags(${name})
  if(ROASWEEP_PCH)
    target_precompile_headers(${name} REUSE_FROM roasweep_test_pch)
  endif()
  # The tests run the roasweep CLI. With Ninja the dependency is the link step's (LINK_DEPENDS):
  # a target-level one (add_dependencies) made every test file, and the precompiled header,
  # wait until all libraries were compiled and roasweep linked, with one core idle meanwhile.
  if(CMAKE_GENERATOR MATCHES "Ninja")
    set_property(TARGET ${name} APPEND PROPERTY LINK_DEPENDS $<TARGET_FILE:roasweep>)
  else()
    add_dependencies(${name} roasweep)
  endif()
  add_dependencies(roasweep_suite ${name})
  set(props TIMEOUT ${arg_TIMEOUT})
  if(arg_LABELS)
    list(APPEND props LABELS ${arg_LABELS})
  endif()
  if(arg_COST)
    # ctest starts the tests of highest COST first: on a fresh clone (no timing history yet)
    # the minute-long tests then run beside the short ones instead of after them.
    list(APPEND props COST ${arg_COST})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

roasweep_test_executable(roasweep_tests SOURCES ${roasweep_test_sources})
roasweep_test_executable(roasweep_long_tests SOURCES ${roasweep_long_test_sources}
                         TIMEOUT 900 LABELS long COST 1000)
# Each of these replaces the global operator new with a counting one: a process of its own.
roasweep_test_executable(test_alloc SOURCES test_alloc.cpp)
roasweep_test_executable(test_fast_paths SOURCES test_fast_paths.cpp)
if(ROASWEEP_MPI)
  # Only in the optional MPI build (-DROASWEEP_MPI=ON): mpirun -np 2 and 3 on this machine.
  roasweep_test_executable(test_mpi SOURCES test_mpi.cpp)
  target_compile_definitions(test_mpi PRIVATE ROASWEEP_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# README examples and tables (and docs/sweeps.md's, docs/failures.md's) are the binary's output
# (scripts/readme_examples.py --update regenerates).
add_test(NAME ReadmeExamples.AreTheOutputOfTheBinary
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/readme_examples.py
                 --binary $<TARGET_FILE:roasweep> --cwd ${PROJECT_SOURCE_DIR} --check
                 ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/docs/sweeps.md
                 ${PROJECT_SOURCE_DIR}/docs/failures.md
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The plot scripts (outputs/plot/) on small real sweeps (tests/plots/*.toml, about 2 s of
# simulation): each script must exit 0 and write a PNG whose legend shows what the results
# file says it must (flags, the paper's values, em1d's escape-gap bound, the
# quantities). Debian's python3 with h5py and matplotlib (scripts/deps.sh).
set(ROASWEEP_PLOT_PYTHON /usr/bin/python3 CACHE FILEPATH "python3 with h5py and matplotlib for the plot tests")
set(plot_dir ${CMAKE_CURRENT_BINARY_DIR}/plots)
set(plot_check ${CMAKE_CURRENT_SOURCE_DIR}/plots/check_plots.py)
add_test(NAME plots.setup COMMAND ${ROASWEEP_PLOT_PYTHON} ${plot_check} setup $<TARGET_FILE:roasweep> ${plot_dir})
set_tests_properties(plots.setup PROPERTIES FIXTURES_SETUP plot_results TIMEOUT 120)
foreach(check fig5 fig6 fig7 em1d future baselines compare regress analysis design cells)
  add_test(NAME plots.${check} COMMAND ${ROASWEEP_PLOT_PYTHON} ${plot_check} ${check} ${plot_dir})
  # Label plot_scripts: only Python runs here (the sweeps are plots.setup's), so the
  # sanitizer pass, which has nothing instrumented to check in them, skips these.
  set_tests_properties(plots.${check} PROPERTIES FIXTURES_REQUIRED plot_results TIMEOUT 120
                       LABELS plot_scripts)
endforeach()
