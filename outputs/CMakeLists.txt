# HDF5 results files (thin RAII layer over the C API), the region file, the resume journal, the reader
# behind `roasweep info`, the regression comparison behind `roasweep regress`, shard files
# and their merge (`roasweep merge`), the region file of slices/grids/basins. Never simulates
# (docs/architecture.md).
add_library(roasweep_outputs STATIC fault.cpp file_io.cpp h5.cpp journal.cpp results_file.cpp results_read.cpp results_report.cpp
  regress.cpp merge.cpp slice_file.cpp)
target_include_directories(roasweep_outputs PUBLIC ${PROJECT_SOURCE_DIR})
# hdf5_hl: the dimension-scale API (H5DS) of format version 2; zlib: the journal's crc32.
target_link_libraries(roasweep_outputs PUBLIC hdf5::hdf5 hdf5::hdf5_hl PRIVATE ZLIB::ZLIB)
# slice_file.cpp writes the engine's region results (engine/region.h); it never simulates.
target_link_libraries(roasweep_outputs PUBLIC roasweep_engine)
