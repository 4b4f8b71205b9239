configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/sweeps/version.h @ONLY)
find_package(nlohmann_json 3 REQUIRED)
# sweeps/ by role (docs/architecture.md): schema/, run/, cli/, api/.
add_library(roasweep_sweeps STATIC
  # schema/: the settings and result-column schemas, the TOML reader
  schema/config.cpp schema/config_check.cpp schema/config_toml.cpp schema/region_schema.cpp schema/region_schema_json.cpp schema/results_schema.cpp
  schema/results_schema_views.cpp schema/roa_columns.cpp schema/settings.cpp
  schema/settings_check.cpp
  # run/: a point, its analyses and design, the sweep runner and its files
  run/analysis.cpp run/analysis_columns.cpp run/analysis_run.cpp run/analysis_schema.cpp run/cell.cpp run/cell_sweep.cpp run/data_files.cpp
  run/design_point.cpp run/design_point_schema.cpp run/isolate.cpp run/point.cpp run/require.cpp
  run/run_files.cpp run/run_journal.cpp run/run_results.cpp run/runner.cpp run/work_estimate.cpp
  # cli/: the roasweep command line (CLI11 only in cli/cli.cpp)
  cli/cli.cpp cli/cli_common.cpp cli/cmd_design.cpp cli/cmd_info.cpp cli/cmd_merge.cpp
  cli/cmd_regress.cpp cli/cmd_require.cpp cli/cmd_roa.cpp cli/cmd_run.cpp cli/cmd_schema.cpp
  cli/cmd_simulate.cpp cli/cmd_slice.cpp cli/progress.cpp cli/program.cpp cli/slice_views.cpp
  # api/: the entry points of the Python module
  api/api.cpp api/design_api.cpp
)
target_include_directories(roasweep_sweeps PUBLIC ${PROJECT_BINARY_DIR}/generated)
target_compile_definitions(roasweep_sweeps PRIVATE
  ROASWEEP_DEFAULT_DATA_DIR="${ROASWEEP_DATA_DIR}")
target_link_libraries(roasweep_sweeps PUBLIC roasweep_models roasweep_outputs CLI11::CLI11
  tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)

if(ROASWEEP_MPI)
  # Optional (docs/cluster.md): Debian libopenmpi-dev; the default build does not need MPI.
  find_package(MPI REQUIRED COMPONENTS C)
  target_sources(roasweep_sweeps PRIVATE run/mpi_run.cpp)
  target_link_libraries(roasweep_sweeps PUBLIC MPI::MPI_C)
  # The C API only: keep OpenMPI/MPICH from pulling in their deprecated C++ bindings.
  target_compile_definitions(roasweep_sweeps PUBLIC ROASWEEP_WITH_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

add_executable(roasweep cli/main.cpp)
target_link_libraries(roasweep PRIVATE roasweep_sweeps)
