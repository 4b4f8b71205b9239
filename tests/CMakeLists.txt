# One GoogleTest executable per area; every test file states the source of its expected values.
include(GoogleTest)
function(roasweep_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE roasweep_sweeps GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROASWEEP_BINARY="$<TARGET_FILE:roasweep>"
    ROASWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} roasweep)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

roasweep_test(test_care test_care.cpp)
roasweep_test(test_pm_model test_pm_model.cpp)
roasweep_test(test_engine test_engine.cpp)
roasweep_test(test_cli_roa test_cli_roa.cpp)
roasweep_test(test_em_models test_em_models.cpp)
roasweep_test(test_ce152 test_ce152.cpp)
roasweep_test(test_models_cli test_models_cli.cpp)
roasweep_test(test_config test_config.cpp)
roasweep_test(test_journal test_journal.cpp)
roasweep_test(test_sweep_runs test_sweep_runs.cpp)
roasweep_test(test_scheduler test_scheduler.cpp)
roasweep_test(test_fast_paths test_fast_paths.cpp)
roasweep_test(test_alloc test_alloc.cpp)
roasweep_test(test_dopri5 test_dopri5.cpp)
roasweep_test(test_tuning_search test_tuning_search.cpp)
roasweep_test(test_simulate_cli test_simulate_cli.cpp)
roasweep_test(test_bad_data test_bad_data.cpp)
roasweep_test(test_certified test_certified.cpp)
roasweep_test(test_schema test_schema.cpp)
roasweep_test(test_trust test_trust.cpp)

# Issue 4's end-to-end reliability tests: many CLI runs (kill/resume rounds, output faults)
# and a 2,400-config corpus; ~1.5 min in Release, a few minutes under the sanitizers. They run
# in both passes of scripts/test.sh; label "long" so that a pass can skip them (ctest -LE long).
function(roasweep_long_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE roasweep_sweeps GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROASWEEP_BINARY="$<TARGET_FILE:roasweep>"
    ROASWEEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} roasweep)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS long)
endfunction()
roasweep_long_test(test_reliability test_reliability.cpp)
roasweep_long_test(test_config_corpus test_config_corpus.cpp)
roasweep_test(test_regress test_regress.cpp)
roasweep_test(test_shard test_shard.cpp)
roasweep_test(test_results_format test_results_format.cpp)
# Issue 10: ROA slices, grid, smallest lost displacement, basin fractions, the region file.
roasweep_test(test_region test_region.cpp)
# Issue 10 through the schema: [analysis] settings, roasweep slice, analyses in sweeps.
roasweep_test(test_analysis test_analysis.cpp)
if(ROASWEEP_MPI)
  # Only in the optional MPI build (-DROASWEEP_MPI=ON): mpirun -np 2 and 3 on this machine.
  roasweep_test(test_mpi test_mpi.cpp)
  target_compile_definitions(test_mpi PRIVATE ROASWEEP_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# README examples are the binary's output (scripts/readme_examples.py --update regenerates).
add_test(NAME ReadmeExamples.AreTheOutputOfTheBinary
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/readme_examples.py
                 --binary $<TARGET_FILE:roasweep> --cwd ${PROJECT_SOURCE_DIR} --check
                 ${PROJECT_SOURCE_DIR}/README.md
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The plot scripts (outputs/plot/) on small real sweeps (tests/plots/*.toml, about 2 s of
# simulation): each script must exit 0 and write a PNG whose legend shows what the results
# file says it must (flags, the paper's values, em1d's escape-gap bound, issue 12's
# quantities). Debian's python3 with h5py and matplotlib (scripts/deps.sh).
set(ROASWEEP_PLOT_PYTHON /usr/bin/python3 CACHE FILEPATH "python3 with h5py and matplotlib for the plot tests")
set(plot_dir ${CMAKE_CURRENT_BINARY_DIR}/plots)
set(plot_check ${CMAKE_CURRENT_SOURCE_DIR}/plots/check_plots.py)
add_test(NAME plots.setup COMMAND ${ROASWEEP_PLOT_PYTHON} ${plot_check} setup $<TARGET_FILE:roasweep> ${plot_dir})
set_tests_properties(plots.setup PROPERTIES FIXTURES_SETUP plot_results TIMEOUT 120)
foreach(check fig5 fig6 fig7 em1d future baselines compare regress analysis)
  add_test(NAME plots.${check} COMMAND ${ROASWEEP_PLOT_PYTHON} ${plot_check} ${check} ${plot_dir})
  set_tests_properties(plots.${check} PROPERTIES FIXTURES_REQUIRED plot_results TIMEOUT 120)
endforeach()
roasweep_test(test_design test_design.cpp)
