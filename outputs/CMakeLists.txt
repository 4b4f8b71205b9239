add_library(roasweep_outputs INTERFACE)
target_link_libraries(roasweep_outputs INTERFACE hdf5::hdf5 roasweep_engine)
