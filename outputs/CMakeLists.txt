# HDF5 results files (thin RAII layer over the C API), the region file of issue 10, the resume journal, the reader
# behind `roasweep info`, the regression comparison behind `roasweep regress`, shard files
# and their merge (`roasweep merge`). Never simulates (ARCHITECTURE.md).
add_library(roasweep_outputs STATIC fault.cpp h5.cpp journal.cpp results_file.cpp results_read.cpp
  regress.cpp merge.cpp slice_file.cpp)
target_include_directories(roasweep_outputs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roasweep_outputs PUBLIC hdf5::hdf5)
# slice_file.cpp writes the engine's region results (engine/region.h); it never simulates.
target_link_libraries(roasweep_outputs PUBLIC roasweep_engine)
