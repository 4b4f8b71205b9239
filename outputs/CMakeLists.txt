# HDF5 results files (thin RAII layer over the C API), the resume journal, the reader
# behind `roasweep info`. Never simulates (ARCHITECTURE.md).
add_library(roasweep_outputs STATIC fault.cpp h5.cpp journal.cpp results_file.cpp)
target_include_directories(roasweep_outputs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roasweep_outputs PUBLIC hdf5::hdf5)
