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
option(ROASWEEP_PCH "Precompile the external headers the tests parse (GoogleTest, Eigen, nlohmann/json)" ON)
option(ROASWEEP_MPI "Optional: distribute the points of 'mpirun -np K roasweep run' over MPI ranks (OpenMPI)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+
  # (GCC bug 105329, fixed in GCC 13), and the same operator+ gives false
  # -Wstringop-overflow positives once it comes from a precompiled header; silence those two.
  add_compile_options(-Wno-restrict -Wno-stringop-overflow)
endif()
# Designated initialisers (ParamSpec rows) leave fields with in-class defaults out on
# purpose; GCC's -Wextra still reports them as missing in some contexts (GCC bug 96868).
add_compile_options(-Wno-missing-field-initializers)
# LLVM's lld (Debian package lld) links the executables when it is installed: the test
# executable 1.3 against 3.2 CPU seconds with GNU ld under the sanitizers, 0.1 against 0.4 in
# Release. The linker does not change the code, only how it is laid out.
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld ROASWEEP_HAVE_LLD)
if(ROASWEEP_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()
if(ROASWEEP_SANITIZE)
  # UndefinedBehaviorSanitizer without its pointer checks (null, alignment, object-size,
  # pointer-overflow): AddressSanitizer reports the null and out-of-object accesses they
  # would precede, x86-64 loads accept any alignment, and this code does not wrap pointers
  # around the address space. Those four checks were 40 % of the instrumented libraries'
  # compile time (models, the largest unity batch: 87.5 -> 57 CPU seconds; docs/architecture.md).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment,object-size,pointer-overflow
                      -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # The instrumented executables are linked at fixed addresses (not position-independent):
  # the sanitizers' per-check data make the roasweep binary carry about 10⁶ relative
  # relocations, which the dynamic loader applied at every start of a process, and the suite
  # starts about 800 (the CLI and every test). `roasweep --version` 0.27 -> 0.19 CPU seconds.
  add_link_options($<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:-no-pie>)
endif()

# ---- dependencies: Debian packages only -------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C HL)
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

# ---- optional: the Python package roasweep (pybind11; python/, docs/python.md) ----------
# Debian's interpreter, not whatever python3 comes first on PATH (a pyenv shim, say): the
# tests need Debian's python3-xarray, python3-h5netcdf and python3-pytest.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
      "Python of the roasweep package and its tests (Debian's /usr/bin/python3)")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)  # after Python3: pybind11 then uses that Python
endif()
if(Python3_FOUND AND pybind11_FOUND AND NOT ROASWEEP_SANITIZE)
  # (not with the sanitizers: an ASan-instrumented module cannot be loaded by an
  # uninstrumented python3)
  set(_roasweep_python_default ON)
else()
  set(_roasweep_python_default OFF)
endif()
option(ROASWEEP_PYTHON "Build the Python module roasweep._core (pybind11-dev, python3-dev) and run the Python tests"
       ${_roasweep_python_default})
if(ROASWEEP_PYTHON)
  if(NOT (Python3_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "ROASWEEP_PYTHON=ON needs Debian's pybind11-dev and python3-dev "
                        "(for ${Python3_EXECUTABLE}); install them or configure with -DROASWEEP_PYTHON=OFF")
  endif()
  # The static libraries go into a shared module: position-independent code. Without semantic
  # interposition -fPIC optimises like the -fPIE that Debian's GCC uses for executables anyway.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-semantic-interposition)
  endif()
  message(STATUS "Python package: ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
else()
  message(STATUS "Python package roasweep not built (ROASWEEP_PYTHON=OFF; needs pybind11-dev, python3-dev)")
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
if(ROASWEEP_PYTHON)
  add_subdirectory(python)
endif()
if(ROASWEEP_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks not built")
  endif()
endif()
