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

roasweep_test(test_fast_paths test_fast_paths.cpp)
roasweep_test(test_simulate_cli test_simulate_cli.cpp)
