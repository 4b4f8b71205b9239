add_library(roasweep_models STATIC model.cpp registry.cpp pm_levitation.cpp)
target_link_libraries(roasweep_models PUBLIC roasweep_engine)
