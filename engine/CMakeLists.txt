add_library(roasweep_engine STATIC
  closed_loop.cpp integrator.cpp cvode_driver.cpp sundials_small.cpp dopri5.cpp care.cpp polyfit.cpp roots.cpp validated.cpp validated_annulus_cover.cpp ellipsoid_design.cpp saturated_lmi.cpp validated_flow.cpp validated_segment.cpp
  roa_search.cpp tuning.cpp tuning_fast.cpp region.cpp region_rays.cpp region_grid.cpp region_basin.cpp design.cpp linalg.cpp)
target_include_directories(roasweep_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roasweep_engine PUBLIC Eigen3::Eigen SUNDIALS::cvode_dense)
# The region analyses (region_*.cpp) and design.cpp run their jobs over the scheduler (engine/scheduler.h, OpenMP).
target_link_libraries(roasweep_engine PRIVATE OpenMP::OpenMP_CXX)
