add_library(roasweep_engine STATIC
  outcome.cpp closed_loop.cpp integrator.cpp dopri5.cpp care.cpp polyfit.cpp roots.cpp validated.cpp validated_flow.cpp
  roa_search.cpp tuning.cpp region.cpp design.cpp)
target_include_directories(roasweep_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roasweep_engine PUBLIC Eigen3::Eigen SUNDIALS::cvode_dense)
# region.cpp and design.cpp run their jobs over the scheduler (engine/scheduler.h, OpenMP).
target_link_libraries(roasweep_engine PRIVATE OpenMP::OpenMP_CXX)
