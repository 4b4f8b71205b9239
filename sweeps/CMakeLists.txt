configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/sweeps/version.h @ONLY)
find_package(nlohmann_json 3 REQUIRED)
add_library(roasweep_sweeps STATIC data_files.cpp isolate.cpp work_estimate.cpp point.cpp settings.cpp settings_check.cpp results_schema.cpp roa_columns.cpp results_views.cpp
  cli.cpp cli_common.cpp cmd_roa.cpp config.cpp config_check.cpp progress.cpp runner.cpp run_files.cpp
  run_journal.cpp run_results.cpp cmd_run.cpp cmd_info.cpp cmd_simulate.cpp cmd_regress.cpp
  cmd_merge.cpp cmd_schema.cpp api.cpp analysis.cpp analysis_run.cpp analysis_schema.cpp cmd_slice.cpp slice_views.cpp region_schema.cpp
  design_point.cpp design_schema.cpp cmd_design.cpp require.cpp cmd_require.cpp design_api.cpp)
target_include_directories(roasweep_sweeps PUBLIC ${PROJECT_BINARY_DIR}/generated)
target_compile_definitions(roasweep_sweeps PRIVATE
  ROASWEEP_DEFAULT_DATA_DIR="${ROASWEEP_DATA_DIR}")
target_link_libraries(roasweep_sweeps PUBLIC roasweep_models roasweep_outputs CLI11::CLI11
  tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)

if(ROASWEEP_MPI)
  # Optional (docs/cluster.md): Debian libopenmpi-dev; the default build does not need MPI.
  find_package(MPI REQUIRED COMPONENTS C)
  target_sources(roasweep_sweeps PRIVATE mpi_run.cpp)
  target_link_libraries(roasweep_sweeps PUBLIC MPI::MPI_C)
  # The C API only: keep OpenMPI/MPICH from pulling in their deprecated C++ bindings.
  target_compile_definitions(roasweep_sweeps PUBLIC ROASWEEP_WITH_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

add_executable(roasweep main.cpp)
target_link_libraries(roasweep PRIVATE roasweep_sweeps)
