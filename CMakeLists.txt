cmake_minimum_required(VERSION 3.25)
project(roasweep VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Region-of-attraction sweeps for magnetic levitation control systems")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROASWEEP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ROASWEEP_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(ROASWEEP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROASWEEP_MPI "Optional: distribute the points of 'mpirun -np K roasweep run' over MPI ranks (OpenMPI)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+
  # (GCC bug 105329, fixed in GCC 13); silence only that one.
  add_compile_options(-Wno-restrict)
endif()
if(ROASWEEP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- dependencies: Debian packages only -------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # crc32 of the journal (outputs/journal.cpp)
find_package(CLI11 REQUIRED CONFIG)
find_package(tomlplusplus REQUIRED CONFIG)
include(cmake/FindSundialsCvode.cmake)

# Where the shipped data (magnet field CSV, media table) lives; overridable at run time by
# the environment variable ROASWEEP_DATA_DIR.
set(ROASWEEP_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")

execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE ROASWEEP_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT ROASWEEP_GIT_COMMIT)
  set(ROASWEEP_GIT_COMMIT "unknown")
endif()

add_subdirectory(engine)
add_subdirectory(models)
add_subdirectory(outputs)
add_subdirectory(sweeps)

if(ROASWEEP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ROASWEEP_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks not built")
  endif()
endif()
